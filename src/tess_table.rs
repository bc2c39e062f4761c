//! `portloss tess`: accuracy against cost of PN tessellation, one row per profile, mode and level.
//!
//! gl4 rows: the hardware path at level n (draw time of the tessellated geometry pass), its
//! triangles as transform feedback captured them, their distance from the exact PN surface, and
//! the agreement of the TES with the CPU PN module at the TES's own coordinates.
//! webgl1 rows: the CPU lattice at level L, with CPU tessellation, upload (through the gate) and
//! draw timed apart; `time_ms` is their sum, what a level change costs a WebGL 1 frame.

use crate::context::Headless;
use crate::measure::timing::median;
use crate::passes::geometry::{GeometryPass, Surface};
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
    /// Explicit levels for every profile; None: the defaults below.
    pub levels: Option<Vec<f32>>,
    pub spacing: Spacing,
    pub tier: Tier,
    pub size: (u32, u32),
    pub frames: usize,
}

/// Default levels: webgl1's lattice 0–3 (the thesis' range), gl4's hardware levels up to 64.
pub const DEFAULT_WEBGL1_LEVELS: [f32; 4] = [0.0, 1.0, 2.0, 3.0];
pub const DEFAULT_GL4_LEVELS: [f32; 9] = [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 16.0, 32.0, 64.0];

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

/// Build the table for a mesh seen through `camera`.
pub fn tess_table(
    mesh: &Mesh,
    camera: &CameraDesc,
    opts: &TessTableOptions,
) -> Result<Vec<TessRow>> {
    if opts.frames == 0 {
        bail!("--frames must be at least 1");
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
                rows.extend(webgl1_rows(&mut gpu, mesh, &frame, &levels, opts)?);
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
        if requested < 0.0 || requested.fract() != 0.0 {
            bail!(
                "webgl1 tessellation level {requested}: the CPU lattice takes whole levels 0 to {}",
                crate::tess::MAX_LEVEL
            );
        }
        let level = requested as u32;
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
        "{:<7} {:<16} {:>5} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>8}\n",
        "profile", "mode", "level", "triangles", "vertices", "time_ms", "cpu_ms", "upload", "draw_ms",
        "err_max", "err_rms", "agree_max", "agree_rms", "agree_deg"
    );
    for r in rows {
        let mode: String = r.mode.chars().take(16).collect();
        s.push_str(&format!(
            "{:<7} {:<16} {:>5} {:>9} {:>9} {:>9.3} {:>8} {:>8} {:>8.3} {:>10.3e} {:>10.3e} {:>10} {:>10} {:>8}\n",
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
