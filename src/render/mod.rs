//! The GPU interface the passes are written against, once for both profiles.
//!
//! [`Gpu`] is what a pass needs (programs from the profile's shader folder, meshes, render
//! targets, uniforms, draws, read-back). [`gl4::Gl4Gpu`] implements it on glow directly;
//! [`webgl1::Webgl1Gpu`] implements it only through the WebGL 1 gate, so every call a pass makes
//! under the webgl1 profile is checked as a page's call would be.

pub mod gl4;
pub mod shaders;
pub mod webgl1;

use crate::profile::ProfileKind;
use crate::scene::Mesh;
use anyhow::Result;

/// Formats a render target's colour attachment can have. Which of them a profile can render
/// into is the backend's business: webgl1 refuses what the tier lacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorFormat {
    /// 8-bit RGBA, renderable everywhere.
    Rgba8,
    /// 32-bit float RGBA (gl4; webgl1 with OES_texture_float + WEBGL_color_buffer_float).
    RgbaF32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    Linear,
}

/// A render target: colour textures (sampled by later passes) and an optional depth buffer.
#[derive(Debug)]
pub struct Target {
    pub framebuffer: glow::NativeFramebuffer,
    pub colors: Vec<(glow::NativeTexture, ColorFormat)>,
    pub depth: Option<glow::NativeRenderbuffer>,
    pub width: u32,
    pub height: u32,
}

/// A mesh uploaded for drawing: one or more indexed draws of interleaved position + normal.
/// More than one only where WebGL 1 lacks 32-bit indices (split 16-bit draws).
#[derive(Debug)]
pub struct GpuMesh {
    pub draws: Vec<MeshDraw>,
}

#[derive(Debug)]
pub struct MeshDraw {
    pub vertices: glow::NativeBuffer,
    pub indices: glow::NativeBuffer,
    pub index_count: u32,
    pub index_type: IndexType,
}

impl GpuMesh {
    /// How the indices were drawn, for the run record.
    pub fn index_plan(&self) -> String {
        match (self.draws.len(), self.draws.first().map(|d| d.index_type)) {
            (1, Some(IndexType::U16)) => "one draw, 16-bit indices".into(),
            (1, Some(IndexType::U32)) => "one draw, 32-bit indices".into(),
            (n, _) => format!(
                "{n} draws of 16-bit indices (more than 65536 vertices and no OES_element_index_uint)"
            ),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum IndexType {
    U16,
    U32,
}

/// A linked program and the profile it belongs to.
#[derive(Debug, Clone, Copy)]
pub struct Program {
    pub raw: glow::NativeProgram,
}

/// Attribute names, bound to locations 0 and 1 in every mesh program.
pub const MESH_ATTRIBUTES: [&str; 2] = ["aPosition", "aNormal"];
/// The one attribute of full-screen programs (webgl1 has no `gl_VertexID`).
pub const FULLSCREEN_ATTRIBUTES: [&str; 1] = ["aCorner"];

/// Uniform values the passes set.
#[derive(Debug, Clone, Copy)]
pub enum Uniform {
    Int(i32),
    Float(f32),
    Vec2([f32; 2]),
    Vec3([f32; 3]),
    Vec4([f32; 4]),
    Mat3([f32; 9]),
    Mat4([f32; 16]),
}

pub trait Gpu {
    fn profile(&self) -> ProfileKind;

    /// Compile and link `NAME.vert` + `NAME.frag` from the profile's shader folder.
    fn program(&mut self, vertex: &str, fragment: &str, attributes: &[&str]) -> Result<Program>;

    fn upload_mesh(&mut self, mesh: &Mesh) -> Result<GpuMesh>;

    /// A target of `width`×`height` with the given colour attachments (NEAREST, clamped).
    fn create_target(
        &mut self,
        width: u32,
        height: u32,
        colors: &[ColorFormat],
        depth: bool,
    ) -> Result<Target>;

    /// Draw into `target` and set the viewport to it (portloss never draws to a window).
    fn bind_target(&mut self, target: &Target) -> Result<()>;

    fn clear(&mut self, color: [f32; 4]) -> Result<()>;

    fn set_depth_test(&mut self, on: bool) -> Result<()>;

    fn use_program(&mut self, program: &Program);

    fn set_uniform(&mut self, program: &Program, name: &str, value: Uniform) -> Result<()>;

    /// Bind a target's colour texture to texture unit `unit`.
    fn bind_texture(&mut self, unit: u32, texture: glow::NativeTexture) -> Result<()>;

    fn draw_mesh(&mut self, mesh: &GpuMesh) -> Result<()>;

    /// One triangle covering the viewport.
    fn draw_fullscreen(&mut self) -> Result<()>;

    /// Read colour attachment 0 of `target` as RGBA8, rows bottom-up as GL returns them.
    fn read_rgba8(&mut self, target: &Target) -> Result<Vec<u8>>;

    /// Read colour attachment 0 of a float target as RGBA f32, rows bottom-up.
    fn read_rgba_f32(&mut self, target: &Target) -> Result<Vec<f32>>;

    /// Whether this profile can render into float colour targets.
    fn float_targets(&self) -> bool;

    /// glFinish: the timing fence.
    fn finish(&mut self);

    fn delete_target(&mut self, target: Target);

    fn delete_mesh(&mut self, mesh: GpuMesh);
}

/// Interleave positions and normals as 6 floats a vertex (stride 24 bytes).
pub fn interleave(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(mesh.positions.len() * 24);
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        for v in [p.x, p.y, p.z, n.x, n.y, n.z] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// Indices as bytes, 16-bit when every index fits.
pub fn index_bytes(indices: &[u32], ty: IndexType) -> Vec<u8> {
    match ty {
        IndexType::U16 => indices
            .iter()
            .flat_map(|&i| (i as u16).to_le_bytes())
            .collect(),
        IndexType::U32 => indices.iter().flat_map(|&i| i.to_le_bytes()).collect(),
    }
}

/// The corners of a triangle that covers clip space [-1,1]².
pub const FULLSCREEN_TRIANGLE: [f32; 6] = [-1.0, -1.0, 3.0, -1.0, -1.0, 3.0];

pub fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
