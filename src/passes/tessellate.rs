//! The tessellate pass: PN triangles on both profiles, and the checks that they agree.
//!
//! - gl4: GL_PATCHES through `glsl_gl4/pn.{vert,tesc,tese}` at a hardware level 1–64.
//! - webgl1: the CPU lattice of [`crate::tess`] (one-shot; the thesis' recursive re-fit only when
//!   asked), uploaded through the gate as ordinary triangles.
//!
//! Hardware level n and lattice level L are different tessellations (docs/DESIGN.md §3): they are
//! compared by triangle count, never by level. [`Gl4TessCounts`] measures what the hardware makes
//! per patch at each level, so a lattice level can be paired with the nearest hardware level.
//!
//! Agreement of the two implementations of one surface: [`capture_tes`] records what the TES
//! produced (`gl_TessCoord`, position, normal, patch) with transform feedback; [`agreement`]
//! evaluates the CPU patch at exactly those coordinates. [`surface_error`] measures how far a
//! tessellation's flat triangles are from the exact PN surface.

use crate::pn::PnPatch;
use crate::render::native::NativeGpu;
use crate::render::{ColorFormat, Gpu, Spacing};
use crate::scene::Mesh;
use anyhow::{anyhow, bail, Result};
use glam::{DVec3, Vec3};
use glow::HasContext;
use serde::Serialize;

/// GL_MAX_TESS_GEN_LEVEL on every conformant GL 4 driver is at least 64; Mesa's is 64.
pub const GL4_MAX_LEVEL: f32 = 64.0;

/// A gl4 level checked: below 1 is an error, above the driver's maximum is clamped with a warning
/// (the hardware would clamp silently: levels above it give exactly its output).
pub fn gl4_level(requested: f32, driver_max: f32) -> Result<(f32, Option<String>)> {
    if !requested.is_finite() || requested < 1.0 {
        bail!(
            "gl4 tessellation level {requested} is below 1: GL discards patches with an outer level \
             of 0 or less, so nothing would be drawn (use level 1 for the untessellated patch)"
        );
    }
    if requested > driver_max {
        return Ok((
            driver_max,
            Some(format!(
                "gl4 tessellation level {requested} is above GL_MAX_TESS_GEN_LEVEL {driver_max}: \
                 clamped to {driver_max} (the hardware gives level {driver_max}'s output anyway)"
            )),
        ));
    }
    Ok((requested, None))
}

/// GL_MAX_TESS_GEN_LEVEL of the current gl4 context.
pub fn driver_max_level(gpu: &NativeGpu) -> f32 {
    unsafe { gpu.gl().get_parameter_i32(glow::MAX_TESS_GEN_LEVEL) as f32 }
}

/// The mesh as the GL path must see it: the CPU tessellator's per-vertex normal sanitizing, so
/// both profiles tessellate the same patches.
pub fn patch_mesh(mesh: &Mesh) -> Mesh {
    Mesh {
        positions: mesh.positions.clone(),
        normals: crate::tess::sanitize_vertex_normals(mesh),
        indices: mesh.indices.clone(),
    }
}

/// One vertex the TES emitted, as transform feedback captured it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapturedVertex {
    pub tess_coord: Vec3,
    pub position: Vec3,
    pub normal: Vec3,
    pub patch: u32,
}

/// What the TES produced for a mesh at one level.
#[derive(Debug, Clone)]
pub struct TesCapture {
    /// Three per triangle, in emission order.
    pub vertices: Vec<CapturedVertex>,
    /// PRIMITIVES_GENERATED, summed over the capture's batches.
    pub primitives_generated: u64,
    /// TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN, summed; equal to the above or the capture overflowed.
    pub primitives_written: u64,
}

impl TesCapture {
    pub fn triangle_count(&self) -> usize {
        self.vertices.len() / 3
    }

    /// Distinct (patch, tess coord) pairs: the vertices the hardware evaluated, counting shared
    /// edge vertices once per patch.
    pub fn vertex_count(&self) -> usize {
        let mut keys: Vec<(u32, [u32; 3])> = self
            .vertices
            .iter()
            .map(|v| (v.patch, v.tess_coord.to_array().map(f32::to_bits)))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        keys.len()
    }
}

/// Floats a captured vertex takes: tess coord, position, normal (3 each) and the patch id.
const CAPTURE_FLOATS: usize = 10;
const CAPTURE_VARYINGS: [&str; 4] = ["tfTessCoord", "tfPosition", "tfNormal", "tfPatch"];
/// Capture buffers are filled in batches of patches of at most this many bytes. Measured on Mesa
/// 22.3 llvmpipe: one capture of a whole 980-patch mesh at level 16 (376k triangles, 45 MB)
/// assembles 312 triangles from vertices of different patches; batches of 1 MiB never did. The
/// capture checks every triangle (see `capture_tes`), so a driver fault cannot pass unnoticed.
const CAPTURE_BATCH_BYTES: usize = 1 << 20;

/// Triangles the hardware emits per patch at each level, measured with PRIMITIVES_GENERATED.
#[derive(Debug, Clone)]
pub struct Gl4TessCounts {
    pub spacing: Spacing,
    /// `per_patch[n - 1]` = triangles of one patch at level n, n = 1..=64.
    pub per_patch: Vec<u64>,
}

impl Gl4TessCounts {
    pub fn measure(gpu: &mut NativeGpu, spacing: Spacing) -> Result<Gl4TessCounts> {
        let one = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            indices: vec![0, 1, 2],
        };
        let max = driver_max_level(gpu) as u32;
        let program = gpu.pn_program(spacing, &[])?;
        let mesh = gpu.upload_mesh(&one)?;
        // A surfaceless context has no default framebuffer: draws need a complete one bound,
        // even with rasterization off.
        let sink = gpu.create_target(1, 1, &[ColorFormat::Rgba8], false)?;
        gpu.bind_target(&sink)?;
        let mut per_patch = Vec::with_capacity(max as usize);
        for n in 1..=max {
            let generated = with_program(gpu, program.raw, n as f32, |gpu| {
                count_primitives(gpu, |gpu| gpu.draw_patches(&mesh))
            })?;
            per_patch.push(generated);
        }
        gpu.delete_mesh(mesh);
        gpu.delete_target(sink);
        gpu.delete_program(program);
        Ok(Gl4TessCounts { spacing, per_patch })
    }

    /// Triangles per patch at level n (clamped to 1..=64).
    pub fn at(&self, level: f32) -> u64 {
        let i = (level.ceil().max(1.0) as usize).min(self.per_patch.len()) - 1;
        self.per_patch[i]
    }

    /// The hardware level whose triangle count is nearest `4^lattice_level` (ties: the lower).
    pub fn nearest_to_lattice(&self, lattice_level: u32) -> u32 {
        let target = 4u64.pow(lattice_level);
        let mut best = 1;
        for (i, &t) in self.per_patch.iter().enumerate() {
            if t.abs_diff(target) < self.per_patch[best - 1].abs_diff(target) {
                best = i + 1;
            }
        }
        best as u32
    }
}

fn with_program<T>(
    gpu: &mut NativeGpu,
    program: glow::NativeProgram,
    level: f32,
    f: impl FnOnce(&mut NativeGpu) -> Result<T>,
) -> Result<T> {
    unsafe {
        gpu.gl().use_program(Some(program));
        let loc = gpu.gl().get_uniform_location(program, "uLevel");
        gpu.gl().uniform_1_f32(loc.as_ref(), level);
    }
    f(gpu)
}

/// Run `draw` with rasterization off and return PRIMITIVES_GENERATED.
fn count_primitives(
    gpu: &mut NativeGpu,
    draw: impl FnOnce(&mut NativeGpu) -> Result<()>,
) -> Result<u64> {
    unsafe {
        let gl = gpu.gl();
        let query = gl
            .create_query()
            .map_err(|e| anyhow!("glGenQueries: {e}"))?;
        gl.enable(glow::RASTERIZER_DISCARD);
        gl.begin_query(glow::PRIMITIVES_GENERATED, query);
        draw(gpu)?;
        let gl = gpu.gl();
        gl.end_query(glow::PRIMITIVES_GENERATED);
        gl.disable(glow::RASTERIZER_DISCARD);
        let n = gl.get_query_parameter_u32(query, glow::QUERY_RESULT) as u64;
        gl.delete_query(query);
        Ok(n)
    }
}

/// Capture every vertex the TES emits for `mesh` (already [`patch_mesh`]ed) at `level`.
/// Patches are drawn in batches so the capture buffer stays bounded at high levels.
pub fn capture_tes(
    gpu: &mut NativeGpu,
    mesh: &Mesh,
    level: f32,
    spacing: Spacing,
    counts: &Gl4TessCounts,
) -> Result<TesCapture> {
    let program = gpu.pn_program(spacing, &CAPTURE_VARYINGS)?;
    let per_patch = counts.at(level) as usize;
    let bytes_per_patch = per_patch * 3 * CAPTURE_FLOATS * 4;
    let batch_patches = (CAPTURE_BATCH_BYTES / bytes_per_patch.max(1)).max(1);
    let patches = mesh.triangle_count();
    let mut out = TesCapture {
        vertices: Vec::new(),
        primitives_generated: 0,
        primitives_written: 0,
    };
    let sink = gpu.create_target(1, 1, &[ColorFormat::Rgba8], false)?;
    gpu.bind_target(&sink)?;
    unsafe {
        let gl = gpu.gl();
        let tf = gl
            .create_buffer()
            .map_err(|e| anyhow!("glGenBuffers: {e}"))?;
        let q_gen = gl
            .create_query()
            .map_err(|e| anyhow!("glGenQueries: {e}"))?;
        let q_written = gl
            .create_query()
            .map_err(|e| anyhow!("glGenQueries: {e}"))?;
        let mut first = 0;
        while first < patches {
            let count = batch_patches.min(patches - first);
            // De-indexed, so that pn.vert can name the patch from gl_VertexID.
            let corners = &mesh.indices[first * 3..(first + count) * 3];
            let batch = Mesh {
                positions: corners
                    .iter()
                    .map(|&i| mesh.positions[i as usize])
                    .collect(),
                normals: corners.iter().map(|&i| mesh.normals[i as usize]).collect(),
                indices: (0..corners.len() as u32).collect(),
            };
            let gpu_mesh = gpu.upload_mesh(&batch)?;
            let gl = gpu.gl();
            let size = count * bytes_per_patch;
            gl.bind_buffer(glow::TRANSFORM_FEEDBACK_BUFFER, Some(tf));
            gl.buffer_data_size(
                glow::TRANSFORM_FEEDBACK_BUFFER,
                size as i32,
                glow::STREAM_READ,
            );
            gl.bind_buffer_base(glow::TRANSFORM_FEEDBACK_BUFFER, 0, Some(tf));
            gl.use_program(Some(program.raw));
            let loc = gl.get_uniform_location(program.raw, "uLevel");
            gl.uniform_1_f32(loc.as_ref(), level);
            gl.enable(glow::RASTERIZER_DISCARD);
            gl.begin_query(glow::PRIMITIVES_GENERATED, q_gen);
            gl.begin_query(glow::TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN, q_written);
            gl.begin_transform_feedback(glow::TRIANGLES);
            gpu.draw_patches(&gpu_mesh)?;
            let gl = gpu.gl();
            gl.end_transform_feedback();
            gl.end_query(glow::TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN);
            gl.end_query(glow::PRIMITIVES_GENERATED);
            gl.disable(glow::RASTERIZER_DISCARD);
            let err = gl.get_error();
            if err != glow::NO_ERROR {
                bail!("transform feedback capture failed: GL error 0x{err:04X}");
            }
            let generated = gl.get_query_parameter_u32(q_gen, glow::QUERY_RESULT) as u64;
            let written = gl.get_query_parameter_u32(q_written, glow::QUERY_RESULT) as u64;
            out.primitives_generated += generated;
            out.primitives_written += written;
            let mut floats = vec![0f32; written as usize * 3 * CAPTURE_FLOATS];
            gl.bind_buffer(glow::TRANSFORM_FEEDBACK_BUFFER, Some(tf));
            gl.get_buffer_sub_data(
                glow::TRANSFORM_FEEDBACK_BUFFER,
                0,
                crate::webgl1::gate::bytemuck_f32(&mut floats),
            );
            for c in floats.chunks_exact(CAPTURE_FLOATS) {
                out.vertices.push(CapturedVertex {
                    tess_coord: Vec3::new(c[0], c[1], c[2]),
                    position: Vec3::new(c[3], c[4], c[5]),
                    normal: Vec3::new(c[6], c[7], c[8]),
                    patch: first as u32 + c[9] as u32,
                });
            }
            gpu.delete_mesh(gpu_mesh);
            first += count;
        }
        let gl = gpu.gl();
        gl.bind_buffer_base(glow::TRANSFORM_FEEDBACK_BUFFER, 0, None);
        gl.delete_buffer(tf);
        gl.delete_query(q_gen);
        gl.delete_query(q_written);
    }
    gpu.delete_program(program);
    gpu.delete_target(sink);
    let mixed = out
        .vertices
        .chunks_exact(3)
        .filter(|t| t[0].patch != t[1].patch || t[1].patch != t[2].patch)
        .count();
    if mixed > 0 {
        bail!(
            "transform feedback returned {mixed} triangles whose vertices come from different patches \
             (a driver fault in capturing large tessellated draws); no agreement figures from it"
        );
    }
    if out.primitives_generated != out.primitives_written {
        bail!(
            "transform feedback overflowed: the TES generated {} triangles, {} were captured",
            out.primitives_generated,
            out.primitives_written
        );
    }
    Ok(out)
}

/// How closely the TES and the CPU PN module agree at the TES's own coordinates.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Agreement {
    /// Position difference relative to the mesh's bounding-box diagonal.
    pub pos_max_rel: f64,
    pub pos_rms_rel: f64,
    /// Largest angle between the normals, degrees.
    pub normal_max_deg: f64,
    /// Captured vertices with a non-finite position or normal.
    pub nonfinite: usize,
    pub vertices: usize,
}

/// Accumulates [`Agreement`] over captured vertices, each against the exact PN evaluation at
/// the same coordinates: shared by the TES capture and the webgl1 vertex-shader capture.
pub(crate) struct AgreementSum {
    diag: f64,
    max: f64,
    sum_sq: f64,
    max_deg: f64,
    nonfinite: usize,
    count: usize,
}

impl AgreementSum {
    /// `diag`: the mesh's bounding-box diagonal, which position differences are relative to.
    pub(crate) fn new(diag: f64) -> Self {
        AgreementSum {
            diag,
            max: 0.0,
            sum_sq: 0.0,
            max_deg: 0.0,
            nonfinite: 0,
            count: 0,
        }
    }

    /// One captured vertex (position, normal); `exact` evaluates the PN patch there, called
    /// only when the captured vertex is finite (a non-finite one is counted, not compared).
    pub(crate) fn add(
        &mut self,
        position: Vec3,
        normal: Vec3,
        exact: impl FnOnce() -> (Vec3, Vec3),
    ) {
        self.count += 1;
        if !(position.is_finite() && normal.is_finite()) {
            self.nonfinite += 1;
            return;
        }
        let (p, n) = exact();
        let d = (p.as_dvec3() - position.as_dvec3()).length() / self.diag;
        self.max = self.max.max(d);
        self.sum_sq += d * d;
        let cos = n
            .as_dvec3()
            .normalize_or_zero()
            .dot(normal.as_dvec3().normalize_or_zero())
            .clamp(-1.0, 1.0);
        self.max_deg = self.max_deg.max(cos.acos().to_degrees());
    }

    /// RMS over every captured vertex, non-finite ones included (they add 0).
    pub(crate) fn finish(self) -> Agreement {
        Agreement {
            pos_max_rel: self.max,
            pos_rms_rel: if self.count > 0 {
                (self.sum_sq / self.count as f64).sqrt()
            } else {
                0.0
            },
            normal_max_deg: self.max_deg,
            nonfinite: self.nonfinite,
            vertices: self.count,
        }
    }
}

pub fn agreement(mesh: &Mesh, capture: &TesCapture) -> Agreement {
    let patches = patches_of(mesh);
    let mut sum = AgreementSum::new(mesh_diagonal(mesh));
    for v in &capture.vertices {
        let t = v.tess_coord;
        sum.add(v.position, v.normal, || {
            patches[v.patch as usize].eval(t.x, t.y, t.z)
        });
    }
    sum.finish()
}

fn patches_of(mesh: &Mesh) -> Vec<PnPatch> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
            PnPatch::new(
                [mesh.positions[a], mesh.positions[b], mesh.positions[c]],
                [mesh.normals[a], mesh.normals[b], mesh.normals[c]],
            )
        })
        .collect()
}

fn mesh_diagonal(mesh: &Mesh) -> f64 {
    let (lo, hi) = mesh.bounds();
    ((hi - lo).as_dvec3().length()).max(f64::MIN_POSITIVE)
}

/// A flat output triangle with the patch coordinates of its corners.
#[derive(Debug, Clone, Copy)]
pub struct ParamTriangle {
    pub patch: u32,
    pub bary: [Vec3; 3],
    pub positions: [Vec3; 3],
}

/// Distance between a tessellation's flat triangles and the exact PN surface of the original
/// patches, at the corners, edge midpoints and centroid of every triangle, measured at equal
/// patch parameters (an upper bound of the distance to the surface), relative to the mesh's
/// bounding-box diagonal. Evaluated in f64 so the reference adds no f32 error of its own.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct SurfaceError {
    pub max_rel: f64,
    pub rms_rel: f64,
    pub samples: usize,
    pub nonfinite: usize,
}

const SAMPLE_WEIGHTS: [[f64; 3]; 7] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.5, 0.5, 0.0],
    [0.0, 0.5, 0.5],
    [0.5, 0.0, 0.5],
    [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
];

pub fn surface_error(mesh: &Mesh, triangles: impl Iterator<Item = ParamTriangle>) -> SurfaceError {
    let diag = mesh_diagonal(mesh);
    let corners: Vec<([Vec3; 3], [Vec3; 3])> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
            (
                [mesh.positions[a], mesh.positions[b], mesh.positions[c]],
                [mesh.normals[a], mesh.normals[b], mesh.normals[c]],
            )
        })
        .collect();
    let (mut max, mut sum_sq, mut samples, mut nonfinite) = (0.0f64, 0.0f64, 0usize, 0usize);
    for tri in triangles {
        if tri.positions.iter().any(|p| !p.is_finite()) {
            nonfinite += 1;
            continue;
        }
        let (p, n) = corners[tri.patch as usize];
        for w in SAMPLE_WEIGHTS {
            let flat: DVec3 = (0..3).map(|k| tri.positions[k].as_dvec3() * w[k]).sum();
            let b: DVec3 = (0..3).map(|k| tri.bary[k].as_dvec3() * w[k]).sum();
            let (exact, _) = crate::pn::eval_reference_f64(p, n, b.x, b.y, b.z);
            let d = (flat - exact).length() / diag;
            max = max.max(d);
            sum_sq += d * d;
            samples += 1;
        }
    }
    SurfaceError {
        max_rel: max,
        rms_rel: if samples > 0 {
            (sum_sq / samples as f64).sqrt()
        } else {
            0.0
        },
        samples,
        nonfinite,
    }
}

/// The captured TES triangles as [`ParamTriangle`]s.
pub fn captured_triangles(capture: &TesCapture) -> impl Iterator<Item = ParamTriangle> + '_ {
    capture.vertices.chunks_exact(3).map(|t| ParamTriangle {
        patch: t[0].patch,
        bary: [t[0].tess_coord, t[1].tess_coord, t[2].tess_coord],
        positions: [t[0].position, t[1].position, t[2].position],
    })
}

/// The CPU tessellator's output as [`ParamTriangle`]s: triangle `t` belongs to patch `t >> 2L`;
/// its corners' patch coordinates come from [`crate::tess::TessMesh::triangle_barycentrics`]
/// (one-shot: the level's lattice; recursive: the composed level-1 lattices, so the thesis'
/// re-fit is measured against the original patch at the parameters it subdivided).
pub fn lattice_triangles(out: &crate::tess::TessMesh) -> impl Iterator<Item = ParamTriangle> + '_ {
    let bary = out.triangle_barycentrics();
    (0..out.triangle_count()).map(move |t| {
        let idx = [
            out.indices[3 * t],
            out.indices[3 * t + 1],
            out.indices[3 * t + 2],
        ];
        ParamTriangle {
            patch: out.patch_of_triangle(t) as u32,
            bary: bary[t],
            positions: idx.map(|i| out.positions[i as usize]),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_guard_refuses_below_one_and_clamps_above_the_maximum() {
        assert!(gl4_level(0.0, 64.0)
            .unwrap_err()
            .to_string()
            .contains("below 1"));
        assert!(gl4_level(-3.0, 64.0).is_err());
        assert!(gl4_level(f32::NAN, 64.0).is_err());
        assert_eq!(gl4_level(12.0, 64.0).unwrap(), (12.0, None));
        let (level, warning) = gl4_level(65.0, 64.0).unwrap();
        assert_eq!(level, 64.0);
        assert!(warning.unwrap().contains("clamped to 64"));
    }
}
