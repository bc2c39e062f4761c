//! `portloss tess`: accuracy against cost of PN tessellation, one row per profile, mode and level.
//!
//! gl4 rows: the hardware path at level n (draw time of the tessellated geometry pass), its
//! triangles as transform feedback captured them, their distance from the exact PN surface, and
//! the agreement of the TES with the CPU PN module at the TES's own coordinates.
//! webgl1 rows: the CPU lattice at level L, with CPU tessellation, upload (through the gate) and
//! draw timed apart; `time_ms` is their sum, what a level change costs a WebGL 1 frame.
//! webgl1 vertex-shader rows (`vertex_shader`): the same lattice evaluated in
//! `glsl_es2/pn_lattice.vert` ([`crate::passes::tess_vs`]), instanced or replicated as the tier
//! allows; `time_ms` = draw, `upload_ms` = the one-time upload, `vertices` = vertex-shader
//! invocations (`3·4^L` per patch, none shared); agreement columns from the shader's capture
//! against the CPU PN module where the tier has highp fragments.

use crate::context::Headless;
use crate::measure::timing::median;
use crate::passes::geometry::{GeometryPass, Surface};
use crate::passes::tess_vs::{self, VertexShaderTess, VsFeed};
use crate::passes::tessellate::{self, Agreement, Gl4TessCounts};
use crate::passes::FrameParams;
use crate::profile::{ProfileKind, Tier};
use crate::render::gl4::Gl4Gpu;
use crate::render::webgl1::Webgl1Gpu;
use crate::render::{Gpu, Spacing};
use crate::scene::{CameraDesc, Mesh};
use crate::tess::{TessMode, TessOptions};
use anyhow::{bail, Result};
use serde::Serialize;
use std::time::Instant;

#[derive(Debug, Clone)]
pub struct TessTableOptions {
    pub profiles: Vec<ProfileKind>,
    /// webgl1 mode; gl4 rows are always the hardware path.
    pub mode: TessMode,
    /// webgl1 rows from the vertex-shader path ([`crate::passes::tess_vs`]) instead of the CPU
    /// tessellator (`mode` must then be one-shot: the shader evaluates the original patch).
    pub vertex_shader: bool,
    /// Explicit levels for every profile; None: the defaults below.
    pub levels: Option<Vec<f32>>,
    pub spacing: Spacing,
    pub tier: Tier,
    pub size: (u32, u32),
    pub frames: usize,
}

/// Default levels: webgl1's lattice 0–3 (the thesis' range); gl4's hardware levels up to 16
/// (384 triangles a patch, beyond the lattice's 64 at L=3). Higher levels on request: on llvmpipe
/// a 980-patch mesh at level 32 takes about 23 s a frame.
pub const DEFAULT_WEBGL1_LEVELS: [f32; 4] = [0.0, 1.0, 2.0, 3.0];
pub const DEFAULT_GL4_LEVELS: [f32; 7] = [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 16.0];

#[derive(Debug, Clone, Serialize)]
pub struct TessRow {
    pub profile: &'static str,
    pub mode: &'static str,
    pub level: f32,
    pub triangles: usize,
    pub vertices: usize,
    /// Median ms: gl4 = draw; webgl1 = cpu + upload + draw.
    pub time_ms: f64,
    pub cpu_ms: Option<f64>,
    pub upload_ms: Option<f64>,
    pub draw_ms: f64,
    pub err_max_rel: f64,
    pub err_rms_rel: f64,
    pub agree_pos_max_rel: Option<f64>,
    pub agree_pos_rms_rel: Option<f64>,
    pub agree_normal_max_deg: Option<f64>,
    /// Warnings for this row (a clamped level, ...).
    pub note: Option<String>,
}

fn time_median(frames: usize, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    let mut samples = Vec::with_capacity(frames);
    f()?; // warm-up
    for _ in 0..frames {
        let start = Instant::now();
        f()?;
        samples.push(start.elapsed().as_secs_f64() * 1e3);
    }
    Ok(median(&samples))
}

/// As [`time_median`], for closures that time their own part (returning milliseconds).
fn time_median_inner(frames: usize, mut f: impl FnMut() -> Result<f64>) -> Result<f64> {
    f()?; // warm-up
    let samples = (0..frames).map(|_| f()).collect::<Result<Vec<f64>>>()?;
    Ok(median(&samples))
}

/// Build the table for a mesh seen through `camera`.
pub fn tess_table(
    mesh: &Mesh,
    camera: &CameraDesc,
    opts: &TessTableOptions,
) -> Result<Vec<TessRow>> {
    if opts.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if opts.vertex_shader && opts.mode != TessMode::OneShot {
        bail!("the vertex-shader path evaluates the original patch: it has no recursive mode");
    }
    let headless = Headless::open()?;
    let (w, h) = opts.size;
    let frame = FrameParams::from_camera(camera, w, h);
    let mut rows = Vec::new();
    for &profile in &opts.profiles {
        let ctx = headless.create(profile)?;
        ctx.make_current()?;
        match profile {
            ProfileKind::Gl4 => {
                let levels = opts.levels.clone().unwrap_or(DEFAULT_GL4_LEVELS.to_vec());
                let mut gpu = Gl4Gpu::new(ctx.gl.clone())?;
                rows.extend(gl4_rows(&mut gpu, mesh, &frame, &levels, opts)?);
            }
            ProfileKind::Webgl1 => {
                let levels = opts
                    .levels
                    .clone()
                    .unwrap_or(DEFAULT_WEBGL1_LEVELS.to_vec());
                let mut gpu = Webgl1Gpu::new(ctx.gl.clone(), opts.tier.clone())?;
                if opts.vertex_shader {
                    rows.extend(webgl1_vs_rows(&mut gpu, mesh, &frame, &levels, opts)?);
                } else {
                    rows.extend(webgl1_rows(&mut gpu, mesh, &frame, &levels, opts)?);
                }
            }
        }
    }
    Ok(rows)
}

fn gl4_rows(
    gpu: &mut Gl4Gpu,
    mesh: &Mesh,
    frame: &FrameParams,
    levels: &[f32],
    opts: &TessTableOptions,
) -> Result<Vec<TessRow>> {
    let patch_mesh = tessellate::patch_mesh(mesh);
    let counts = Gl4TessCounts::measure(gpu, opts.spacing)?;
    let max = tessellate::driver_max_level(gpu);
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let program = gpu.tess_program(opts.spacing)?;
    let uploaded = gpu.upload_mesh(&patch_mesh)?;
    let mut rows = Vec::new();
    for &requested in levels {
        let (level, note) = tessellate::gl4_level(requested, max)?;
        let surface = Surface::Patches { program, level };
        let draw_ms = time_median(opts.frames, || {
            gpu.finish();
            geometry.draw_surface(gpu, &uploaded, frame, &surface)?;
            gpu.finish();
            Ok(())
        })?;
        let capture = tessellate::capture_tes(gpu, &patch_mesh, level, opts.spacing, &counts)?;
        let Agreement {
            pos_max_rel,
            pos_rms_rel,
            normal_max_deg,
            ..
        } = tessellate::agreement(&patch_mesh, &capture);
        let err = tessellate::surface_error(&patch_mesh, tessellate::captured_triangles(&capture));
        rows.push(TessRow {
            profile: "gl4",
            mode: opts.spacing.glsl(),
            level,
            triangles: capture.triangle_count(),
            vertices: capture.vertex_count(),
            time_ms: draw_ms,
            cpu_ms: None,
            upload_ms: None,
            draw_ms,
            err_max_rel: err.max_rel,
            err_rms_rel: err.rms_rel,
            agree_pos_max_rel: Some(pos_max_rel),
            agree_pos_rms_rel: Some(pos_rms_rel),
            agree_normal_max_deg: Some(normal_max_deg),
            note,
        });
    }
    gpu.delete_mesh(uploaded);
    Ok(rows)
}

fn whole_level(requested: f32) -> Result<u32> {
    if requested < 0.0 || requested.fract() != 0.0 || requested > crate::tess::MAX_LEVEL as f32 {
        bail!(
            "webgl1 tessellation level {requested}: the lattice takes whole levels 0 to {}",
            crate::tess::MAX_LEVEL
        );
    }
    Ok(requested as u32)
}

fn webgl1_vs_rows(
    gpu: &mut Webgl1Gpu,
    mesh: &Mesh,
    frame: &FrameParams,
    levels: &[f32],
    opts: &TessTableOptions,
) -> Result<Vec<TessRow>> {
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let mut vs = VertexShaderTess::new(gpu, mesh)?;
    let patch_mesh = tessellate::patch_mesh(mesh);
    let mut rows = Vec::new();
    for &requested in levels {
        let level = whole_level(requested)?;
        // The one-time upload of what this level draws from: instanced, the corner buffer and
        // the level's lattice block; replicated, the level's replicated vertex buffers (built on
        // the CPU and uploaded).
        let upload_ms = time_median_inner(opts.frames, || {
            vs.release(gpu);
            gpu.finish();
            let start = Instant::now();
            vs.prepare(gpu, level)?;
            gpu.finish();
            Ok(start.elapsed().as_secs_f64() * 1e3)
        })?;
        let draw_ms = time_median(opts.frames, || {
            gpu.finish();
            vs.draw(gpu, &geometry, frame, level)?;
            gpu.finish();
            Ok(())
        })?;
        let agreement = if gpu.fragment_highp() {
            let capture = vs.capture(gpu, level)?;
            Some(tess_vs::capture_agreement(mesh, &capture))
        } else {
            None
        };
        // The same lattice as the CPU one-shot path: its error against the exact surface.
        let out = crate::tess::tessellate(mesh, &TessOptions::new(level))?;
        let err = tessellate::surface_error(&patch_mesh, tessellate::lattice_triangles(&out));
        let feed = vs.feed();
        rows.push(TessRow {
            profile: "webgl1",
            mode: match feed {
                VsFeed::Instanced => "vertex-shader (instanced)",
                VsFeed::Replicated => "vertex-shader (replicated)",
            },
            level: level as f32,
            triangles: out.triangle_count(),
            vertices: vs.vertices_per_frame(level),
            time_ms: draw_ms,
            cpu_ms: None,
            upload_ms: Some(upload_ms),
            draw_ms,
            err_max_rel: err.max_rel,
            err_rms_rel: err.rms_rel,
            agree_pos_max_rel: agreement.map(|a| a.pos_max_rel),
            agree_pos_rms_rel: agreement.map(|a| a.pos_rms_rel),
            agree_normal_max_deg: agreement.map(|a| a.normal_max_deg),
            note: Some(match feed {
                VsFeed::Instanced => format!(
                    "level change is free (no upload, no CPU work: attribute 0 moves to the level's \
                     lattice block); upload_ms is once per mesh; vertices = vertex-shader \
                     invocations (3·4^L per patch, none shared); err = the CPU lattice's{}",
                    agree_note(&agreement)
                ),
                VsFeed::Replicated => format!(
                    "no ANGLE_instanced_arrays: corners replicated into every vertex ({} MB at this \
                     level); a level change re-uploads them (upload_ms, CPU build included); \
                     vertices = vertex-shader invocations; err = the CPU lattice's{}",
                    vs.uploaded_bytes() as f64 / 1e6,
                    agree_note(&agreement)
                ),
            }),
        });
    }
    vs.release(gpu);
    Ok(rows)
}

fn agree_note(a: &Option<Agreement>) -> &'static str {
    match a {
        Some(_) => "; agree = the shader's capture against the CPU PN module at the same points",
        None => "; no agreement check (the tier has no highp fragments to carry f32 varyings)",
    }
}

fn webgl1_rows(
    gpu: &mut Webgl1Gpu,
    mesh: &Mesh,
    frame: &FrameParams,
    levels: &[f32],
    opts: &TessTableOptions,
) -> Result<Vec<TessRow>> {
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let mut rows = Vec::new();
    for &requested in levels {
        let level = whole_level(requested)?;
        let tess_opts = TessOptions {
            level,
            mode: opts.mode,
            threads: 1,
        };
        let mut out = crate::tess::tessellate(mesh, &tess_opts)?;
        let cpu_ms = time_median(opts.frames, || {
            out = crate::tess::tessellate(mesh, &tess_opts)?;
            Ok(())
        })?;
        let tess_mesh = out.to_mesh();
        let upload_ms = time_median(opts.frames, || {
            gpu.finish();
            let m = gpu.upload_mesh(&tess_mesh)?;
            gpu.finish();
            gpu.delete_mesh(m);
            Ok(())
        })?;
        let uploaded = gpu.upload_mesh(&tess_mesh)?;
        let draw_ms = time_median(opts.frames, || {
            gpu.finish();
            geometry.draw(gpu, &uploaded, frame)?;
            gpu.finish();
            Ok(())
        })?;
        gpu.delete_mesh(uploaded);
        let patch_mesh = tessellate::patch_mesh(mesh);
        let err = tessellate::surface_error(&patch_mesh, tessellate::lattice_triangles(&out));
        rows.push(TessRow {
            profile: "webgl1",
            mode: match opts.mode {
                TessMode::OneShot => "oneshot",
                TessMode::Recursive => "recursive (thesis re-fit, not the GPU surface)",
            },
            level: level as f32,
            triangles: out.triangle_count(),
            vertices: out.vertex_count(),
            time_ms: cpu_ms + upload_ms + draw_ms,
            cpu_ms: Some(cpu_ms),
            upload_ms: Some(upload_ms),
            draw_ms,
            err_max_rel: err.max_rel,
            err_rms_rel: err.rms_rel,
            agree_pos_max_rel: None,
            agree_pos_rms_rel: None,
            agree_normal_max_deg: None,
            note: None,
        });
    }
    Ok(rows)
}

/// The rows as an aligned text table.
pub fn format_table(rows: &[TessRow]) -> String {
    let opt = |v: Option<f64>, prec: usize| {
        v.map(|x| format!("{x:.prec$e}"))
            .unwrap_or_else(|| "-".into())
    };
    let mut s = format!(
        "{:<7} {:<26} {:>5} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>8}\n",
        "profile", "mode", "level", "triangles", "vertices", "time_ms", "cpu_ms", "upload", "draw_ms",
        "err_max", "err_rms", "agree_max", "agree_rms", "agree_deg"
    );
    for r in rows {
        let mode: String = r.mode.chars().take(26).collect();
        s.push_str(&format!(
            "{:<7} {:<26} {:>5} {:>9} {:>9} {:>9.3} {:>8} {:>8} {:>8.3} {:>10.3e} {:>10.3e} {:>10} {:>10} {:>8}\n",
            r.profile,
            mode,
            r.level,
            r.triangles,
            r.vertices,
            r.time_ms,
            r.cpu_ms.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
            r.upload_ms.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
            r.draw_ms,
            r.err_max_rel,
            r.err_rms_rel,
            opt(r.agree_pos_max_rel, 2),
            opt(r.agree_pos_rms_rel, 2),
            r.agree_normal_max_deg.map(|v| format!("{v:.4}")).unwrap_or_else(|| "-".into()),
        ));
        if let Some(note) = &r.note {
            s.push_str(&format!("        note: {note}\n"));
        }
    }
    s
}
