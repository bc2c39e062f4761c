//! The work of `portloss tess`: accuracy against cost of PN tessellation, one row per profile,
//! mode and level ([`tess_table`], from a [`TessPlan`]).
//!
//! gl4 rows: the hardware path at level n (draw time of the tessellated geometry pass), its
//! triangles as transform feedback captured them, their distance from the exact PN surface, and
//! the agreement of the TES with the CPU PN module at the TES's own coordinates.
//! webgl1 rows: the CPU lattice at level L, with CPU tessellation, upload (through the gate) and
//! draw timed apart; `time_ms` is their sum, what a level change costs a WebGL 1 frame.
//! webgl1 vertex-shader rows ([`TessPath::VertexShader`]): the same lattice evaluated in
//! `glsl_es2/pn_lattice.vert` ([`crate::passes::tess_vs`]), instanced or replicated as the tier
//! allows; `time_ms` = draw, `upload_ms` = the one-time upload, `vertices` = vertex-shader
//! invocations (`3·4^L` per patch, none shared); agreement columns from the shader's capture
//! against the CPU PN module where the tier has highp fragments.
//! webgl2 and webgpu rows: their lattices (vertex shader, compute pass).

use super::{Backend, Rig, Under};
use crate::measure::timing::median;
use crate::passes::geometry::{GeometryPass, Surface};
use crate::passes::tess_instanced;
use crate::passes::tess_vs::{self, VertexShaderTess, VsFeed};
use crate::passes::tessellate::{self, Agreement, Gl4TessCounts};
use crate::passes::FrameParams;
use crate::profile::ProfileKind;
use crate::render::native::NativeGpu;
use crate::render::webgl1::Webgl1Gpu;
use crate::render::{Gpu, Spacing};
use crate::scene::Mesh;
use crate::tess::{TessMode, TessOptions};
use anyhow::{bail, Result};
use serde::Serialize;
use std::time::Instant;

/// What a tessellation table measures: which profiles (and tiers), levels, paths and frames.
#[derive(Debug, Clone)]
pub struct TessPlan {
    /// Levels; empty: [`DEFAULT_GL4_LEVELS`] for gl4, [`DEFAULT_WEBGL1_LEVELS`] for the lattices.
    pub levels: Vec<f32>,
    /// The profiles and tiers, one rig each, in this order.
    pub unders: Vec<Under>,
    /// The webgl1 path (gl4 rows are always the hardware path).
    pub tess_mode: TessPath,
    /// gl4's spacing.
    pub spacing: Spacing,
    /// Measured frames per row (the median is reported; one warm-up frame before).
    pub frames: usize,
}

/// How webgl1 tessellates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TessPath {
    /// The CPU lattice of the original patch (what the GPU renders).
    Oneshot,
    /// The thesis' re-fit of a new patch to every sub-triangle (a different surface).
    Recursive,
    /// The original patch evaluated in the WebGL 1 vertex shader over the same lattice.
    VertexShader,
}

/// Default levels: webgl1's lattice 0–3 (the thesis' range); gl4's hardware levels up to 16
/// (384 triangles a patch, beyond the lattice's 64 at L=3). Higher levels on request: on llvmpipe
/// a 980-patch mesh at level 32 takes about 23 s a frame.
pub const DEFAULT_WEBGL1_LEVELS: [f32; 4] = [0.0, 1.0, 2.0, 3.0];
pub const DEFAULT_GL4_LEVELS: [f32; 7] = [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 16.0];

#[derive(Debug, Clone, Serialize)]
pub struct TessRow {
    pub profile: ProfileKind,
    /// The webgl1 tier; None (JSON null) for gl4.
    pub tier: Option<String>,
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
    /// Triangles with a non-finite corner (left out of the errors).
    pub triangles_nonfinite: usize,
    pub agree_pos_max_rel: Option<f64>,
    pub agree_pos_rms_rel: Option<f64>,
    pub agree_normal_max_deg: Option<f64>,
    /// Warnings for this row (a clamped level, ...).
    pub note: Option<String>,
}

/// The table for a mesh rendered in `frame`, one rig per profile.
pub fn tess_table(mesh: &Mesh, frame: &FrameParams, plan: &TessPlan) -> Result<Vec<TessRow>> {
    if plan.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let mut rows = Vec::new();
    for mut rig in Rig::open_all(plan.unders.iter().cloned())? {
        rig.make_current()?;
        let lattice_levels = levels_or(&plan.levels, &DEFAULT_WEBGL1_LEVELS);
        // One arm per backend: a new profile does not compile until it has its rows.
        let profile_rows = match rig.backend() {
            Backend::Gl4(gpu) => {
                let levels = levels_or(&plan.levels, &DEFAULT_GL4_LEVELS);
                gl4_rows(gpu, mesh, frame, &levels, plan)?
            }
            Backend::Webgl1(gpu) => match plan.tess_mode {
                TessPath::VertexShader => webgl1_vs_rows(gpu, mesh, frame, &lattice_levels, plan)?,
                TessPath::Oneshot => {
                    webgl1_rows(gpu, mesh, frame, &lattice_levels, TessMode::OneShot, plan)?
                }
                TessPath::Recursive => {
                    webgl1_rows(gpu, mesh, frame, &lattice_levels, TessMode::Recursive, plan)?
                }
            },
            Backend::Webgl2(gpu) => webgl2_rows(gpu, mesh, frame, &lattice_levels, plan)?,
            Backend::Webgpu(gpu) => webgpu_rows(gpu, mesh, frame, &lattice_levels, plan)?,
        };
        rows.extend(profile_rows);
    }
    Ok(rows)
}

fn levels_or(requested: &[f32], default: &[f32]) -> Vec<f32> {
    if requested.is_empty() {
        default.to_vec()
    } else {
        requested.to_vec()
    }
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

fn gl4_rows(
    gpu: &mut NativeGpu,
    mesh: &Mesh,
    frame: &FrameParams,
    levels: &[f32],
    plan: &TessPlan,
) -> Result<Vec<TessRow>> {
    let patch_mesh = tessellate::patch_mesh(mesh);
    let counts = Gl4TessCounts::measure(gpu, plan.spacing)?;
    let max = tessellate::driver_max_level(gpu);
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let program = gpu.tess_program(plan.spacing)?;
    let uploaded = gpu.upload_mesh(&patch_mesh)?;
    let mut rows = Vec::new();
    for &requested in levels {
        let (level, note) = tessellate::gl4_level(requested, max)?;
        let surface = Surface::Patches { program, level };
        let draw_ms = time_median(plan.frames, || {
            gpu.finish();
            geometry.draw_surface(gpu, &uploaded, frame, &surface)?;
            gpu.finish();
            Ok(())
        })?;
        let capture = tessellate::capture_tes(gpu, &patch_mesh, level, plan.spacing, &counts)?;
        let Agreement {
            pos_max_rel,
            pos_rms_rel,
            normal_max_deg,
            ..
        } = tessellate::agreement(&patch_mesh, &capture);
        let err = tessellate::surface_error(&patch_mesh, tessellate::captured_triangles(&capture));
        rows.push(TessRow {
            profile: gpu.profile(),
            tier: None,
            mode: plan.spacing.glsl(),
            level,
            triangles: capture.triangle_count(),
            vertices: capture.vertex_count(),
            time_ms: draw_ms,
            cpu_ms: None,
            upload_ms: None,
            draw_ms,
            err_max_rel: err.max_rel,
            triangles_nonfinite: err.nonfinite,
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

fn webgl1_vs_rows(
    gpu: &mut Webgl1Gpu,
    mesh: &Mesh,
    frame: &FrameParams,
    levels: &[f32],
    plan: &TessPlan,
) -> Result<Vec<TessRow>> {
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let mut vs = VertexShaderTess::new(gpu, mesh)?;
    let patch_mesh = tessellate::patch_mesh(mesh);
    let mut rows = Vec::new();
    for &requested in levels {
        let level = crate::tess::lattice_level(requested)?;
        // The one-time upload of what this level draws from: instanced, the corner buffer and
        // the level's lattice block; replicated, the level's replicated vertex buffers (built on
        // the CPU and uploaded).
        let upload_ms = time_median_inner(plan.frames, || {
            vs.release(gpu);
            gpu.finish();
            let start = Instant::now();
            vs.prepare(gpu, level)?;
            gpu.finish();
            Ok(start.elapsed().as_secs_f64() * 1e3)
        })?;
        let draw_ms = time_median(plan.frames, || {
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
            profile: gpu.profile(),
            tier: Some(gpu.tier().name.clone()),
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
            triangles_nonfinite: err.nonfinite,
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
    mode: TessMode,
    plan: &TessPlan,
) -> Result<Vec<TessRow>> {
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let mut rows = Vec::new();
    for &requested in levels {
        let level = crate::tess::lattice_level(requested)?;
        let tess_opts = TessOptions {
            level,
            mode,
            threads: 1,
        };
        let mut out = crate::tess::tessellate(mesh, &tess_opts)?;
        let cpu_ms = time_median(plan.frames, || {
            out = crate::tess::tessellate(mesh, &tess_opts)?;
            Ok(())
        })?;
        let tess_mesh = out.to_mesh();
        let upload_ms = time_median(plan.frames, || {
            gpu.finish();
            let m = gpu.upload_mesh(&tess_mesh)?;
            gpu.finish();
            gpu.delete_mesh(m);
            Ok(())
        })?;
        let uploaded = gpu.upload_mesh(&tess_mesh)?;
        let draw_ms = time_median(plan.frames, || {
            gpu.finish();
            geometry.draw(gpu, &uploaded, frame)?;
            gpu.finish();
            Ok(())
        })?;
        gpu.delete_mesh(uploaded);
        let patch_mesh = tessellate::patch_mesh(mesh);
        let err = tessellate::surface_error(&patch_mesh, tessellate::lattice_triangles(&out));
        rows.push(TessRow {
            profile: gpu.profile(),
            tier: Some(gpu.tier().name.clone()),
            mode: match mode {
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
            triangles_nonfinite: err.nonfinite,
            err_rms_rel: err.rms_rel,
            agree_pos_max_rel: None,
            agree_pos_rms_rel: None,
            agree_normal_max_deg: None,
            note: None,
        });
    }
    Ok(rows)
}

/// webgl2: PN in the vertex shader on the lattice ([`tess_instanced`]), one instance a patch.
/// Time: the set-up a level change costs (corner texture, program, lattice upload) and the
/// geometry pass's draw; error: the lattice's, as webgl1's CPU one-shot (the same triangles);
/// agreement: what the vertex shader evaluated, captured by transform feedback
/// ([`tess_instanced::capture`]), against the CPU PN module.
fn webgl2_rows(
    gpu: &mut NativeGpu,
    mesh: &Mesh,
    frame: &FrameParams,
    levels: &[f32],
    plan: &TessPlan,
) -> Result<Vec<TessRow>> {
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let patch_mesh = tessellate::patch_mesh(mesh);
    let mut rows = Vec::new();
    for &requested in levels {
        let level = crate::tess::lattice_level(requested)?;
        let upload_ms = time_median(plan.frames, || {
            gpu.finish();
            let (lattice, surface, _) = tess_instanced::surface(gpu, mesh, level)?;
            let m = gpu.upload_mesh(&lattice)?;
            gpu.finish();
            gpu.delete_mesh(m);
            surface.free(gpu);
            Ok(())
        })?;
        let (lattice, surface, _) = tess_instanced::surface(gpu, mesh, level)?;
        let uploaded = gpu.upload_mesh(&lattice)?;
        let draw_ms = time_median(plan.frames, || {
            gpu.finish();
            geometry.draw_surface(gpu, &uploaded, frame, &surface)?;
            gpu.finish();
            Ok(())
        })?;
        gpu.delete_mesh(uploaded);
        surface.free(gpu);
        let capture = tess_instanced::capture(gpu, mesh, level)?;
        if capture.unwritten > 0 {
            bail!(
                "webgl2 L{level}: {} lattice points were not captured",
                capture.unwritten
            );
        }
        rows.push(lattice_row(
            (gpu.profile(), gpu.webgl2_tier().map(|t| t.name.clone())),
            "vertex-shader (instanced)",
            (mesh, &patch_mesh),
            &capture,
            [draw_ms, upload_ms, draw_ms],
            None,
        )?);
    }
    geometry.delete(gpu);
    Ok(rows)
}

/// A web profile's row at the capture's lattice level: the lattice's error against the PN
/// surface (the same triangles as the CPU lattice's), what the GPU evaluated (`capture`)
/// against the CPU PN module, and the times `[time, upload, draw]`.
fn lattice_row(
    (profile, tier): (ProfileKind, Option<String>),
    mode: &'static str,
    (mesh, patch_mesh): (&Mesh, &Mesh),
    capture: &tess_vs::VsCapture,
    [time_ms, upload_ms, draw_ms]: [f64; 3],
    note: Option<String>,
) -> Result<TessRow> {
    let agreement = tess_vs::capture_agreement(mesh, capture);
    let out = crate::tess::tessellate(mesh, &TessOptions::new(capture.level))?;
    let err = tessellate::surface_error(patch_mesh, tessellate::lattice_triangles(&out));
    Ok(TessRow {
        profile,
        tier,
        mode,
        level: capture.level as f32,
        triangles: out.triangle_count(),
        vertices: capture.positions.len(),
        time_ms,
        cpu_ms: None,
        upload_ms: Some(upload_ms),
        draw_ms,
        err_max_rel: err.max_rel,
        triangles_nonfinite: err.nonfinite,
        err_rms_rel: err.rms_rel,
        agree_pos_max_rel: Some(agreement.pos_max_rel),
        agree_pos_rms_rel: Some(agreement.pos_rms_rel),
        agree_normal_max_deg: Some(agreement.normal_max_deg),
        note,
    })
}

/// webgpu: the WGSL compute pass evaluates the lattice into a storage buffer (read back and
/// uploaded: `time_ms` is compute, read-back and upload, the cost of a level change); the draw
/// is the geometry pass over the tessellated mesh; agreement is the computed points against the
/// CPU PN module.
fn webgpu_rows(
    gpu: &mut NativeGpu,
    mesh: &Mesh,
    frame: &FrameParams,
    levels: &[f32],
    plan: &TessPlan,
) -> Result<Vec<TessRow>> {
    let geometry = GeometryPass::new(gpu, frame.width, frame.height)?;
    let patch_mesh = tessellate::patch_mesh(mesh);
    let mut rows = Vec::new();
    for &requested in levels {
        let level = crate::tess::lattice_level(requested)?;
        let compute_ms = time_median(plan.frames, || {
            gpu.finish();
            let m = crate::passes::tess_compute::tessellated_mesh(gpu, mesh, level)?;
            let uploaded = gpu.upload_mesh(&m)?;
            gpu.finish();
            gpu.delete_mesh(uploaded);
            Ok(())
        })?;
        let tessellated = crate::passes::tess_compute::tessellated_mesh(gpu, mesh, level)?;
        let uploaded = gpu.upload_mesh(&tessellated)?;
        let draw_ms = time_median(plan.frames, || {
            gpu.finish();
            geometry.draw_surface(gpu, &uploaded, frame, &Surface::Triangles)?;
            gpu.finish();
            Ok(())
        })?;
        gpu.delete_mesh(uploaded);
        let capture = tess_vs::VsCapture {
            level,
            points_per_patch: tess_vs::lattice_coords(level).len(),
            positions: tessellated.positions,
            normals: tessellated.normals,
            unwritten: 0,
        };
        rows.push(lattice_row(
            (gpu.profile(), gpu.webgpu_tier().map(|t| t.name.clone())),
            "compute (WGSL, storage buffer)",
            (mesh, &patch_mesh),
            &capture,
            [compute_ms, compute_ms, draw_ms],
            Some("time = compute + read-back + upload".into()),
        )?);
    }
    geometry.delete(gpu);
    Ok(rows)
}
