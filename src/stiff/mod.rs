//! Stiff and extreme cases (docs/DESIGN.md §6): a catalogue of cases ([`catalogue`], data in
//! `assets/stiff.toml`), each run under its profiles (gl4, webgl1, webgl2, webgpu) at each of
//! their tiers through the code the commands use (`run`'s frame, [`crate::rig::render`];
//! `tess`'s table, [`crate::rig::tess_table`]), and judged against its expectation: finite output, an
//! error bounded against the f64 reference or gl4, or an error message containing a given text.

pub mod catalogue;
pub mod meshes;

use crate::passes::ao::AoParams;
use crate::passes::geometry::GBufferData;
use crate::passes::{FrameParams, PassId};
use crate::profile::{ProfileKind, Tier};
use crate::render::Spacing;
use crate::rig::frames::FrameOptions;
use crate::rig::render::{render_profile, ProfileRun, RenderOptions};
use crate::rig::scene::SceneSetup;
use crate::rig::tess_table::{tess_table, TessPath, TessPlan};
use crate::rig::{Progress, Rig, Under};
use crate::scene::{CameraDesc, MeshSource, NormalSource, PreparedMesh, Scene, TessNeeds};
use crate::webgl2::Webgl2Tier;
use crate::webgpu::tier::WebgpuTier;
use anyhow::{bail, Result};
use catalogue::{Case, CaseSize, CaseSource, CaseTest, Expect, Metric};

use serde::Serialize;

pub use crate::output::{STIFF_FORMAT, STIFF_JSON};

/// `stiff.json`: the rows of one run of the catalogue.
#[derive(Debug, Serialize)]
pub struct StiffRecord<'a> {
    pub format: &'static str,
    pub portloss_version: &'static str,
    /// The catalogue file, as messages name it.
    pub catalogue: &'a str,
    pub rows: &'a [StiffRow],
}

/// One case under one profile (and tier), judged.
#[derive(Debug, Clone, Serialize)]
pub struct StiffRow {
    pub case: String,
    /// The built-in scene or stiff mesh the case draws.
    pub scene: String,
    pub profile: ProfileKind,
    /// The webgl1, webgl2 or webgpu tier; None (JSON null) for gl4.
    pub tier: Option<String>,
    pub expected: String,
    /// What happened, in words: the NaN/Inf count and the metric, or the error message.
    pub observed: String,
    /// NaN or infinite values in the outputs (None when the case ended in an error).
    pub nonfinite: Option<usize>,
    /// The bounded metric's value, where the expectation bounds one.
    pub metric: Option<f64>,
    /// The error message, when the case ended in one.
    pub error: Option<String>,
    pub pass: bool,
    /// Why the expectation is what it is (from the catalogue).
    pub why: String,
}

impl StiffRow {
    pub fn verdict(&self) -> &'static str {
        if self.pass {
            "pass"
        } else {
            "FAIL"
        }
    }
}

/// What a case gave under one profile when it did not end in an error.
struct Observation {
    nonfinite: usize,
    metric: Option<f64>,
    /// A remark of the pipeline (a clamped level).
    note: Option<String>,
}

/// Run `cases` under their profiles and tiers; `tier_filter`, when not empty, keeps only the
/// tiers it names (of every web profile: `min` keeps webgl1's min and drops webgl2's desktop).
/// One row per case, profile and tier, in catalogue order, gl4 first.
pub fn run_cases(cases: &[Case], tier_filter: &[String], progress: Progress) -> Vec<StiffRow> {
    fn kept<T: Clone>(tiers: &[T], name: fn(&T) -> &str, filter: &[String]) -> Vec<T> {
        let keep = |t: &&T| filter.is_empty() || filter.iter().any(|f| f == name(t));
        tiers.iter().filter(keep).cloned().collect()
    }
    let mut rows = Vec::new();
    for case in cases {
        let tiers = kept(&case.tiers, |t: &Tier| &t.name, tier_filter);
        let webgl2_tiers = kept(&case.webgl2_tiers, |t: &Webgl2Tier| &t.name, tier_filter);
        let webgpu_tiers = kept(&case.webgpu_tiers, |t: &WebgpuTier| &t.name, tier_filter);
        // gl4's G-buffer, rendered once per case for the webgl1 rows that compare with it.
        let mut gl4_gbuffer: Option<Result<GBufferData, String>> = None;
        for under in Under::each(&case.profiles, &tiers, &webgl2_tiers, &webgpu_tiers) {
            progress.say(format_args!("stiff: {} under {}", case.name, under.label()));
            let outcome = match case.test {
                CaseTest::Render => render_case(case, &under, &mut gl4_gbuffer),
                CaseTest::Tess => tess_case(case, &under),
            };
            rows.push(judge(case, &under, outcome));
        }
    }
    rows
}

fn judge(case: &Case, under: &Under, outcome: Result<Observation>) -> StiffRow {
    let mut row = StiffRow {
        case: case.name.clone(),
        scene: case.source.name().to_owned(),
        profile: under.profile(),
        tier: under.tier_name(),
        expected: case.expect.to_string(),
        observed: String::new(),
        nonfinite: None,
        metric: None,
        error: None,
        pass: false,
        why: case.why.clone(),
    };
    match outcome {
        Err(e) => {
            let message = format!("{e:#}");
            row.pass =
                matches!(&case.expect, Expect::Error(text) if message.contains(text.as_str()));
            row.observed = format!("error: {message}");
            row.error = Some(message);
        }
        Ok(obs) => {
            let mut observed = format!("{} NaN/Inf", obs.nonfinite);
            row.pass = match &case.expect {
                Expect::Finite => obs.nonfinite == 0,
                Expect::Error(_) => false,
                Expect::Bounded { metric, bound } => {
                    let value = obs.metric.unwrap_or(f64::NAN);
                    observed += &format!(", {} = {value:.3e}", metric.name());
                    obs.nonfinite == 0 && bound.holds(value)
                }
            };
            if let Some(note) = &obs.note {
                observed += &format!(" ({note})");
            }
            row.observed = observed;
            row.nonfinite = Some(obs.nonfinite);
            row.metric = obs.metric;
        }
    }
    row
}

/// The case's image size under `under`: one pixel over the largest 2D texture is the tier's
/// limit on webgl1, webgl2 and webgpu, and the context's (asked of a gl4 context) on gl4.
fn case_size(case: &Case, under: &Under) -> Result<(u32, u32)> {
    if let CaseSize::Fixed(w, h) = case.size {
        return Ok((w, h));
    }
    let largest = match under {
        Under::Webgl1(tier) => tier.max_texture_size,
        Under::Webgl2(tier) => tier.max_texture_size,
        Under::Webgpu(tier) => tier.max_texture_dimension_2d,
        Under::Gl4 => {
            let mut rig = Rig::open_one(Under::Gl4)?;
            let Some(gl4) = rig.gl4() else {
                bail!("a gl4 rig without its gl4 backend");
            };
            gl4.max_texture_size()
        }
    };
    Ok((largest + 1, 1))
}

/// The case's scene set up: its mesh (a built-in scene's, prepared as `run` prepares it, or a
/// stiff mesh as built), scaled and moved, and the camera changed and framed around it where
/// the case changes any of them. `tessellate` makes a built-in scene's mesh one for PN (welded,
/// normals rebuilt) even when the scene has no tessellation needs (what `tess` does).
fn case_setup(case: &Case, size: (u32, u32), tessellate: bool) -> Result<SceneSetup> {
    let render_level = match (case.test, case.level) {
        (CaseTest::Render, Some(level)) => Some(crate::tess::lattice_level(level)? as i32),
        _ => None,
    };
    let (mut scene, mut prepared) = match &case.source {
        CaseSource::Scene(name) => {
            let Some(mut scene) = Scene::builtin(name) else {
                bail!("`{name}` is not a built-in scene");
            };
            scene.size = size;
            if let Some(level) = render_level {
                scene.needs.tessellation = Some(TessNeeds {
                    levels: vec![level],
                });
            }
            if let Some(ao) = &case.ao {
                scene.needs.ao = ao.clone();
            }
            let mut for_loading = scene.clone();
            if tessellate && for_loading.needs.tessellation.is_none() {
                for_loading.needs.tessellation = Some(TessNeeds { levels: vec![1] });
            }
            let prepared = for_loading.load_mesh()?;
            (scene, prepared)
        }
        CaseSource::Mesh(m) => {
            let scene = Scene {
                name: case.name.clone(),
                mesh_source: MeshSource::Given(m.name().to_owned()),
                camera: CameraDesc::default(),
                frame_camera: true,
                size,
                needs: crate::scene::Needs {
                    tessellation: render_level.map(|l| TessNeeds { levels: vec![l] }),
                    ao: case.ao.clone().unwrap_or_default(),
                },
                file: None,
            };
            let mesh = m.build();
            let source = scene.mesh_source.label();
            mesh.validate(&source)?;
            let prepared = PreparedMesh {
                camera: scene.camera,
                mesh,
                normals: NormalSource::Procedural,
                warnings: vec![],
                source,
            };
            (scene, prepared)
        }
    };
    let moved = case.scale != 1.0 || case.offset != [0.0; 3];
    if moved {
        let offset = glam::Vec3::from(case.offset);
        for p in &mut prepared.mesh.positions {
            *p = *p * case.scale + offset;
        }
        prepared.mesh.validate(&prepared.source)?;
    }
    if moved || case.camera.any() || scene.frame_camera {
        let mut camera = prepared.camera;
        camera.fov_y_deg = case.camera.fov_y_deg.unwrap_or(camera.fov_y_deg);
        camera.near = case.camera.near.unwrap_or(camera.near);
        camera.far = case.camera.far.unwrap_or(camera.far);
        prepared.camera = camera.framing(prepared.mesh.bounds(), scene.aspect());
        prepared.camera.validate(&prepared.source)?;
        scene.camera = prepared.camera;
        scene.frame_camera = false;
    }
    SceneSetup::from_prepared(scene, prepared)
}

/// `run`'s frame of the case on `under`: one frame, no warm-up.
fn render_case(
    case: &Case,
    under: &Under,
    gl4_gbuffer: &mut Option<Result<GBufferData, String>>,
) -> Result<Observation> {
    let setup = case_setup(case, case_size(case, under)?, false)?;
    let run = render_once(&setup, case, under)?;
    let nonfinite = nonfinite_outputs(&run);
    let metric = match case.expect {
        // The catalogue allows this metric on webgl1 rows only: gl4 is the reference, rendered
        // once per case.
        Expect::Bounded {
            metric: Metric::DepthRelVsGl4,
            ..
        } => {
            let reference = gl4_gbuffer.get_or_insert_with(|| {
                render_once(&setup, case, &Under::Gl4)
                    .map(|r| r.gbuffer)
                    .map_err(|e| format!("{e:#}"))
            });
            match reference {
                Ok(gl4) => Some(depth_rel_mean(gl4, &run.gbuffer)?),
                Err(e) => bail!("gl4's reference render failed: {e}"),
            }
        }
        _ => None,
    };
    Ok(Observation {
        nonfinite,
        metric,
        note: split_draws_note(&run),
    })
}

/// The geometry pass's index plan when the mesh did not fit one draw (16-bit split draws).
fn split_draws_note(run: &ProfileRun) -> Option<String> {
    let geometry = run.passes.iter().find(|p| p.pass == PassId::Geometry)?;
    let plan = geometry.params.get("index_plan")?.as_str()?;
    (!plan.starts_with("one draw")).then(|| plan.to_owned())
}

fn render_once(setup: &SceneSetup, case: &Case, under: &Under) -> Result<ProfileRun> {
    let mut rig = Rig::open_one(under.clone())?;
    let ao_params = AoParams {
        radius: case.ao_radius.unwrap_or(AoParams::default().radius),
        ..AoParams::default()
    };
    let opts = RenderOptions {
        frames: FrameOptions {
            frames: 1,
            warmup: 0,
        },
        ao_methods: &setup.scene.needs.ao,
        ao_params: &ao_params,
        progress: Progress { on: false },
    };
    render_profile(&mut rig, setup, &opts)
}

/// NaN and infinite values in everything a frame reads back: the G-buffer's depth and normals,
/// the final image, each AO method's AO before and after the blur and its composite.
fn nonfinite_outputs(run: &ProfileRun) -> usize {
    let count = |v: &[f32]| v.iter().filter(|x| !x.is_finite()).count();
    let normals = run
        .gbuffer
        .normals
        .iter()
        .filter(|n| !n.is_finite())
        .count();
    let ao: usize = run
        .ao
        .iter()
        .map(|m| count(&m.ao) + count(&m.raw_ao) + count(&m.final_image.rgba))
        .sum();
    count(&run.gbuffer.depth) + normals + count(&run.final_image.rgba) + ao
}

/// The mean of |webgl1 − gl4| / gl4 of linear view depth over the pixels both drew (depth > 0).
fn depth_rel_mean(gl4: &GBufferData, test: &GBufferData) -> Result<f64> {
    if (gl4.width, gl4.height) != (test.width, test.height) {
        bail!("gl4's G-buffer and webgl1's differ in size");
    }
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (&g, &t) in gl4.depth.iter().zip(&test.depth) {
        if g > 0.0 && t > 0.0 && g.is_finite() && t.is_finite() {
            sum += ((t as f64 - g as f64) / g as f64).abs();
            n += 1;
        }
    }
    if n == 0 {
        bail!("no pixel is drawn by both gl4 and webgl1: nothing to compare");
    }
    Ok(sum / n as f64)
}

/// `tess`'s row of the case at its level on `under`: the tessellation against the exact PN
/// surface.
fn tess_case(case: &Case, under: &Under) -> Result<Observation> {
    let (width, height) = case_size(case, under)?;
    let setup = case_setup(case, (width, height), true)?;
    let Some(level) = case.level else {
        bail!("a tess case needs a level");
    };
    let plan = TessPlan {
        levels: vec![level],
        unders: vec![under.clone()],
        tess_mode: TessPath::Oneshot,
        spacing: Spacing::EqualSpacing,
        frames: 1,
    };
    let frame = FrameParams::from_camera(&setup.prepared.camera, width, height);
    let rows = tess_table(setup.mesh(), &frame, &plan)?;
    let [row] = rows.as_slice() else {
        bail!("tess gave {} rows for one level", rows.len());
    };
    Ok(Observation {
        nonfinite: row.triangles_nonfinite + usize::from(!row.err_max_rel.is_finite()),
        metric: Some(row.err_max_rel),
        note: row.note.clone(),
    })
}
