//! PN tessellation in the WebGL 2 vertex shader, instanced: what webgl2 draws where gl4 has
//! tessellation stages (webgl1's vertex-shader path, through attributes and
//! ANGLE_instanced_arrays, is [`super::tess_vs`]).
//!
//! `glsl_gl4/pn_lattice.vert` gets one vertex per point of the barycentric lattice of `L`
//! midpoint splits (the lattice of [`Lattice`], its points shared by index within a patch) and
//! fetches its patch's corners and sanitized normals from a float texture by `gl_InstanceID`:
//! the mesh is drawn once a patch with `drawElementsInstanced`. The corners go up once; a level
//! change uploads only the lattice, `(n+1)(n+2)/2` points.
//!
//! [`capture`] reads back what the shader evaluated by transform feedback, as a WebGL 2 page can:
//! WebGL 2 forbids `drawElements*` while transform feedback is active, so the capture draws the
//! lattice de-indexed with `drawArraysInstanced`, and reads the buffer with `glMapBufferRange`
//! (OpenGL ES 3 has no `glGetBufferSubData`).

use super::geometry::Surface;
use super::port::{Capability, Cause, Fallback, PortChange};
use super::tess_vs::{lattice_coords, VsCapture};
use super::{tessellate, PassId, PassRecord};
use crate::render::native::NativeGpu;
use crate::render::{DataTexels, Gpu, Program, Uniform};
use crate::scene::Mesh;
use crate::tess::cpu::Lattice;
use anyhow::{anyhow, bail, Context, Result};
use glam::{Mat3, Mat4, Vec3};
use glow::HasContext;

/// Patches a row of the corner texture (6 texels each: 1536 texels, within the WebGL 2 minimum
/// texture size of 2048).
const PATCHES_PER_ROW: usize = 256;
/// The vertex shader's attribute, bound to location 0.
const ATTRIBUTES: [&str; 1] = ["aLattice"];
/// What the capture variant's transform feedback records, 6 floats a vertex.
const CAPTURE_VARYINGS: [&str; 2] = ["tfPosition", "tfNormal"];

/// The corners of `mesh`'s patches (sanitized normals, [`tessellate::patch_mesh`]) in a float
/// texture, 6 texels a patch (p0 p1 p2 n0 n1 n2 in .xyz), [`PATCHES_PER_ROW`] a row: the
/// texture, its width and height, and the patch count.
struct Corners {
    texture: glow::NativeTexture,
    width: u32,
    rows: u32,
    patches: u32,
}

impl Corners {
    fn upload(gpu: &mut dyn Gpu, mesh: &Mesh) -> Result<Corners> {
        let patches = tessellate::patch_mesh(mesh);
        let count = patches.triangle_count();
        let rows = count.div_ceil(PATCHES_PER_ROW).max(1);
        let width = 6 * PATCHES_PER_ROW;
        let mut texels = vec![0f32; width * rows * 4];
        for (t, tri) in patches.indices.chunks_exact(3).enumerate() {
            let corners = tri
                .iter()
                .map(|&i| patches.positions[i as usize])
                .chain(tri.iter().map(|&i| patches.normals[i as usize]));
            for (k, v) in corners.enumerate() {
                texels[(6 * t + k) * 4..][..3].copy_from_slice(&v.to_array());
            }
        }
        let texture = gpu
            .create_data_texture(width as u32, rows as u32, DataTexels::RgbaF32(&texels))
            .context("webgl2's PN corner texture")?;
        Ok(Corners {
            texture,
            width: width as u32,
            rows: rows as u32,
            patches: count as u32,
        })
    }

    /// Bind the texture to unit 0 and set `program`'s corner uniforms.
    fn bind(&self, gpu: &mut dyn Gpu, program: &Program) -> Result<()> {
        gpu.bind_texture(0, self.texture)?;
        gpu.set_uniform(program, "uCorners", Uniform::Int(0))?;
        gpu.set_uniform(program, "uCornersWidth", Uniform::Int(self.width as i32))
    }
}

/// The lattice of `level` as a mesh whose positions are the barycentrics (normals unused).
fn lattice_mesh(level: u32) -> (Lattice, Mesh) {
    let lattice = Lattice::new(level);
    let points = lattice_coords(level);
    let mesh = Mesh {
        normals: vec![Vec3::ZERO; points.len()],
        positions: points,
        indices: lattice
            .triangles
            .iter()
            .flatten()
            .map(|&i| u32::from(i))
            .collect(),
    };
    (lattice, mesh)
}

/// webgl2's vertex-shader PN for `mesh` at `level`: the lattice mesh to upload, the surface the
/// geometry pass draws it as (program and corner texture, freed with [`Surface::free`]) and the
/// tessellate pass's record.
pub fn surface(gpu: &mut dyn Gpu, mesh: &Mesh, level: u32) -> Result<(Mesh, Surface, PassRecord)> {
    let corners = Corners::upload(gpu, mesh)?;
    let program = gpu.program("pn_lattice.vert", "geometry.frag", &ATTRIBUTES)?;
    let (lattice, lattice_mesh) = lattice_mesh(level);
    let per_patch = lattice.triangles.len() as u64;
    let record = PassRecord {
        pass: PassId::Tessellate,
        fallbacks: vec![Fallback::new(
            PortChange::TessellationInVertexShader,
            Cause::api(
                Capability::TessellationShaders,
                crate::webgl2::NO_TESSELLATION.id,
            ),
            "the original PN patch evaluated in the vertex shader on the lattice of L midpoint \
             splits, one instance a patch, its corners fetched from a float texture by \
             gl_InstanceID (runs inside the geometry pass)",
        )],
        params: serde_json::json!({
            "path": "vertex-shader lattice, instanced (drawElementsInstanced)",
            "level": level,
            "triangles_per_patch": per_patch,
            "triangles": per_patch * corners.patches as u64,
            "lattice_points_per_patch": lattice.points,
            "corner_texture": format!("{}x{} RGBA32F, 6 texels a patch", corners.width, corners.rows),
        }),
    };
    let surface = Surface::Lattice {
        program,
        corners: corners.texture,
        width: corners.width,
        patches: corners.patches,
    };
    Ok((lattice_mesh, surface, record))
}

/// What the vertex shader evaluated for every (patch, lattice point) of `mesh` at `level`, by
/// transform feedback (see the module's notes); each point is read from the first triangle
/// corner that names it, slot `patch · points + point`.
pub fn capture(gpu: &mut NativeGpu, mesh: &Mesh, level: u32) -> Result<VsCapture> {
    let corners = Corners::upload(gpu, mesh)?;
    let program = gpu.program_from_files(
        &[
            (glow::VERTEX_SHADER, "pn_lattice.vert"),
            (glow::FRAGMENT_SHADER, "geometry.frag"),
        ],
        &ATTRIBUTES,
        &CAPTURE_VARYINGS,
        &[],
    )?;
    let (_, lattice_mesh) = lattice_mesh(level);
    let corner_of = &lattice_mesh.indices;
    let flat = Mesh {
        positions: corner_of
            .iter()
            .map(|&i| lattice_mesh.positions[i as usize])
            .collect(),
        normals: vec![Vec3::ZERO; corner_of.len()],
        indices: (0..corner_of.len() as u32).collect(),
    };
    let uploaded = gpu.upload_mesh(&flat)?;
    let vertices = flat.positions.len();
    let patches = corners.patches as usize;
    let mut floats = vec![0f32; patches * vertices * CAPTURE_VARYINGS.len() * 3];
    gpu.use_program(&program);
    corners.bind(gpu, &program)?;
    // World position and normal, as the shader computes them before any transform.
    for name in ["uModelView", "uProjection"] {
        gpu.set_uniform(
            &program,
            name,
            Uniform::Mat4(Mat4::IDENTITY.to_cols_array()),
        )?;
    }
    let identity = Uniform::Mat3(Mat3::IDENTITY.to_cols_array());
    gpu.set_uniform(&program, "uNormalMatrix", identity)?;
    let gl = gpu.gl();
    unsafe {
        let tf = gl
            .create_buffer()
            .map_err(|e| anyhow!("glGenBuffers: {e}"))?;
        let bytes = floats.len() * 4;
        gl.bind_buffer(glow::TRANSFORM_FEEDBACK_BUFFER, Some(tf));
        gl.buffer_data_size(
            glow::TRANSFORM_FEEDBACK_BUFFER,
            bytes as i32,
            glow::STREAM_READ,
        );
        gl.bind_buffer_base(glow::TRANSFORM_FEEDBACK_BUFFER, 0, Some(tf));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(uploaded.draws[0].vertices));
        gl.enable_vertex_attrib_array(0);
        gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, 24, 0);
        gl.enable(glow::RASTERIZER_DISCARD);
        gl.begin_transform_feedback(glow::TRIANGLES);
        gl.draw_arrays_instanced(glow::TRIANGLES, 0, vertices as i32, patches as i32);
        gl.end_transform_feedback();
        gl.disable(glow::RASTERIZER_DISCARD);
        let err = gl.get_error();
        if err != glow::NO_ERROR {
            bail!("webgl2 lattice capture: GL error 0x{err:04X}");
        }
        let mapped = gl.map_buffer_range(
            glow::TRANSFORM_FEEDBACK_BUFFER,
            0,
            bytes as i32,
            glow::MAP_READ_BIT,
        );
        if mapped.is_null() {
            bail!("webgl2 lattice capture: glMapBufferRange gave nothing");
        }
        crate::webgl1::gate::bytemuck_f32(&mut floats)
            .copy_from_slice(std::slice::from_raw_parts(mapped, bytes));
        gl.unmap_buffer(glow::TRANSFORM_FEEDBACK_BUFFER);
        gl.bind_buffer_base(glow::TRANSFORM_FEEDBACK_BUFFER, 0, None);
        gl.delete_buffer(tf);
    }
    gpu.delete_mesh(uploaded);
    gpu.delete_program(program);
    gpu.delete_texture(corners.texture);
    // Patch-major, as the instances ran.
    let points = lattice_mesh.positions.len();
    let slots = patches * points;
    let mut positions = vec![Vec3::NAN; slots];
    let mut normals = vec![Vec3::NAN; slots];
    let mut written = vec![false; slots];
    for (v, chunk) in floats.chunks_exact(6).enumerate() {
        let s = (v / vertices) * points + corner_of[v % vertices] as usize;
        if !written[s] {
            positions[s] = Vec3::from_slice(&chunk[..3]);
            normals[s] = Vec3::from_slice(&chunk[3..]);
            written[s] = true;
        }
    }
    Ok(VsCapture {
        level,
        points_per_patch: points,
        positions,
        normals,
        unwritten: written.iter().filter(|w| !**w).count(),
    })
}
