//! The GPU interface the passes are written against, once for both profiles.
//!
//! [`Gpu`] is what a pass needs (programs from the profile's shader folder, meshes, render
//! targets, uniforms, draws, read-back). [`native::NativeGpu`] implements it on glow directly,
//! for gl4 and, behind the WebGL 2 gate's checks ([`crate::webgl2`]), for webgl2;
//! [`webgl1::Webgl1Gpu`] implements it only through the WebGL 1 gate, so every call a pass makes
//! under the webgl1 profile is checked as a page's call would be.

pub mod aux_native;
pub mod aux_webgl1;
pub mod native;
mod recorded_gl;
pub mod webgl1;
pub mod webgpu_native;

// The shader sources live below the backends; these paths are kept for the layers above.
pub use crate::shaders::{self, include, Uniform};

use crate::faults::ThesisFaults;
pub use include::ShaderSource;

use crate::profile::ProfileKind;
use crate::scene::Mesh;
use crate::scene::PassId;
use anyhow::Result;

/// Formats a render target's colour attachment can have. Which of them a profile can render
/// into is the backend's business: webgl1 refuses what the tier lacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorFormat {
    /// 8-bit RGBA, renderable everywhere.
    Rgba8,
    /// 32-bit float RGBA (gl4; webgl1 with OES_texture_float + WEBGL_color_buffer_float).
    RgbaF32,
    /// One 32-bit float channel (gl4 only: WebGL 1 has no one-channel colour-renderable format;
    /// the webgl1 backend refuses it with that rule).
    R32F,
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

/// Tessellation spacing of the gl4 TES (`layout(triangles, SPACING, ccw)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    #[default]
    EqualSpacing,
    FractionalOdd,
    FractionalEven,
}

impl Spacing {
    pub fn glsl(self) -> &'static str {
        match self {
            Spacing::EqualSpacing => "equal_spacing",
            Spacing::FractionalOdd => "fractional_odd_spacing",
            Spacing::FractionalEven => "fractional_even_spacing",
        }
    }
}

pub trait Gpu {
    fn profile(&self) -> ProfileKind;

    /// The thesis faults this backend reproduces: those of `--thesis-fault` that its profile
    /// had (docs/DESIGN.md §5; none unless asked for).
    fn thesis_faults(&self) -> ThesisFaults;

    /// Reproduce `faults` from now on (only those of this profile are kept): passes built after
    /// this call follow them. References are built with none.
    fn set_thesis_faults(&mut self, faults: ThesisFaults);

    /// Compile and link a vertex and a fragment source (expanded, with their line maps: every
    /// compiler message names the original file and line), attribute `i` bound to
    /// `attributes[i]`. Setting a uniform the sources declare but the compiler removed does
    /// nothing (as WebGL's `uniform*(null, ...)`); one they do not declare is an error.
    fn link_program(
        &mut self,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        attributes: &[&str],
    ) -> Result<Program>;

    /// Compile and link `NAME.vert` + `NAME.frag` from the profile's shader folder.
    fn program(&mut self, vertex: &str, fragment: &str, attributes: &[&str]) -> Result<Program> {
        self.program_with_defines(vertex, fragment, attributes, &[])
    }

    /// [`Gpu::program`] with `#define NAME VALUE` lines inserted right after each `#version`
    /// line: compile-time constants (loop bounds, variants), as a page builds its sources by
    /// string concatenation. Messages place them in the pseudo-file `<defines>`.
    fn program_with_defines(
        &mut self,
        vertex: &str,
        fragment: &str,
        attributes: &[&str],
        defines: &[(&str, String)],
    ) -> Result<Program> {
        load_and_link(self, vertex, fragment, attributes, defines)
    }

    /// The PN tessellation program (`pn.vert`, `pn.tesc`, `pn.tese`, `geometry.frag`) with the
    /// given spacing. Only gl4 has tessellation shaders; webgl1 refuses with the rule.
    fn tess_program(&mut self, spacing: Spacing) -> Result<Program>;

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

    /// Draw a mesh's triangles as 3-vertex GL_PATCHES (gl4 only; webgl1 refuses).
    fn draw_patches(&mut self, mesh: &GpuMesh) -> Result<()>;

    /// Draw a mesh's triangles `instances` times (`drawElementsInstanced`: gl4, webgl2; webgl1
    /// draws instances only in its vertex-shader tessellation, through ANGLE_instanced_arrays).
    fn draw_mesh_instanced(&mut self, mesh: &GpuMesh, instances: u32) -> Result<()>;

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

    /// The driver's pending GL error (glGetError; None for NO_ERROR). The pass timer asks after
    /// every pass, so that a call the driver refused stops the run instead of leaving an image
    /// that is silently wrong.
    fn gl_error(&mut self) -> Option<u32>;

    /// Make the driver raise GL_INVALID_ENUM (glEnable of no capability): the fault
    /// `PORTLOSS_FAULT=gl-error:PASS` injects after PASS, so that the check above can be tested
    /// end to end (`tests/integration/faults.rs`).
    fn provoke_gl_error(&mut self);

    fn delete_target(&mut self, target: Target);

    fn delete_mesh(&mut self, mesh: GpuMesh);

    /// Free a program (its shaders went with linking). Passes free theirs in `delete`, so that
    /// sweeps and benchmarks that build many pipelines on one context do not pile them up.
    fn delete_program(&mut self, program: Program);

    /// `pass` has ended (called by the pass timer after each pass). The webgl1 and webgl2
    /// backends mark it in the trace they are recording, if any, with their read-back of the
    /// pass's outputs; nothing otherwise.
    fn pass_end(&mut self, _pass: PassId) -> Result<()> {
        Ok(())
    }

    // ---- added for the AO passes (implemented in aux_native.rs / aux_webgl1.rs) -------------

    /// Whether 2D texture arrays and framebuffers on their layers exist (gl4; WebGL 1 has
    /// none: [`Gpu::create_texture_array`] refuses with the rule).
    fn texture_arrays(&self) -> bool;

    /// A `width`×`height`×`layers` 2D texture array (NEAREST, clamped). gl4 only: webgl1
    /// refuses (WebGL 1 has no texture arrays).
    fn create_texture_array(
        &mut self,
        width: u32,
        height: u32,
        layers: u32,
        format: ColorFormat,
    ) -> Result<TextureArray>;

    /// A framebuffer whose colour attachment `i` is layer `first_layer + i` of `array`, for
    /// `i < count` (`glFramebufferTextureLayer`), all of them draw buffers. gl4 only.
    fn create_layer_target(
        &mut self,
        array: &TextureArray,
        first_layer: u32,
        count: u32,
    ) -> Result<LayerTarget>;

    /// Draw into a layer target and set the viewport to it. gl4 only.
    fn bind_layer_target(&mut self, target: &LayerTarget) -> Result<()>;

    /// Bind a texture array to texture unit `unit`. gl4 only.
    fn bind_texture_array(&mut self, unit: u32, array: &TextureArray) -> Result<()>;

    /// A small RGBA data texture (kernels, noise), NEAREST and clamped, uploaded with
    /// `texImage2D`; texels row by row from the bottom (GL order). Float texels need
    /// [`Gpu::float_textures`].
    fn create_data_texture(
        &mut self,
        width: u32,
        height: u32,
        texels: DataTexels<'_>,
    ) -> Result<glow::NativeTexture>;

    /// Whether float textures can be sampled (gl4; webgl1 with OES_texture_float).
    fn float_textures(&self) -> bool;

    /// Colour attachments one draw may write (gl4: GL_MAX_DRAW_BUFFERS; webgl1: the tier's
    /// MAX_DRAW_BUFFERS_WEBGL with WEBGL_draw_buffers, else 1).
    fn max_draw_buffers(&self) -> u32;

    /// Fragment-shader texture units (MAX_TEXTURE_IMAGE_UNITS).
    fn max_texture_units(&self) -> u32;

    // ---- what the passes decide by (they ask these, never which profile they run under) ----

    /// Whether shaders read a texel by its integer coordinates (GLSL `texelFetch`, WGSL
    /// `textureLoad`); WebGL 1's GLSL ES 1.00 has none (rule `no-texel-fetch`).
    fn has_texel_fetch(&self) -> bool;

    /// Whether loop bounds must be constant expressions (GLSL ES 1.00 Appendix A: WebGL 1),
    /// so that each pass's loop bounds are its `#define`s.
    fn loop_bounds_need_defines(&self) -> bool;

    /// Whether the profile's float colour targets are one-channel (R32F) with no RGBA8
    /// fallback: gl4, webgpu, and webgl2, whose tier without EXT_color_buffer_float refuses such
    /// a target by its rule. WebGL 1's float colour buffers are RGBA only (or absent:
    /// [`Gpu::float_targets`]).
    fn one_channel_float_targets(&self) -> bool;

    /// Whether the shaders take the storage variants (`PACKED_DEPTH`, ...) as defines: both GLSL
    /// dialects. A WGSL module has one variant, and a pipeline constant it does not declare is
    /// an error.
    fn shader_variants(&self) -> bool;

    /// How a pass's float output reaches its target, for the records.
    fn output_precision(&self) -> &'static str;

    /// Whether fragment shaders get `highp` (gl4: always; webgl1: the tier's
    /// GL_FRAGMENT_PRECISION_HIGH).
    fn fragment_highp(&self) -> bool;

    /// LINEAR minification and magnification on a target's colour texture (they are NEAREST):
    /// only the thesis' packed-depth fault asks for it.
    fn set_linear_filter(&mut self, texture: glow::NativeTexture) -> Result<()>;

    /// Free a texture made by [`Gpu::create_data_texture`].
    fn delete_texture(&mut self, texture: glow::NativeTexture);

    /// Free a texture array (gl4; webgl1 never has one, so there it does nothing).
    fn delete_texture_array(&mut self, array: TextureArray);

    /// Free a layer target's framebuffer (not the array; gl4; nothing on webgl1, which never
    /// has one).
    fn delete_layer_target(&mut self, target: LayerTarget);
}

/// What [`Gpu::program_with_defines`] does unless a backend says otherwise: both entry files of
/// the profile loaded with the defines inserted, and linked.
pub fn load_and_link<G: Gpu + ?Sized>(
    gpu: &mut G,
    vertex: &str,
    fragment: &str,
    attributes: &[&str],
    defines: &[(&str, String)],
) -> Result<Program> {
    let vs = shaders::load(gpu.profile(), vertex, defines)?;
    let fs = shaders::load(gpu.profile(), fragment, defines)?;
    gpu.link_program(&vs, &fs, attributes)
}

/// A 2D texture array (gl4 only).
#[derive(Debug)]
pub struct TextureArray {
    pub texture: glow::NativeTexture,
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub format: ColorFormat,
}

/// A framebuffer drawing into `count` consecutive layers of a texture array (gl4 only).
#[derive(Debug)]
pub struct LayerTarget {
    pub framebuffer: glow::NativeFramebuffer,
    pub first_layer: u32,
    pub count: u32,
    pub width: u32,
    pub height: u32,
}

/// The texels of a data texture, RGBA, 4 values a texel.
#[derive(Debug, Clone, Copy)]
pub enum DataTexels<'a> {
    RgbaF32(&'a [f32]),
    Rgba8(&'a [u8]),
}

impl DataTexels<'_> {
    /// The texels' bytes, checked to fill a `width`×`height` texture (`backend` names the
    /// profile in the error), and whether they are floats.
    pub fn bytes(&self, backend: &str, width: u32, height: u32) -> Result<(Vec<u8>, bool)> {
        let n = width as usize * height as usize * 4;
        let (len, what) = match self {
            DataTexels::RgbaF32(v) => (v.len(), "floats"),
            DataTexels::Rgba8(v) => (v.len(), "bytes"),
        };
        if len != n {
            anyhow::bail!("{backend}: data texture {width}x{height} needs {n} {what}, got {len}");
        }
        Ok(match self {
            DataTexels::RgbaF32(v) => (f32_bytes(v), true),
            DataTexels::Rgba8(v) => (v.to_vec(), false),
        })
    }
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
