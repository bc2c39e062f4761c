//! `portloss run`'s output folder: per profile the final image and the G-buffer, per AO method
//! its AO image, final image and FLIP heat maps against gl4 and the truths, the truth's images,
//! the side-by-side, the difference heat maps, `run.json`, which records all of it,
//! `report.html` (the page [`crate::report`] makes of it), and with
//! `--trace` the webgl1 or webgl2 trace (`trace/`, [`crate::webgl1::trace`]). Written
//! into a [`StagedDir`] and swapped in only when everything is written.

use crate::faults::ThesisFaults;
use crate::measure::ao::{OcclusionFigures, AGREE_TOLERANCE};
use crate::measure::image_diff::{self, Image};
use crate::measure::metrics::{self, ErrorMetrics, FlipHeat};
use crate::measure::timing::{self, frame_median, OutsideFrameTime, PassTime};
use crate::measure::AoComparison;
use crate::output::{side_by_side, StagedDir};
use crate::passes::ao::AoParams;
use crate::passes::geometry::GBufferDiff;
use crate::passes::{PassId, PassPlan, PassRecord};
use crate::profile::{ProfileKind, Tier};
use crate::rig::frames::FrameOptions;
use crate::rig::profile_diff::{FinalCoverage, ProfileDiff};
use crate::rig::references::References;
use crate::rig::render::{AoMethodRun, ProfileRun};
use crate::rig::scene::SceneSetup;
use crate::rig::truth::TruthRun;
use crate::rig::Under;
use crate::scene::{AoMethod, CameraDesc, MeshSource, NormalSource};
use crate::truth::TruthSummary;
use crate::webgl1::precision::PrecisionSwitch;
use crate::webgl2::Webgl2Tier;
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

/// Where `run --trace` writes the trace in the run's folder, and its trace.json.
pub const TRACE_DIR: &str = "trace";
const TRACE_JSON: &str = "trace/trace.json";

/// The AO heat maps: nv-flip's magma map of the FLIP error.
const HEAT_MAP_KIND: &str = "FLIP error map, magma colour map (black = 0, light yellow = 1)";

/// truth/std-error.png shows the standard error times this (white = 0.05 or more).
const STD_ERROR_IMAGE_SCALE: f32 = 20.0;

/// Full scale of the final-image heat map: a difference of 1/8 (32 steps of 8 bits) or more is
/// white.
pub const HEAT_FULL_SCALE: f32 = 0.125;

/// Everything a run produced, as the folder records it.
pub struct RunReport<'a> {
    pub setup: &'a SceneSetup,
    pub pass_plan: &'a PassPlan,
    pub frames: FrameOptions,
    /// The AO parameters, when AO ran.
    pub ao_params: Option<&'a AoParams>,
    /// Shared with the other tiers' runs of a [`crate::rig::run::run_tiers`].
    pub profiles: &'a [Rc<ProfileRun>],
    /// Per profile, per AO method (the order of `profiles` and of their `ao`).
    pub ao_comparisons: &'a [Vec<AoComparison>],
    /// Each other profile against gl4, when gl4 ran.
    pub differences: &'a [(ProfileKind, ProfileDiff)],
    pub truth: Option<&'a TruthRun>,
    /// The converged estimates and the blurred truth (with a truth).
    pub references: Option<&'a References>,
    /// The thesis faults the run reproduced (none by default).
    pub faults: ThesisFaults,
}

#[derive(Serialize)]
struct ProfileRecord<'a> {
    profile: ProfileKind,
    context: &'a str,
    tier: Option<&'a Tier>,
    #[serde(skip_serializing_if = "Option::is_none")]
    webgl2_tier: Option<&'a Webgl2Tier>,
    #[serde(skip_serializing_if = "Option::is_none")]
    webgpu_tier: Option<&'a crate::webgpu::tier::WebgpuTier>,
    /// webgl1: `tier` (the tier's float model) or `fp32` (`run --precision fp32`).
    #[serde(skip_serializing_if = "Option::is_none")]
    precision: Option<PrecisionSwitch>,
    extensions_enabled: Vec<&'static str>,
    passes_run: &'a [PassRecord],
    times: &'a [PassTime],
    frame_median_ms: f64,
    /// Costs outside the frame (upload; webgl1 CPU tessellation when the level changes).
    outside_frame: &'a [OutsideFrameTime],
    images: Vec<String>,
    /// What final.png is: the shade pass, or (AO scenes) the composite of the first AO method.
    final_from: String,
    /// One entry per AO method.
    ao: Vec<AoRecord<'a>>,
    /// The trace of the WebGL calls this profile made (`run --trace`): its trace.json.
    #[serde(skip_serializing_if = "Option::is_none")]
    trace: Option<&'static str>,
}

#[derive(Serialize)]
struct AoRecord<'a> {
    method: AoMethod,
    passes_run: &'a [PassRecord],
    times: &'a [PassTime],
    /// Median over frames of linearize-depth + method + blur + composite.
    ao_median_ms: f64,
    /// Median over frames of the geometry pass plus this method's passes.
    frame_median_ms: f64,
    images: Vec<String>,
    /// The AO image (blurred, the composite's input) against the gl4 AO of the same method:
    /// the port loss (webgl1 only).
    vs_gl4: Option<MetricRecord>,
    /// The AO before the blur against the ray-traced ground truth (unblurred).
    vs_truth: Option<MetricRecord>,
    /// The AO before the blur against the on-screen truth (hits inside the view frustum
    /// only): what a screen-space method could reach.
    vs_truth_onscreen: Option<MetricRecord>,
    /// The AO before the blur against the method's converged estimate: its sampling error.
    vs_converged: Option<MetricRecord>,
    /// The blurred AO against the truth through the same blur.
    blurred_vs_truth_blurred: Option<MetricRecord>,
    /// The final image against the composite of the blurred truth (truth/final.png).
    final_vs_truth: Option<ErrorMetrics>,
    /// The same comparisons in units of occlusion, per pixel set (`ao_comparison` says how).
    occlusion: Option<&'a OcclusionFigures>,
}

#[derive(Serialize)]
struct MetricRecord {
    reference: String,
    metrics: ErrorMetrics,
    heat_map: String,
    heat_map_kind: &'static str,
}

#[derive(Serialize)]
struct TruthRecord {
    summary: TruthSummary,
    image: &'static str,
    std_error_image: &'static str,
    onscreen_image: &'static str,
    onscreen_std_error_image: &'static str,
    gbuffer: String,
    mesh: String,
    cache_dir: String,
    cache_warning: Option<String>,
    params: AoParams,
}

#[derive(Serialize)]
struct SceneRecord<'a> {
    name: &'a str,
    /// What a built-in scene shows, for a newcomer.
    about: Option<&'static str>,
    description_file: Option<String>,
    mesh: &'a str,
    triangles: usize,
    vertices: usize,
    normals: NormalSource,
    warnings: &'a [String],
    camera: CameraDesc,
    size: [u32; 2],
}

#[derive(Serialize)]
struct DiffRecord {
    reference: &'static str,
    compared: ProfileKind,
    /// Final image, RGB.
    #[serde(rename = "final")]
    final_image: image_diff::ImageDiff,
    /// The geometry pass's G-buffer.
    geometry: GBufferDiff,
    /// The final image apart from coverage (pixels showing other surfaces and what they reach).
    coverage: FinalCoverage,
    heat_map: String,
    heat_map_full_scale: f32,
    /// The G-buffer's normals and depth images compared the same way.
    normals_heat_map: String,
    depth_heat_map: String,
}

#[derive(Serialize)]
struct RunRecord<'a> {
    portloss_version: &'static str,
    scene: SceneRecord<'a>,
    timing: serde_json::Value,
    pass_plan: &'a PassPlan,
    profiles: Vec<ProfileRecord<'a>>,
    /// webgl1 against gl4 (the thesis' pair; also in `differences`).
    difference: Option<DiffRecord>,
    /// Every other profile against gl4.
    differences: Vec<DiffRecord>,
    ao_params: Option<AoParams>,
    ao_truth: Option<TruthRecord>,
    /// What each AO reference answers and at which stage it is compared.
    ao_comparison: Option<serde_json::Value>,
    /// The thesis faults reproduced, each with what it changes (absent when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    thesis_faults: Vec<serde_json::Value>,
}

/// Where a profile's heat maps against gl4 are: `diff/` for the first profile after gl4 (webgl1
/// in the default run), `diff/PROFILE/` for the others.
struct HeatMaps {
    final_image: String,
    normals: String,
    depth: String,
}

impl HeatMaps {
    fn of(report: &RunReport<'_>, profile: ProfileKind) -> HeatMaps {
        let first = report.profiles.get(1).map(|r| r.under.profile()) == Some(profile);
        let dir = if first {
            "diff".to_string()
        } else {
            format!("diff/{profile}")
        };
        HeatMaps {
            final_image: format!("{dir}/final-heat.png"),
            normals: format!("{dir}/normals-heat.png"),
            depth: format!("{dir}/depth-heat.png"),
        }
    }
}

/// One profile's difference from gl4.
fn diff_record(report: &RunReport<'_>, (profile, d): &(ProfileKind, ProfileDiff)) -> DiffRecord {
    let heat = HeatMaps::of(report, *profile);
    DiffRecord {
        reference: "gl4",
        compared: *profile,
        final_image: d.final_image.clone(),
        geometry: d.geometry.clone(),
        coverage: d.coverage.clone(),
        heat_map: heat.final_image,
        heat_map_full_scale: HEAT_FULL_SCALE,
        normals_heat_map: heat.normals,
        depth_heat_map: heat.depth,
    }
}

/// Write the run's folder at `out` (replacing what was there only when all is written).
pub fn write(out: &Path, report: &RunReport<'_>) -> Result<PathBuf> {
    let staged = StagedDir::new(out)?;
    let size = report.setup.size();
    if let Some(t) = report.truth {
        write_truth_images(&staged, size, t)?;
    }
    if let Some(r) = report.references {
        write_reference_images(&staged, size, r)?;
    }
    let mut profiles = Vec::new();
    for (i, run) in report.profiles.iter().enumerate() {
        profiles.push(profile_record(&staged, report, i, run)?);
        if let Some(trace) = &run.trace {
            trace.write_with(|rel, bytes| staged.write(&format!("{TRACE_DIR}/{rel}"), bytes))?;
        }
    }
    // Heat maps of each profile against gl4 (the first), where diff_record says; the first
    // pair's final image and heat map side by side.
    if let [a, rest @ ..] = report.profiles {
        for (i, b) in rest.iter().enumerate() {
            let heat = if a.under.profile().is_reference() {
                Some(write_heat_maps(
                    &staged,
                    size,
                    a,
                    b,
                    &HeatMaps::of(report, b.under.profile()),
                )?)
            } else {
                None
            };
            if i == 0 {
                let heat = heat.unwrap_or_else(|| {
                    image_diff::heat_map(&a.final_image, &b.final_image, HEAT_FULL_SCALE)
                });
                write_side_by_side(&staged, size, a, b, &heat)?;
            }
        }
    }
    let record = RunRecord {
        portloss_version: env!("CARGO_PKG_VERSION"),
        scene: scene_record(report.setup),
        timing: serde_json::json!({
            "clock": timing::CLOCK,
            "warmup_frames": report.frames.warmup,
            "measured_frames": report.frames.frames,
            "statistic": "median over measured frames",
        }),
        pass_plan: report.pass_plan,
        profiles,
        difference: report
            .differences
            .iter()
            .find(|(p, _)| *p == ProfileKind::Webgl1)
            .map(|d| diff_record(report, d)),
        differences: report
            .differences
            .iter()
            .map(|d| diff_record(report, d))
            .collect(),
        thesis_faults: report
            .faults
            .iter()
            .map(
                |f| serde_json::json!({"name": f.name(), "profile": f.profile(), "what": f.what()}),
            )
            .collect(),
        ao_params: report.ao_params.copied(),
        ao_truth: report.truth.map(truth_record),
        ao_comparison: report.truth.map(|_| comparison_record(report.references)),
    };
    let json = serde_json::to_string_pretty(&record).context("cannot serialize run.json")?;
    staged.write("run.json", json.as_bytes())?;
    // The report reads the images staged above and the record as run.json has it.
    staged.wait_for_pngs()?;
    let html = crate::report::for_run(&crate::report::label_of(out), staged.dir(), &json)?;
    staged.write(crate::report::REPORT_HTML, html.as_bytes())?;
    staged.commit()
}

/// A grey image of `values` (0 black, 1 white) as the PNG `rel`.
fn write_grey(
    staged: &StagedDir,
    rel: &str,
    (width, height): (u32, u32),
    values: &[f32],
) -> Result<()> {
    let rgba = metrics::grey_image(width, height, values).to_rgba8();
    staged.write_png(rel, width, height, rgba)
}

fn write_truth_images(staged: &StagedDir, size: (u32, u32), t: &TruthRun) -> Result<()> {
    let se_image = |se: &[f32]| -> Vec<f32> {
        se.iter()
            .map(|e| (e * STD_ERROR_IMAGE_SCALE).min(1.0))
            .collect()
    };
    let truth = &t.truth;
    write_grey(staged, "truth/ao.png", size, &truth.ao)?;
    write_grey(
        staged,
        "truth/std-error.png",
        size,
        &se_image(&truth.std_error),
    )?;
    write_grey(staged, "truth/ao-onscreen.png", size, &truth.ao_onscreen)?;
    write_grey(
        staged,
        "truth/std-error-onscreen.png",
        size,
        &se_image(&truth.std_error_onscreen),
    )
}

fn write_reference_images(staged: &StagedDir, size: (u32, u32), r: &References) -> Result<()> {
    for (method, _, converged) in &r.converged {
        write_grey(
            staged,
            &format!("gl4/ao/{method}-converged.png"),
            size,
            converged,
        )?;
    }
    if let Some(b) = &r.truth_blurred {
        write_grey(staged, "truth/ao-blurred.png", size, b)?;
    }
    if let Some(f) = &r.truth_final {
        staged.write_png("truth/final.png", f.width, f.height, f.to_rgba8())?;
    }
    Ok(())
}

/// What the AO comparisons of run.json compare, at which stage.
fn comparison_record(references: Option<&References>) -> serde_json::Value {
    serde_json::json!({
        "vs_gl4": "the blurred AO against gl4's blurred AO of the same method: the port loss",
        "vs_truth": "the AO before the blur against the full ray-traced truth (unblurred): every occluder within R",
        "vs_truth_onscreen": "the AO before the blur against the on-screen truth (same rays, hits inside the view frustum only): what a screen-space method could reach",
        "vs_converged": "the AO before the blur against the same method's converged estimate on gl4 (gl4/ao/<method>-converged.png): the sampling error; occlusion.converged_vs_truth_onscreen is the model error",
        "blurred_vs_truth_blurred": "the blurred AO against the full truth through the same bilateral blur pass (truth/ao-blurred.png)",
        "final_vs_truth": "the final image against the composite of the blurred truth (truth/final.png)",
        "occlusion": "occlusion = (1 - AO) / intensity of each shaded image; per pixel set: count, reference and image means, bias = mean(image - reference), mae = mean |image - reference|, share_found = sum(image) / sum(reference)",
        "pixel_sets": format!(
            "all: covered pixels; agree: where the full and on-screen truth differ by at most {AGREE_TOLERANCE} (shaded); regions: the scene part a primary ray through the pixel centre meets"
        ),
        "converged_params": references.map(|r| r.converged.iter().map(|(m, p, _)| serde_json::json!({
            "method": m,
            "ssao_samples": p.ssao_samples,
            "hbao_directions": p.hbao_directions,
            "hbao_steps": p.hbao_steps,
            "bias": p.bias,
        })).collect::<Vec<_>>()),
    })
}

/// One profile's images and record; the depth image uses the first profile's depth range, so
/// every profile's depth.png is on one scale.
fn profile_record<'a>(
    staged: &StagedDir,
    report: &RunReport<'a>,
    index: usize,
    run: &'a ProfileRun,
) -> Result<ProfileRecord<'a>> {
    let dir = run.under.profile().name();
    let depth_range = report.profiles[0].gbuffer.depth_range();
    let mut images = Vec::new();
    // One image made at a time: the normals and depth images are each as large as a final
    // image (f32 RGBA).
    let mut write = |name: &str, img: &Image| -> Result<()> {
        let rel = format!("{dir}/{name}");
        staged.write_png(&rel, img.width, img.height, img.to_rgba8())?;
        images.push(rel);
        Ok(())
    };
    write("final.png", &run.final_image)?;
    write("normals.png", &run.gbuffer.normal_image())?;
    write("depth.png", &run.gbuffer.depth_image(depth_range))?;
    let geometry = run.times.iter().find(|t| t.pass == PassId::Geometry);
    let mut ao = Vec::new();
    for (m, comparison) in run.ao.iter().zip(&report.ao_comparisons[index]) {
        ao.push(ao_record(staged, report, run, m, comparison, geometry)?);
    }
    Ok(ProfileRecord {
        profile: run.under.profile(),
        context: &run.context,
        tier: run.under.tier(),
        webgl2_tier: match &run.under {
            Under::Webgl2(t) => Some(t),
            _ => None,
        },
        webgpu_tier: match &run.under {
            Under::Webgpu(t) => Some(t),
            _ => None,
        },
        precision: run.precision,
        extensions_enabled: run.extensions_enabled.iter().map(|e| e.name()).collect(),
        passes_run: &run.passes,
        times: &run.times,
        frame_median_ms: frame_median(&run.times),
        outside_frame: &run.outside_frame,
        images,
        final_from: match run.ao.first() {
            Some(m) => format!(
                "the composite pass of {} (AO scenes end in the composite; every method's is final-<method>.png)",
                m.method
            ),
            None => "the shade pass".into(),
        },
        ao,
        trace: run.trace.as_ref().map(|_| TRACE_JSON),
    })
}

/// Where a run folder holds a profile's final image through one AO method.
pub fn final_png(profile: ProfileKind, method: AoMethod) -> String {
    format!("{}/final-{method}.png", profile.name())
}

/// One AO method's images, heat maps and record under one profile.
fn ao_record<'a>(
    staged: &StagedDir,
    report: &RunReport<'a>,
    run: &ProfileRun,
    m: &'a AoMethodRun,
    comparison: &'a AoComparison,
    geometry: Option<&PassTime>,
) -> Result<AoRecord<'a>> {
    let size = report.setup.size();
    let dir = run.under.profile().name();
    let ao_png = format!("{dir}/ao/{}.png", m.method);
    write_grey(staged, &ao_png, size, &m.ao)?;
    let raw_png = format!("{dir}/ao/{}-unblurred.png", m.method);
    write_grey(staged, &raw_png, size, &m.raw_ao)?;
    let final_png = final_png(run.under.profile(), m.method);
    staged.write_png(&final_png, size.0, size.1, m.final_image.to_rgba8())?;
    let heat = |metrics: &Option<ErrorMetrics>,
                heat: &Option<Arc<FlipHeat>>,
                suffix: &str,
                what: String|
     -> Result<Option<MetricRecord>> {
        let (Some(metrics), Some(heat)) = (metrics, heat) else {
            return Ok(None);
        };
        let heat_map = format!("diff/{}-{dir}-vs-{suffix}.png", m.method);
        staged.write_png(&heat_map, heat.width, heat.height, heat.rgba())?;
        Ok(Some(MetricRecord {
            reference: what,
            metrics: metrics.clone(),
            heat_map,
            heat_map_kind: HEAT_MAP_KIND,
        }))
    };
    Ok(AoRecord {
        method: m.method,
        passes_run: &m.passes,
        times: &m.times,
        ao_median_ms: m.ao_median_ms(),
        frame_median_ms: frame_median(geometry.into_iter().chain(&m.times)),
        images: vec![ao_png, raw_png, final_png],
        vs_gl4: heat(
            &comparison.vs_gl4,
            &comparison.heat.vs_gl4,
            "gl4",
            format!("gl4 {} AO", m.method),
        )?,
        vs_truth: heat(
            &comparison.vs_truth,
            &comparison.heat.vs_truth,
            "truth",
            "ray-traced ground truth (truth/ao.png), against the AO before the blur".into(),
        )?,
        vs_truth_onscreen: heat(
            &comparison.vs_truth_onscreen,
            &comparison.heat.vs_truth_onscreen,
            "truth-onscreen",
            "on-screen ray-traced truth: hits inside the view frustum (truth/ao-onscreen.png), \
             against the AO before the blur"
                .into(),
        )?,
        vs_converged: heat(
            &comparison.vs_converged,
            &comparison.heat.vs_converged,
            "converged",
            format!(
                "gl4's converged {} (gl4/ao/{}-converged.png), against the AO before the blur",
                m.method, m.method
            ),
        )?,
        blurred_vs_truth_blurred: heat(
            &comparison.blurred_vs_truth_blurred,
            &comparison.heat.blurred_vs_truth_blurred,
            "truth-blurred",
            "the truth through the same blur (truth/ao-blurred.png), against the blurred AO".into(),
        )?,
        final_vs_truth: comparison.final_vs_truth.clone(),
        occlusion: comparison.occlusion.as_ref(),
    })
}

fn write_side_by_side(
    staged: &StagedDir,
    (width, height): (u32, u32),
    a: &ProfileRun,
    b: &ProfileRun,
    heat: &[u8],
) -> Result<()> {
    let (pa, pb) = (a.final_image.to_rgba8(), b.final_image.to_rgba8());
    let (w, h, sbs) = side_by_side(&[
        (width, height, &pa),
        (width, height, &pb),
        (width, height, heat),
    ]);
    staged.write_png("side-by-side.png", w, h, sbs)
}

/// `b`'s final image, and the normals and depth of its G-buffer as the images show them (depth on
/// `a`'s range, as depth.png), against `a`'s, at `to`; the final image's heat map.
fn write_heat_maps(
    staged: &StagedDir,
    (width, height): (u32, u32),
    a: &ProfileRun,
    b: &ProfileRun,
    to: &HeatMaps,
) -> Result<Vec<u8>> {
    let final_heat = image_diff::heat_map(&a.final_image, &b.final_image, HEAT_FULL_SCALE);
    staged.write_png(&to.final_image, width, height, final_heat.clone())?;
    let range = a.gbuffer.depth_range();
    // One pair of G-buffer images made at a time (each as large as a final image).
    let heat = |rel: &str, ia: Image, ib: Image| -> Result<()> {
        let heat = image_diff::heat_map(&ia, &ib, HEAT_FULL_SCALE);
        staged.write_png(rel, width, height, heat)
    };
    heat(
        &to.normals,
        a.gbuffer.normal_image(),
        b.gbuffer.normal_image(),
    )?;
    heat(
        &to.depth,
        a.gbuffer.depth_image(range),
        b.gbuffer.depth_image(range),
    )?;
    Ok(final_heat)
}

fn scene_record(setup: &SceneSetup) -> SceneRecord<'_> {
    let (scene, prepared) = (&setup.scene, &setup.prepared);
    SceneRecord {
        name: &scene.name,
        about: match &scene.mesh_source {
            MeshSource::Builtin(b) => Some(b.about()),
            MeshSource::Obj(_) | MeshSource::Given(_) => None,
        },
        description_file: scene.file.as_ref().map(|p| p.display().to_string()),
        mesh: &prepared.source,
        triangles: prepared.mesh.triangle_count(),
        vertices: prepared.mesh.vertex_count(),
        normals: prepared.normals,
        warnings: &prepared.warnings,
        camera: prepared.camera,
        size: [scene.size.0, scene.size.1],
    }
}

fn truth_record(t: &TruthRun) -> TruthRecord {
    TruthRecord {
        summary: t.truth.summary(),
        image: "truth/ao.png",
        std_error_image: "truth/std-error.png",
        onscreen_image: "truth/ao-onscreen.png",
        onscreen_std_error_image: "truth/std-error-onscreen.png",
        gbuffer: format!(
            "{}'s G-buffer (positions from its depth, its normals)",
            t.gbuffer_from
        ),
        mesh: t.mesh_note.clone(),
        cache_dir: t.cache_dir.display().to_string(),
        cache_warning: t.truth.cache_warning.clone(),
        params: t.params,
    }
}
