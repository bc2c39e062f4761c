//! `portloss run`: one scene through the same pipeline under each profile, then the difference.

use crate::context::{GlContext, Headless};
use crate::measure::image_diff::{self, Image, ImageDiff};
use crate::measure::timing::{self, PassTime, PassTimer};
use crate::output::{self, StagedDir};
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
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::PathBuf;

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
        }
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
}

/// What a finished run hands back to the CLI.
pub struct RunSummary {
    pub out: PathBuf,
    pub profiles: Vec<ProfileRun>,
    pub final_diff: Option<ImageDiff>,
}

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
    let tess_level = match &scene.needs.tessellation {
        None => None,
        Some(t) => {
            let level = t.levels.iter().copied().max().unwrap_or(0);
            if level < 0 || level as u32 > crate::tess::MAX_LEVEL {
                bail!(
                    "scene `{}`: tessellation level {level}: the webgl1 CPU lattice takes levels 0 to {}",
                    scene.name,
                    crate::tess::MAX_LEVEL
                );
            }
            Some(level as u32)
        }
    };
    let prepared = scene.load_mesh()?;
    let needs = PassNeeds {
        tessellation_levels: scene
            .needs
            .tessellation
            .as_ref()
            .map(|t| t.levels.clone())
            .unwrap_or_default(),
        ao: scene
            .needs
            .ao
            .iter()
            .map(|m| m.name().to_string())
            .collect(),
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
                render_profile(&mut gpu, ctx, None, &prepared, tess, &scene, opts, &say)?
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

    say(format!("writing {}", opts.out.display()));
    let staged = StagedDir::new(&opts.out)?;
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
    };
    let json = serde_json::to_string_pretty(&record).context("cannot serialize run.json")?;
    staged.write("run.json", json.as_bytes())?;
    let out = staged.commit()?;
    let final_diff = record.difference.as_ref().map(|d| d.final_image.clone());
    Ok(RunSummary {
        out,
        profiles: runs,
        final_diff,
    })
}

fn frame_median(times: &[PassTime]) -> f64 {
    let frames = times.first().map(|t| t.samples_ms.len()).unwrap_or(0);
    let per_frame: Vec<f64> = (0..frames)
        .map(|i| times.iter().map(|t| t.samples_ms[i]).sum())
        .collect();
    timing::median(&per_frame)
}

/// The tessellate pass as prepared for one profile: what to upload, how the geometry pass draws
/// it, and the pass's record.
struct Tessellation {
    mesh: Mesh,
    surface: Surface,
    record: PassRecord,
    /// Work done once per level change, timed apart from the frame (webgl1's CPU lattice).
    level_change: Vec<PassTime>,
}

/// gl4: the hardware level whose triangle count is nearest the webgl1 lattice level's.
fn gl4_tessellation(gpu: &mut Gl4Gpu, mesh: &Mesh, lattice_level: u32) -> Result<Tessellation> {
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
fn webgl1_tessellation(mesh: &Mesh, level: u32, runs: usize) -> Result<Tessellation> {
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
    say: &dyn Fn(String),
) -> Result<ProfileRun> {
    let (width, height) = scene.size;
    let frame = FrameParams::from_camera(&prepared.camera, width, height);
    let geometry_pass = GeometryPass::new(gpu, width, height)?;
    let shade_pass = ShadePass::new(gpu, width, height)?;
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
        timer.time(gpu, "shade", |g| shade_pass.draw(g, &geometry_pass))?;
        if total > 3 {
            say(format!(
                "{}: frame {}/{total}{}",
                ctx.profile.name(),
                i + 1,
                if timer.recording { "" } else { " (warm-up)" }
            ));
        }
    }
    let final_bytes = gpu.read_rgba8(&shade_pass.output)?;
    let final_image = Image::from_gl_rgba8(width, height, &final_bytes);
    let gbuffer = geometry_pass.read(gpu, frame.far)?;
    let mut passes = vec![geometry_pass.record(gpu, &mesh), shade_pass.record()];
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
    })
}
