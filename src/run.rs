//! `portloss run`: one scene through the same pipeline under each profile, then the difference.

use crate::context::{GlContext, Headless};
use crate::measure::image_diff::{self, Image, ImageDiff};
use crate::measure::metrics::{self, ErrorMetrics};
use crate::measure::timing::{self, PassTime, PassTimer};
use crate::output::{self, StagedDir};
use crate::passes::ao::{AoParams, AoPipeline, Method};
use crate::passes::geometry::Surface;
use crate::passes::geometry::{self, GBufferData, GBufferDiff, GeometryPass};
use crate::passes::shade::ShadePass;
use crate::passes::tessellate::{self, Gl4TessCounts};
use crate::passes::{self, FrameParams, PassNeeds, PassPlan, PassRecord};
use crate::profile::{Extension, ProfileKind, Tier};
use crate::render::gl4::Gl4Gpu;
use crate::render::webgl1::Webgl1Gpu;
use crate::render::Gpu;
use crate::render::Spacing;
use crate::scene::{CameraDesc, Mesh, NormalSource, PreparedMesh, Scene, TessNeeds};
use crate::tess::{TessMode, TessOptions};
use crate::truth::{Truth, TruthRequest, TruthSummary};
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The built-in scene `portloss run` renders without `--scene`.
pub const DEFAULT_SCENE: &str = "blob";

#[derive(Debug, Clone)]
pub struct RunOptions {
    /// A built-in scene name or a scene TOML file.
    pub scene: String,
    pub profiles: Vec<ProfileKind>,
    /// A built-in tier name or a tier TOML file (webgl1 only).
    pub tier: String,
    pub size: Option<(u32, u32)>,
    pub out: PathBuf,
    pub warmup_frames: usize,
    pub frames: usize,
    /// Progress lines on stderr.
    pub progress: bool,
    /// Tessellation level L of the webgl1 CPU lattice; gl4 renders the hardware level of
    /// nearest triangle count. None: the scene's highest level (if it tessellates).
    pub tess_level: Option<u32>,
    /// AO methods to run ("ssao", "hbao", "hbao+"). None: the scene's `[needs] ao`.
    pub ao: Option<Vec<String>>,
    /// Parameters of every AO pass and of the ground truth.
    pub ao_params: AoParams,
    /// Rays per pixel of the AO ground truth.
    pub truth_rays: u32,
    /// Compute (or read from the cache) the AO ground truth.
    pub truth: bool,
    /// Where the ground truth is cached; None: [`default_cache_dir`].
    pub cache_dir: Option<PathBuf>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            scene: DEFAULT_SCENE.into(),
            profiles: vec![ProfileKind::Gl4, ProfileKind::Webgl1],
            tier: "desktop".into(),
            size: None,
            out: PathBuf::from("portloss-out"),
            warmup_frames: 2,
            frames: 5,
            progress: true,
            tess_level: None,
            ao: None,
            ao_params: AoParams::default(),
            truth_rays: crate::truth::DEFAULT_RAYS_PER_PIXEL,
            truth: true,
            cache_dir: None,
        }
    }
}

/// The ground-truth cache folder: `$XDG_CACHE_HOME/portloss` when XDG_CACHE_HOME is set (and
/// not empty), else `.portloss-cache` beside the output folder (`<out>/../.portloss-cache`).
pub fn default_cache_dir(out: &Path) -> PathBuf {
    match std::env::var_os("XDG_CACHE_HOME") {
        Some(x) if !x.is_empty() => PathBuf::from(x).join("portloss"),
        _ => {
            let parent = match out.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => PathBuf::from("."),
            };
            parent.join(".portloss-cache")
        }
    }
}

/// The AO methods a run renders: `requested` (validated, duplicates dropped) or the scene's.
pub fn resolve_ao_methods(requested: Option<&[String]>, scene: &Scene) -> Result<Vec<String>> {
    let names: Vec<String> = match requested {
        Some(list) => list.to_vec(),
        None => scene
            .needs
            .ao
            .iter()
            .map(|m| m.name().to_string())
            .collect(),
    };
    let mut out: Vec<String> = Vec::new();
    for n in names {
        let n = n.trim();
        if n.is_empty() {
            continue;
        }
        let name = Method::parse(n)?.name().to_string();
        if !out.contains(&name) {
            out.push(name);
        }
    }
    Ok(out)
}

/// What one AO method rendered under one profile.
pub struct AoMethodRun {
    pub method: String,
    /// The blurred AO (composite input), rows top-down.
    pub ao: Vec<f32>,
    pub final_image: Image,
    pub passes: Vec<PassRecord>,
    /// Per-pass medians under the pass names (linearize-depth, the method, blur, composite).
    pub times: Vec<PassTime>,
}

impl AoMethodRun {
    /// Median over frames of the method's AO passes (linearize-depth to composite).
    pub fn ao_median_ms(&self) -> f64 {
        frame_median(&self.times)
    }
}

/// What one profile rendered and measured.
pub struct ProfileRun {
    pub profile: ProfileKind,
    pub context: String,
    pub tier: Option<Tier>,
    pub extensions_enabled: Vec<Extension>,
    pub passes: Vec<PassRecord>,
    pub times: Vec<PassTime>,
    pub final_image: Image,
    pub gbuffer: GBufferData,
    /// One-off costs outside the frame: mesh upload, and webgl1's CPU tessellation.
    pub level_change: Vec<PassTime>,
    /// One entry per AO method, in the requested order (empty: no AO).
    pub ao: Vec<AoMethodRun>,
}

#[derive(Serialize)]
struct ProfileRecord<'a> {
    profile: &'static str,
    context: &'a str,
    tier: Option<&'a Tier>,
    extensions_enabled: Vec<&'static str>,
    passes_run: &'a [PassRecord],
    times: &'a [PassTime],
    frame_median_ms: f64,
    /// Costs outside the frame (upload; webgl1 CPU tessellation when the level changes).
    outside_frame: &'a [PassTime],
    images: Vec<String>,
    /// What final.png is: the shade pass, or (AO scenes) the composite of the first AO method.
    final_from: String,
    /// One entry per AO method.
    ao: Vec<AoRecord<'a>>,
}

#[derive(Serialize)]
struct AoRecord<'a> {
    method: &'a str,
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
    /// Against the ray-traced ground truth.
    vs_truth: Option<MetricRecord>,
    /// Against the screen-visible ground truth (occluders the G-buffer shows only): the best
    /// a screen-space method could do.
    vs_truth_visible: Option<MetricRecord>,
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
    visible_image: &'static str,
    visible_std_error_image: &'static str,
    gbuffer: String,
    mesh: String,
    cache_dir: String,
    cache_warning: Option<String>,
    params: AoParams,
}

#[derive(Serialize)]
struct SceneRecord<'a> {
    name: &'a str,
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
    compared: &'static str,
    /// Final image, RGB.
    #[serde(rename = "final")]
    final_image: ImageDiff,
    /// The geometry pass's G-buffer.
    geometry: GBufferDiff,
    heat_map: &'static str,
    heat_map_full_scale: f32,
}

#[derive(Serialize)]
struct RunRecord<'a> {
    portloss_version: &'static str,
    scene: SceneRecord<'a>,
    timing: serde_json::Value,
    pass_plan: &'a PassPlan,
    profiles: Vec<ProfileRecord<'a>>,
    difference: Option<DiffRecord>,
    ao_params: Option<AoParams>,
    ao_truth: Option<TruthRecord>,
}

/// What a finished run hands back to the CLI.
pub struct RunSummary {
    pub out: PathBuf,
    pub profiles: Vec<ProfileRun>,
    pub final_diff: Option<ImageDiff>,
    /// The AO ground truth, when one was computed.
    pub truth: Option<Truth>,
}

/// The AO heat maps: nv-flip's magma map of the FLIP error.
const HEAT_MAP_KIND: &str = "FLIP error map, magma colour map (black = 0, light yellow = 1)";

/// truth/std-error.png shows the standard error times this (white = 0.05 or more).
const STD_ERROR_IMAGE_SCALE: f32 = 20.0;

/// Full scale of the heat maps: a difference of 1/8 (32 steps of 8 bits) or more is white.
const HEAT_FULL_SCALE: f32 = 0.125;

pub fn run(opts: &RunOptions) -> Result<RunSummary> {
    if opts.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let mut scene = Scene::resolve(&opts.scene)?;
    if let Some(size) = opts.size {
        scene.size = size;
    }
    let (width, height) = scene.size;
    if width == 0 || height == 0 {
        bail!("--size {width}x{height}: width and height must be at least 1");
    }
    let tier = Tier::resolve(&opts.tier)?;
    if let Some(level) = opts.tess_level {
        // --tess on any scene: it then tessellates (and gets PN's welded normals) at that level.
        scene.needs.tessellation = Some(TessNeeds {
            levels: vec![level as i32],
        });
    }
    let tess_level = scene_tess_level(&scene)?;
    let prepared = scene.load_mesh()?;
    let ao_methods = resolve_ao_methods(opts.ao.as_deref(), &scene)?;
    if !ao_methods.is_empty() {
        opts.ao_params.validate()?;
    }
    let needs = PassNeeds {
        tessellation_levels: scene
            .needs
            .tessellation
            .as_ref()
            .map(|t| t.levels.clone())
            .unwrap_or_default(),
        ao: ao_methods.clone(),
    };
    let plan = passes::plan(&needs);
    let say = |msg: String| {
        if opts.progress {
            eprintln!("portloss: {msg}");
        }
    };
    say(format!(
        "scene `{}`: {} triangles, {}x{}, profiles {}",
        scene.name,
        prepared.mesh.triangle_count(),
        width,
        height,
        opts.profiles
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(" + ")
    ));

    // One process, one EGL display, every profile's context created up front.
    let headless = Headless::open()?;
    let contexts: Vec<GlContext> = opts
        .profiles
        .iter()
        .map(|&p| headless.create(p))
        .collect::<Result<_>>()?;

    let mut runs = Vec::new();
    for ctx in &contexts {
        ctx.make_current()?;
        say(format!("{}: {}", ctx.profile.name(), ctx.describe()));
        let run = match ctx.profile {
            ProfileKind::Gl4 => {
                let mut gpu = Gl4Gpu::new(ctx.gl.clone())?;
                let tess = tess_level
                    .map(|l| gl4_tessellation(&mut gpu, &prepared.mesh, l))
                    .transpose()?;
                render_profile(
                    &mut gpu,
                    ctx,
                    None,
                    &prepared,
                    tess,
                    &scene,
                    opts,
                    &ao_methods,
                    &say,
                )?
            }
            ProfileKind::Webgl1 => {
                let mut gpu = Webgl1Gpu::new(ctx.gl.clone(), tier.clone())?;
                let tess = tess_level
                    .map(|l| webgl1_tessellation(&prepared.mesh, l, opts.frames))
                    .transpose()?;
                let mut run = render_profile(
                    &mut gpu,
                    ctx,
                    Some(&tier),
                    &prepared,
                    tess,
                    &scene,
                    opts,
                    &ao_methods,
                    &say,
                )
                .with_context(|| format!("webgl1 profile, tier `{}`", tier.name))?;
                run.extensions_enabled = gpu.gate().enabled_extensions();
                run
            }
        };
        runs.push(run);
    }

    let diff = match (
        runs.iter().find(|r| r.profile == ProfileKind::Gl4),
        runs.iter().find(|r| r.profile == ProfileKind::Webgl1),
    ) {
        (Some(a), Some(b)) => Some(DiffRecord {
            reference: "gl4",
            compared: "webgl1",
            final_image: image_diff::diff(&a.final_image, &b.final_image)?,
            geometry: geometry::compare(&a.gbuffer, &b.gbuffer),
            heat_map: "diff/final-heat.png",
            heat_map_full_scale: HEAT_FULL_SCALE,
        }),
        _ => None,
    };

    // The AO ground truth, from gl4's G-buffer (else the first profile's).
    let cache_dir = opts
        .cache_dir
        .clone()
        .unwrap_or_else(|| default_cache_dir(&opts.out));
    let mut truth_record = None;
    let truth = if opts.truth && !ao_methods.is_empty() && !runs.is_empty() {
        let base = runs
            .iter()
            .find(|r| r.profile == ProfileKind::Gl4)
            .unwrap_or(&runs[0]);
        let (truth_mesh, mesh_note) = truth_mesh(&prepared.mesh, tess_level)?;
        let truth = compute_truth(
            &TruthRequest {
                mesh: truth_mesh.as_ref().unwrap_or(&prepared.mesh),
                camera: &prepared.camera,
                width,
                height,
                gbuffer: &base.gbuffer,
                params: &opts.ao_params,
                rays_per_pixel: opts.truth_rays,
            },
            &cache_dir,
            &say,
        )?;
        truth_record = Some(TruthRecord {
            summary: truth.summary(),
            image: "truth/ao.png",
            std_error_image: "truth/std-error.png",
            visible_image: "truth/ao-visible.png",
            visible_std_error_image: "truth/std-error-visible.png",
            gbuffer: format!(
                "the {} geometry pass's G-buffer (positions from its depth, its normals)",
                base.profile.name()
            ),
            mesh: mesh_note,
            cache_dir: cache_dir.display().to_string(),
            cache_warning: truth.cache_warning.clone(),
            params: opts.ao_params,
        });
        Some(truth)
    } else {
        None
    };

    say(format!("writing {}", opts.out.display()));
    let staged = StagedDir::new(&opts.out)?;
    if let Some(t) = &truth {
        let png = |v: &[f32]| -> Result<Vec<u8>> {
            output::png_bytes(
                width,
                height,
                &metrics::grey_image(width, height, v).to_rgba8(),
            )
        };
        let se_image = |se: &[f32]| -> Vec<f32> {
            se.iter()
                .map(|e| (e * STD_ERROR_IMAGE_SCALE).min(1.0))
                .collect()
        };
        staged.write("truth/ao.png", &png(&t.ao)?)?;
        staged.write("truth/std-error.png", &png(&se_image(&t.std_error))?)?;
        staged.write("truth/ao-visible.png", &png(&t.ao_visible)?)?;
        staged.write(
            "truth/std-error-visible.png",
            &png(&se_image(&t.std_error_visible))?,
        )?;
    }
    let gl4_run = runs.iter().find(|r| r.profile == ProfileKind::Gl4);
    let depth_range = runs
        .first()
        .map(|r| r.gbuffer.depth_range())
        .unwrap_or((0.0, 1.0));
    let mut profile_records = Vec::new();
    for r in &runs {
        let dir = r.profile.name();
        let mut images = Vec::new();
        for (name, img) in [
            ("final.png", &r.final_image),
            ("normals.png", &r.gbuffer.normal_image()),
            ("depth.png", &r.gbuffer.depth_image(depth_range)),
        ] {
            let rel = format!("{dir}/{name}");
            staged.write(
                &rel,
                &output::png_bytes(img.width, img.height, &img.to_rgba8())?,
            )?;
            images.push(rel);
        }
        let frame_median_ms = frame_median(&r.times);
        let geometry_ms = r
            .times
            .iter()
            .find(|t| t.pass == "geometry")
            .map(|t| t.samples_ms.clone())
            .unwrap_or_default();
        let mut ao_records = Vec::new();
        for m in &r.ao {
            let mut ao_images = Vec::new();
            let grey = metrics::grey_image(width, height, &m.ao);
            let rel = format!("{dir}/ao/{}.png", m.method);
            staged.write(&rel, &output::png_bytes(width, height, &grey.to_rgba8())?)?;
            ao_images.push(rel);
            let rel = format!("{dir}/final-{}.png", m.method);
            staged.write(
                &rel,
                &output::png_bytes(width, height, &m.final_image.to_rgba8())?,
            )?;
            ao_images.push(rel);
            let vs_gl4 = match gl4_run.and_then(|g| g.ao.iter().find(|x| x.method == m.method)) {
                Some(g) if r.profile != ProfileKind::Gl4 => {
                    let reference = metrics::grey_image(width, height, &g.ao);
                    let heat = format!("diff/{}-{dir}-vs-gl4.png", m.method);
                    staged.write(
                        &heat,
                        &output::png_bytes(
                            width,
                            height,
                            &metrics::flip_heat_map(&reference, &grey)?,
                        )?,
                    )?;
                    Some(MetricRecord {
                        reference: format!("gl4 {} AO", m.method),
                        metrics: metrics::compare(&reference, &grey)?,
                        heat_map: heat,
                        heat_map_kind: HEAT_MAP_KIND,
                    })
                }
                _ => None,
            };
            let against = |truth_ao: &[f32], suffix: &str, what: &str| -> Result<MetricRecord> {
                let reference = metrics::grey_image(width, height, truth_ao);
                let heat = format!("diff/{}-{dir}-vs-{suffix}.png", m.method);
                staged.write(
                    &heat,
                    &output::png_bytes(width, height, &metrics::flip_heat_map(&reference, &grey)?)?,
                )?;
                Ok(MetricRecord {
                    reference: what.into(),
                    metrics: metrics::compare(&reference, &grey)?,
                    heat_map: heat,
                    heat_map_kind: HEAT_MAP_KIND,
                })
            };
            let vs_truth = truth
                .as_ref()
                .map(|t| against(&t.ao, "truth", "ray-traced ground truth (truth/ao.png)"))
                .transpose()?;
            let vs_truth_visible = truth
                .as_ref()
                .map(|t| {
                    against(
                        &t.ao_visible,
                        "truth-visible",
                        "screen-visible ray-traced truth: hits the G-buffer shows \
                         (truth/ao-visible.png)",
                    )
                })
                .transpose()?;
            let per_frame: Vec<f64> = (0..geometry_ms.len())
                .map(|i| {
                    geometry_ms[i]
                        + m.times
                            .iter()
                            .map(|t| t.samples_ms.get(i).copied().unwrap_or(0.0))
                            .sum::<f64>()
                })
                .collect();
            ao_records.push(AoRecord {
                method: &m.method,
                passes_run: &m.passes,
                times: &m.times,
                ao_median_ms: m.ao_median_ms(),
                frame_median_ms: timing::median(&per_frame),
                images: ao_images,
                vs_gl4,
                vs_truth,
                vs_truth_visible,
            });
        }
        profile_records.push(ProfileRecord {
            profile: r.profile.name(),
            context: &r.context,
            tier: r.tier.as_ref(),
            extensions_enabled: r.extensions_enabled.iter().map(|e| e.name()).collect(),
            passes_run: &r.passes,
            times: &r.times,
            frame_median_ms,
            outside_frame: &r.level_change,
            images,
            final_from: match r.ao.first() {
                Some(m) => format!(
                    "the composite pass of {} (AO scenes end in the composite; every method's is final-<method>.png)",
                    m.method
                ),
                None => "the shade pass".into(),
            },
            ao: ao_records,
        });
    }
    if let (Some(a), Some(b)) = (runs.first(), runs.get(1)) {
        let heat = image_diff::heat_map(&a.final_image, &b.final_image, HEAT_FULL_SCALE);
        staged.write(
            "diff/final-heat.png",
            &output::png_bytes(width, height, &heat)?,
        )?;
        let (pa, pb) = (a.final_image.to_rgba8(), b.final_image.to_rgba8());
        let (w, h, sbs) = output::side_by_side(&[
            (width, height, &pa),
            (width, height, &pb),
            (width, height, &heat),
        ]);
        staged.write("side-by-side.png", &output::png_bytes(w, h, &sbs)?)?;
    }
    let record = RunRecord {
        portloss_version: env!("CARGO_PKG_VERSION"),
        scene: SceneRecord {
            name: &scene.name,
            description_file: scene.file.as_ref().map(|p| p.display().to_string()),
            mesh: &prepared.source,
            triangles: prepared.mesh.triangle_count(),
            vertices: prepared.mesh.vertex_count(),
            normals: prepared.normals,
            warnings: &prepared.warnings,
            camera: prepared.camera,
            size: [width, height],
        },
        timing: serde_json::json!({
            "clock": timing::CLOCK,
            "warmup_frames": opts.warmup_frames,
            "measured_frames": opts.frames,
            "statistic": "median over measured frames",
        }),
        pass_plan: &plan,
        profiles: profile_records,
        difference: diff,
        ao_params: (!ao_methods.is_empty()).then_some(opts.ao_params),
        ao_truth: truth_record,
    };
    let json = serde_json::to_string_pretty(&record).context("cannot serialize run.json")?;
    staged.write("run.json", json.as_bytes())?;
    let out = staged.commit()?;
    let final_diff = record.difference.as_ref().map(|d| d.final_image.clone());
    Ok(RunSummary {
        out,
        profiles: runs,
        final_diff,
        truth,
    })
}

fn frame_median(times: &[PassTime]) -> f64 {
    let frames = times.first().map(|t| t.samples_ms.len()).unwrap_or(0);
    let per_frame: Vec<f64> = (0..frames)
        .map(|i| times.iter().map(|t| t.samples_ms[i]).sum())
        .collect();
    timing::median(&per_frame)
}

/// The level a scene is tessellated at: its highest requested level, or None when it does not
/// tessellate. An error when the webgl1 CPU lattice cannot take it.
pub(crate) fn scene_tess_level(scene: &Scene) -> Result<Option<u32>> {
    let Some(t) = &scene.needs.tessellation else {
        return Ok(None);
    };
    let level = t.levels.iter().copied().max().unwrap_or(0);
    if level < 0 || level as u32 > crate::tess::MAX_LEVEL {
        bail!(
            "scene `{}`: tessellation level {level}: the webgl1 CPU lattice takes levels 0 to {}",
            scene.name,
            crate::tess::MAX_LEVEL
        );
    }
    Ok(Some(level as u32))
}

/// The tessellate pass as prepared for one profile: what to upload, how the geometry pass draws
/// it, and the pass's record.
pub(crate) struct Tessellation {
    pub(crate) mesh: Mesh,
    pub(crate) surface: Surface,
    pub(crate) record: PassRecord,
    /// Work done once per level change, timed apart from the frame (webgl1's CPU lattice).
    pub(crate) level_change: Vec<PassTime>,
}

/// gl4: the hardware level whose triangle count is nearest the webgl1 lattice level's.
pub(crate) fn gl4_tessellation(
    gpu: &mut Gl4Gpu,
    mesh: &Mesh,
    lattice_level: u32,
) -> Result<Tessellation> {
    let spacing = Spacing::EqualSpacing;
    let counts = Gl4TessCounts::measure(gpu, spacing)?;
    let level = counts.nearest_to_lattice(lattice_level);
    let program = gpu.tess_program(spacing)?;
    Ok(Tessellation {
        mesh: tessellate::patch_mesh(mesh),
        surface: Surface::Patches {
            program,
            level: level as f32,
        },
        record: PassRecord {
            pass: "tessellate",
            fallback: None,
            params: serde_json::json!({
                "path": "hardware: GL_PATCHES, pn.tesc sets the levels, pn.tese evaluates the PN patch (runs inside the geometry pass)",
                "spacing": spacing.glsl(),
                "level": level,
                "triangles_per_patch": counts.at(level as f32),
                "paired_with_webgl1_lattice_level": lattice_level,
                "lattice_triangles_per_patch": 4u64.pow(lattice_level),
                "pairing": "the hardware level of nearest triangle count (hardware levels and lattice levels are different tessellations)",
                "triangles": counts.at(level as f32) * mesh.triangle_count() as u64,
            }),
        },
        level_change: vec![],
    })
}

/// webgl1: the CPU lattice, one-shot, timed (median of `runs`) as the cost of a level change.
pub(crate) fn webgl1_tessellation(mesh: &Mesh, level: u32, runs: usize) -> Result<Tessellation> {
    let options = TessOptions {
        level,
        mode: TessMode::OneShot,
        threads: 1,
    };
    let mut samples = Vec::new();
    let mut out = crate::tess::tessellate(mesh, &options)?;
    for _ in 0..runs.max(1) {
        let start = std::time::Instant::now();
        out = crate::tess::tessellate(mesh, &options)?;
        samples.push(start.elapsed().as_secs_f64() * 1e3);
    }
    Ok(Tessellation {
        mesh: out.to_mesh(),
        surface: Surface::Triangles,
        record: PassRecord {
            pass: "tessellate",
            fallback: Some(
                "WebGL 1 has no tessellation shaders: the original PN patch evaluated on the CPU on the \
                 lattice of L midpoint splits (one-shot), uploaded as triangles"
                    .into(),
            ),
            params: serde_json::json!({
                "path": "cpu lattice, one-shot",
                "level": level,
                "triangles_per_patch": 4u64.pow(level),
                "triangles": out.triangle_count(),
                "vertices": out.vertex_count(),
                "threads": 1,
            }),
        },
        level_change: vec![PassTime {
            pass: "tessellate (cpu, per level change)".into(),
            median_ms: timing::median(&samples),
            samples_ms: samples,
        }],
    })
}

/// The mesh the AO ground truth traces, and what it is, for the record. Untessellated: the
/// scene's mesh (None: use it as is). Tessellated: the CPU PN lattice at the webgl1 level (gl4
/// renders the hardware level of nearest triangle count; the lattice is the closest CPU mesh).
pub(crate) fn truth_mesh(mesh: &Mesh, tess_level: Option<u32>) -> Result<(Option<Mesh>, String)> {
    match tess_level {
        None => Ok((
            None,
            format!(
                "the scene's mesh as uploaded ({} triangles)",
                mesh.triangle_count()
            ),
        )),
        Some(level) => {
            let out = crate::tess::tessellate(
                mesh,
                &TessOptions {
                    level,
                    mode: TessMode::OneShot,
                    threads: 1,
                },
            )?;
            let m = out.to_mesh();
            let note = format!(
                "the CPU PN lattice at level {level} ({} triangles), one-shot: the webgl1 mesh and \
                 the closest CPU mesh to gl4's hardware tessellation at the paired level (the \
                 hardware pattern differs, so gl4's surface is not traced exactly)",
                m.triangle_count()
            );
            Ok((Some(m), note))
        }
    }
}

/// The AO ground truth through the cache in `cache_dir`, with progress lines while it runs.
pub fn compute_truth(
    req: &TruthRequest<'_>,
    cache_dir: &Path,
    say: &(dyn Fn(String) + Sync),
) -> Result<Truth> {
    let key = crate::truth::cache_key(req);
    let cached = crate::truth::cache_path(cache_dir, key).exists();
    let covered = req.gbuffer.depth.iter().filter(|d| **d > 0.0).count();
    say(format!(
        "AO ground truth: {} rays/pixel over {covered} covered pixels of {}x{}{} (about {:.0} s at 2 M rays/s on 2 cores)",
        req.rays_per_pixel,
        req.width,
        req.height,
        if cached { ", cache file present" } else { "" },
        covered as f64 * req.rays_per_pixel as f64 / 2.0e6
    ));
    let done = std::sync::atomic::AtomicBool::new(false);
    let start = std::time::Instant::now();
    let truth = std::thread::scope(|s| {
        s.spawn(|| {
            let mut last = 0u64;
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                std::thread::sleep(std::time::Duration::from_millis(200));
                let secs = start.elapsed().as_secs();
                if secs >= last + 15 {
                    last = secs;
                    say(format!("AO ground truth: still tracing, {secs} s"));
                }
            }
        });
        let t = crate::truth::ground_truth_cached(req, cache_dir);
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        t
    })?;
    say(format!(
        "AO ground truth: {} in {:.1} s (std error mean {:.4}, p99 {:.4}; mean AO {:.4}, \
         screen-visible {:.4}); cache {}",
        if truth.from_cache {
            "read from the cache"
        } else {
            "traced"
        },
        start.elapsed().as_secs_f64(),
        truth.std_error_mean,
        truth.std_error_p99,
        truth.ao_mean,
        truth.ao_visible_mean,
        cache_dir.display()
    ));
    if let Some(w) = &truth.cache_warning {
        say(format!("warning: {w}"));
    }
    Ok(truth)
}

/// Render the scene's frames under one profile and read the results back.
#[allow(clippy::too_many_arguments)]
fn render_profile(
    gpu: &mut dyn Gpu,
    ctx: &GlContext,
    tier: Option<&Tier>,
    prepared: &PreparedMesh,
    tess: Option<Tessellation>,
    scene: &Scene,
    opts: &RunOptions,
    ao_methods: &[String],
    say: &dyn Fn(String),
) -> Result<ProfileRun> {
    let (width, height) = scene.size;
    let frame = FrameParams::from_camera(&prepared.camera, width, height);
    let geometry_pass = GeometryPass::new(gpu, width, height)?;
    // AO scenes end in the composite pass: no shade pass is built.
    let shade_pass = if ao_methods.is_empty() {
        Some(ShadePass::new(gpu, width, height)?)
    } else {
        None
    };
    let pipelines: Vec<AoPipeline> = ao_methods
        .iter()
        .map(|m| {
            AoPipeline::new(gpu, m, &opts.ao_params, width, height, &geometry_pass)
                .with_context(|| format!("AO method {m}"))
        })
        .collect::<Result<_>>()?;
    let mut ao_timers: Vec<PassTimer> = pipelines.iter().map(|_| PassTimer::new()).collect();
    let (draw_mesh, surface) = match &tess {
        Some(t) => (&t.mesh, &t.surface),
        None => (&prepared.mesh, &Surface::Triangles),
    };
    gpu.finish();
    let upload_start = std::time::Instant::now();
    let mesh = gpu.upload_mesh(draw_mesh)?;
    gpu.finish();
    let upload_ms = upload_start.elapsed().as_secs_f64() * 1e3;
    let mut level_change = tess
        .as_ref()
        .map(|t| t.level_change.clone())
        .unwrap_or_default();
    level_change.push(PassTime {
        pass: "upload".into(),
        median_ms: upload_ms,
        samples_ms: vec![upload_ms],
    });

    let mut timer = PassTimer::new();
    let total = opts.warmup_frames + opts.frames;
    for i in 0..total {
        timer.recording = i >= opts.warmup_frames;
        timer.time(gpu, "geometry", |g| {
            geometry_pass.draw_surface(g, &mesh, &frame, surface)
        })?;
        if let Some(shade_pass) = &shade_pass {
            timer.time(gpu, "shade", |g| shade_pass.draw(g, &geometry_pass))?;
        }
        for (p, t) in pipelines.iter().zip(ao_timers.iter_mut()) {
            t.recording = timer.recording;
            p.draw(gpu, &geometry_pass, &frame, t)?;
        }
        if total > 3 {
            say(format!(
                "{}: frame {}/{total}{}",
                ctx.profile.name(),
                i + 1,
                if timer.recording { "" } else { " (warm-up)" }
            ));
        }
    }
    let mut ao = Vec::new();
    for (p, t) in pipelines.iter().zip(&ao_timers) {
        ao.push(AoMethodRun {
            method: p.method().name().to_string(),
            ao: p.read_ao(gpu)?,
            final_image: p.read_final(gpu)?,
            passes: p.records(),
            times: t.summary(),
        });
    }
    let final_image = match (&shade_pass, ao.first()) {
        (Some(shade_pass), _) => {
            let final_bytes = gpu.read_rgba8(&shade_pass.output)?;
            Image::from_gl_rgba8(width, height, &final_bytes)
        }
        (None, Some(first)) => first.final_image.clone(),
        (None, None) => bail!("no shade pass and no AO method: nothing makes the final image"),
    };
    let gbuffer = geometry_pass.read(gpu, frame.far)?;
    let mut passes = vec![geometry_pass.record(gpu, &mesh)];
    if let Some(shade_pass) = &shade_pass {
        passes.push(shade_pass.record());
    }
    if let Some(t) = tess {
        passes.insert(0, t.record);
    }
    gpu.delete_mesh(mesh);
    Ok(ProfileRun {
        profile: ctx.profile,
        context: ctx.describe(),
        tier: tier.cloned(),
        extensions_enabled: vec![],
        passes,
        times: timer.summary(),
        final_image,
        gbuffer,
        level_change,
        ao,
    })
}
