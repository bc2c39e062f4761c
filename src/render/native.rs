//! The native backend: glow on the driver directly. For gl4 (desktop OpenGL 4.5 core) no
//! restrictions beyond the driver's; for webgl2 (an OpenGL ES 3.2 context) the WebGL 2 gate's
//! checks first ([`crate::webgl2`]): every shader through ANGLE's WebGL 2 validator, every
//! target, array and draw-buffer count against the tier, no tessellation, float targets only
//! with EXT_color_buffer_float. Past those checks both profiles run the same code. For webgpu
//! (an OpenGL 4.5 core context) the programs are WGSL, translated by naga, with uniform buffers,
//! and every target and array is checked against the WebGPU tier ([`super::webgpu_native`]).

use super::recorded_gl::RecordedGl;
use super::{
    include, shaders, ColorFormat, Gpu, GpuMesh, IndexType, MeshDraw, Program, ShaderSource,
    Spacing, Target, Uniform,
};
use crate::faults::{ThesisFault, ThesisFaults};
use crate::profile::ProfileKind;
use crate::scene::{Mesh, PassId};
use crate::webgl1::angle::Stage;
use crate::webgl1::trace::{Trace, WebglVersion};
use crate::webgl2::{self, Webgl2Extension, Webgl2Tier};
use crate::webgpu::tier::WebgpuTier;
use anyhow::{anyhow, bail, Result};
use glow::HasContext;
use std::collections::HashMap;
use std::sync::Arc;

pub struct NativeGpu {
    /// Every call WebGL 2 has goes through it: recorded as a trace on a recording webgl2 backend.
    gl: RecordedGl,
    /// Core profile needs a bound VAO; one serves every draw (freed with the context).
    _vao: glow::NativeVertexArray,
    /// The uniforms each program's sources declare (see [`Gpu::link_program`]).
    declared: HashMap<glow::NativeProgram, Vec<String>>,
    /// The thesis faults of gl4 being reproduced (doubled full-screen passes).
    faults: ThesisFaults,
    /// The WebGL 2 tier this backend checks against: Some for webgl2, None for gl4.
    webgl2: Option<Webgl2Tier>,
    /// webgpu's tier and WGSL programs: Some for webgpu.
    webgpu: Option<super::webgpu_native::WebgpuState>,
}

impl NativeGpu {
    /// The gl4 backend, on an OpenGL 4.5 core context.
    pub fn new(gl: Arc<glow::Context>) -> Result<NativeGpu> {
        NativeGpu::open(RecordedGl::new(gl, false), None)
    }

    /// The webgl2 backend, on an OpenGL ES 3.x context, checked against `tier`.
    pub fn webgl2(gl: Arc<glow::Context>, tier: Webgl2Tier) -> Result<NativeGpu> {
        NativeGpu::open(RecordedGl::new(gl, false), Some(tier))
    }

    /// [`NativeGpu::webgl2`] recording a trace of its calls, as the WebGL 2 calls a page would
    /// make, from its first call ([`crate::webgl1::trace`]); [`NativeGpu::take_trace`] ends it.
    pub fn webgl2_recording(gl: Arc<glow::Context>, tier: Webgl2Tier) -> Result<NativeGpu> {
        NativeGpu::open(RecordedGl::new(gl, true), Some(tier))
    }

    /// The webgpu backend, on an OpenGL 4.5 core context, its WGSL checked against `tier`.
    pub fn webgpu(gl: Arc<glow::Context>, tier: WebgpuTier) -> Result<NativeGpu> {
        let mut gpu = NativeGpu::open(RecordedGl::new(gl, false), None)?;
        gpu.webgpu = Some(super::webgpu_native::WebgpuState::new(tier));
        Ok(gpu)
    }

    fn open(gl: RecordedGl, webgl2: Option<Webgl2Tier>) -> Result<NativeGpu> {
        if let Some(tier) = &webgl2 {
            // What a page asks for at start-up; the tier decides what it gets.
            for ext in [
                Webgl2Extension::EXT_color_buffer_float,
                Webgl2Extension::OES_texture_float_linear,
            ] {
                gl.get_extension(ext.name(), tier.has(ext));
            }
        }
        let vao =
            unsafe { gl.create_vertex_array() }.map_err(|e| anyhow!("glGenVertexArrays: {e}"))?;
        unsafe { gl.bind_vertex_array(Some(vao)) };
        Ok(NativeGpu {
            gl,
            _vao: vao,
            declared: HashMap::new(),
            faults: ThesisFaults::NONE,
            webgl2,
            webgpu: None,
        })
    }

    /// The WebGPU tier (None but on webgpu).
    pub fn webgpu_tier(&self) -> Option<&WebgpuTier> {
        self.webgpu.as_ref().map(|w| &w.tier)
    }

    pub(super) fn webgpu_state(&mut self) -> Option<&mut super::webgpu_native::WebgpuState> {
        self.webgpu.as_mut()
    }

    pub(super) fn gl_arc(&self) -> Arc<glow::Context> {
        self.gl.arc()
    }

    /// The calls WebGL 2 has, recorded while tracing (for the AO additions, aux_native.rs).
    pub(super) fn recorded_gl(&self) -> &RecordedGl {
        &self.gl
    }

    /// Name the part of the frame the next passes' trace marks belong to (None: none); nothing
    /// unless recording.
    pub fn set_trace_section(&mut self, section: Option<&str>) {
        self.gl.set_section(section);
    }

    /// Stop recording and hand back the trace (None when not recording).
    pub fn take_trace(&mut self) -> Option<Trace> {
        let tier = self.webgl2.as_ref()?;
        // GLSL ES 3.00 gives fragment shaders highp (§4.5.4).
        self.gl.take_trace(WebglVersion::Webgl2, &tier.name, true)
    }

    /// The WebGL 2 tier (None on gl4).
    pub fn webgl2_tier(&self) -> Option<&Webgl2Tier> {
        self.webgl2.as_ref()
    }

    /// A driver limit, on webgl2 at most the tier's (`tier`).
    fn limit(&self, pname: u32, tier: fn(&Webgl2Tier) -> u32) -> u32 {
        let driver = super::aux_native::get_u32(self, pname);
        self.webgl2.as_ref().map_or(driver, |t| driver.min(tier(t)))
    }

    /// On webgl2, refuse a colour format the tier cannot render into (float formats need
    /// EXT_color_buffer_float); `what` names the object for the message.
    pub(super) fn check_renderable(&self, format: ColorFormat, what: &str) -> Result<()> {
        let Some(tier) = &self.webgl2 else {
            return Ok(());
        };
        let float = matches!(format, ColorFormat::RgbaF32 | ColorFormat::R32F);
        if float && !tier.has(Webgl2Extension::EXT_color_buffer_float) {
            return Err(webgl2::refusal(
                format!(
                    "{what} in {format:?} needs EXT_color_buffer_float, which tier `{}` does not grant",
                    tier.name
                ),
                &webgl2::FLOAT_RENDER_TARGET,
            ));
        }
        Ok(())
    }

    /// What is beyond a limit (size, layers, attachments): on webgl2 a refusal citing WebGL 2's
    /// limits rule, the tier's limits being the ones checked; on gl4 the driver's.
    pub(super) fn beyond_limit(&self, message: String) -> anyhow::Error {
        if let Some(tier) = self.webgpu_tier() {
            return super::webgpu_native::refusal(tier, &message);
        }
        match &self.webgl2 {
            Some(tier) => {
                webgl2::refusal(format!("{message} (tier `{}`)", tier.name), &webgl2::LIMIT)
            }
            None => anyhow!("gl4: {message}"),
        }
    }

    /// Refuse `count` colour attachments drawn at once outside 1..=min(MAX_COLOR_ATTACHMENTS,
    /// MAX_DRAW_BUFFERS) (on webgl2 the tier's where lower than the driver's).
    pub(super) fn check_attachments(&self, count: usize) -> Result<()> {
        let attachments = self.limit(glow::MAX_COLOR_ATTACHMENTS, |t| t.max_color_attachments);
        let draw = self.limit(glow::MAX_DRAW_BUFFERS, |t| t.max_draw_buffers);
        if count == 0 || count > attachments.min(draw) as usize {
            return Err(self.beyond_limit(format!(
                "{count} colour attachments drawn at once is outside 1..=min(GL_MAX_COLOR_ATTACHMENTS \
                 {attachments}, GL_MAX_DRAW_BUFFERS {draw})"
            )));
        }
        Ok(())
    }

    /// On webgl2, refuse what WebGL 2 has no stage or primitive for.
    fn refuse_tessellation(&self, what: &str) -> Result<()> {
        match self.webgl2 {
            Some(_) => Err(webgl2::refusal(what, &webgl2::NO_TESSELLATION)),
            None => Ok(()),
        }
    }

    /// Rows of an image read back or uploaded, in GL's bottom-up order: a webgpu pass stores the
    /// image's top row first ([`crate::webgpu::program`]), so its rows are reversed.
    pub(super) fn rows_as_gl<T: Copy>(&self, data: &mut [T], row_len: usize) {
        if self.webgpu.is_some() {
            super::webgpu_native::flip_rows(data, row_len);
        }
    }

    /// The raw context, for gl4-only passes (tessellation, texture arrays, transform feedback),
    /// webgpu's programs and webgl2's tessellation capture: its calls are never recorded.
    pub fn gl(&self) -> &glow::Context {
        self.gl.raw()
    }

    fn compile(&self, kind: u32, source: &ShaderSource) -> Result<glow::NativeShader> {
        let label = &source.label;
        if let Some(tier) = &self.webgl2 {
            let stage = match kind {
                glow::VERTEX_SHADER => Stage::Vertex,
                glow::FRAGMENT_SHADER => Stage::Fragment,
                _ => {
                    return Err(webgl2::refusal(
                        format!("{label}: not a vertex or fragment shader"),
                        &webgl2::NO_TESSELLATION,
                    ))
                }
            };
            webgl2::validate(stage, source, tier).map_err(|e| anyhow!("webgl2: {e}"))?;
        }
        unsafe {
            let shader = self
                .gl
                .create_shader(kind)
                .map_err(|e| anyhow!("{label}: {e}"))?;
            self.gl.shader_source(shader, label, &source.text);
            self.gl.compile_shader(shader);
            if !self.gl.get_shader_compile_status(shader) {
                let log = self.gl.get_shader_info_log(shader);
                self.gl.delete_shader(shader);
                // Driver logs say `0:LINE(COL)`: put them in the original files' lines.
                bail!(
                    "{label}: the driver rejected it:\n{}",
                    source.lines.rewrite_log(log.trim_end())
                );
            }
            Ok(shader)
        }
    }

    /// The one gl4 compile-and-link: `stages` as (GL stage, expanded source), attribute `i`
    /// bound to `attributes[i]`, `feedback` the varyings transform feedback captures
    /// (interleaved; empty for none).
    pub fn link(
        &mut self,
        stages: &[(u32, &ShaderSource)],
        attributes: &[&str],
        feedback: &[&str],
    ) -> Result<Program> {
        let labels: Vec<&str> = stages.iter().map(|(_, s)| s.label.as_str()).collect();
        unsafe {
            let program = self
                .gl
                .create_program()
                .map_err(|e| anyhow!("glCreateProgram: {e}"))?;
            for &(kind, source) in stages {
                let shader = match self.compile(kind, source) {
                    Ok(shader) => shader,
                    Err(e) => {
                        self.gl.delete_program(program);
                        return Err(e);
                    }
                };
                self.gl.attach_shader(program, shader);
                self.gl.delete_shader(shader);
            }
            for (i, name) in attributes.iter().enumerate() {
                self.gl.bind_attrib_location(program, i as u32, name);
            }
            if !feedback.is_empty() {
                self.gl
                    .transform_feedback_varyings(program, feedback, glow::INTERLEAVED_ATTRIBS);
            }
            self.gl.link_program(program);
            if !self.gl.get_program_link_status(program) {
                let log = self.gl.get_program_info_log(program);
                self.gl.delete_program(program);
                bail!("{}: link failed:\n{}", labels.join(" + "), log.trim_end());
            }
            let declared = stages
                .iter()
                .flat_map(|(_, s)| include::declared_uniforms(&s.text))
                .collect();
            self.declared.insert(program, declared);
            Ok(Program { raw: program })
        }
    }

    /// Link entry files of `glsl_gl4/` given as (GL stage, file name), each with `defines`
    /// (see [`Gpu::program_with_defines`]); `feedback` as in [`NativeGpu::link`].
    pub fn program_from_files(
        &mut self,
        files: &[(u32, &str)],
        attributes: &[&str],
        feedback: &[&str],
        defines: &[(&str, String)],
    ) -> Result<Program> {
        let sources = files
            .iter()
            .map(|&(kind, file)| Ok((kind, shaders::load(self.profile(), file, defines)?)))
            .collect::<Result<Vec<_>>>()?;
        let stages: Vec<(u32, &ShaderSource)> = sources.iter().map(|(k, s)| (*k, s)).collect();
        self.link(&stages, attributes, feedback)
    }

    /// The PN tessellation program with `spacing` (`SPACING` in `pn.tese`) and `feedback`.
    pub fn pn_program(&mut self, spacing: Spacing, feedback: &[&str]) -> Result<Program> {
        self.program_from_files(
            &PN_PROGRAM,
            &super::MESH_ATTRIBUTES,
            feedback,
            &[("SPACING", spacing.glsl().to_string())],
        )
    }
}

/// The stages of the PN tessellation program.
pub const PN_PROGRAM: [(u32, &str); 4] = [
    (glow::VERTEX_SHADER, "pn.vert"),
    (glow::TESS_CONTROL_SHADER, "pn.tesc"),
    (glow::TESS_EVALUATION_SHADER, "pn.tese"),
    (glow::FRAGMENT_SHADER, "geometry.frag"),
];

impl NativeGpu {
    /// GL_MAX_TEXTURE_SIZE: the widest and highest target this context makes (on webgl2 at
    /// most the tier's).
    pub fn max_texture_size(&self) -> u32 {
        self.limit(glow::MAX_TEXTURE_SIZE, |t| t.max_texture_size)
    }

    /// GL_MAX_ARRAY_TEXTURE_LAYERS (on webgl2 at most the tier's).
    pub fn max_array_texture_layers(&self) -> u32 {
        self.limit(glow::MAX_ARRAY_TEXTURE_LAYERS, |t| {
            t.max_array_texture_layers
        })
    }

    /// Every draw of `mesh` as `mode` (TRIANGLES, or PATCHES of 3), `instances` times.
    pub fn draw_indexed(&mut self, mesh: &GpuMesh, mode: u32, instances: u32) {
        self.wgsl_flush();
        for draw in &mesh.draws {
            unsafe {
                self.gl.bind_buffer(glow::ARRAY_BUFFER, Some(draw.vertices));
                self.gl.enable_vertex_attrib_array(0);
                self.gl
                    .vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, 24, 0);
                self.gl.enable_vertex_attrib_array(1);
                self.gl
                    .vertex_attrib_pointer_f32(1, 3, glow::FLOAT, false, 24, 12);
                self.gl
                    .bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(draw.indices));
                let ty = match draw.index_type {
                    IndexType::U16 => glow::UNSIGNED_SHORT,
                    IndexType::U32 => glow::UNSIGNED_INT,
                };
                if instances == 1 {
                    self.gl.draw_elements(mode, draw.index_count as i32, ty, 0);
                } else {
                    self.gl.draw_elements_instanced(
                        mode,
                        draw.index_count as i32,
                        ty,
                        0,
                        instances as i32,
                    );
                }
                self.gl.disable_vertex_attrib_array(1);
            }
        }
    }
}

impl Gpu for NativeGpu {
    fn thesis_faults(&self) -> ThesisFaults {
        self.faults
    }

    fn set_thesis_faults(&mut self, faults: ThesisFaults) {
        self.faults = faults.on(self.profile());
    }

    fn profile(&self) -> ProfileKind {
        match (&self.webgl2, &self.webgpu) {
            (Some(_), _) => ProfileKind::Webgl2,
            (None, Some(_)) => ProfileKind::Webgpu,
            (None, None) => ProfileKind::Gl4,
        }
    }

    fn link_program(
        &mut self,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        attributes: &[&str],
    ) -> Result<Program> {
        if self.webgpu.is_some() {
            return self.link_wgsl(vertex, fragment, attributes, &[]);
        }
        self.link(
            &[
                (glow::VERTEX_SHADER, vertex),
                (glow::FRAGMENT_SHADER, fragment),
            ],
            attributes,
            &[],
        )
    }

    fn program_with_defines(
        &mut self,
        vertex: &str,
        fragment: &str,
        attributes: &[&str],
        defines: &[(&str, String)],
    ) -> Result<Program> {
        // WGSL takes the defines as pipeline constants, not as text.
        if self.webgpu.is_some() {
            return self.link_wgsl_files(vertex, fragment, attributes, defines);
        }
        super::load_and_link(self, vertex, fragment, attributes, defines)
    }

    fn tess_program(&mut self, spacing: Spacing) -> Result<Program> {
        self.refuse_tessellation("the PN tessellation program (pn.tesc, pn.tese)")?;
        self.pn_program(spacing, &[])
    }

    fn upload_mesh(&mut self, mesh: &Mesh) -> Result<GpuMesh> {
        let index_type = if mesh.positions.len() <= 65536 {
            IndexType::U16
        } else {
            IndexType::U32
        };
        unsafe {
            let vertices = self
                .gl
                .create_buffer()
                .map_err(|e| anyhow!("glGenBuffers: {e}"))?;
            self.gl.bind_buffer(glow::ARRAY_BUFFER, Some(vertices));
            self.gl.buffer_data_u8_slice(
                glow::ARRAY_BUFFER,
                &super::interleave(mesh),
                glow::STATIC_DRAW,
            );
            let indices = self
                .gl
                .create_buffer()
                .map_err(|e| anyhow!("glGenBuffers: {e}"))?;
            self.gl
                .bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(indices));
            self.gl.buffer_data_u8_slice(
                glow::ELEMENT_ARRAY_BUFFER,
                &super::index_bytes(&mesh.indices, index_type),
                glow::STATIC_DRAW,
            );
            Ok(GpuMesh {
                draws: vec![MeshDraw {
                    vertices,
                    indices,
                    index_count: mesh.indices.len() as u32,
                    index_type,
                }],
            })
        }
    }

    fn create_target(
        &mut self,
        width: u32,
        height: u32,
        colors: &[ColorFormat],
        depth: bool,
    ) -> Result<Target> {
        let max = self.max_texture_size();
        if width == 0 || height == 0 || width > max || height > max {
            return Err(self.beyond_limit(format!(
                "a {width}x{height} target is outside 1..=GL_MAX_TEXTURE_SIZE {max}"
            )));
        }
        self.check_attachments(colors.len())?;
        for &format in colors {
            self.check_renderable(format, "a render target")?;
        }
        if let Some(tier) = self.webgpu_tier() {
            super::webgpu_native::check_texture(tier, width, height, 1)?;
            super::webgpu_native::check_attachments(tier, colors)?;
        }
        unsafe {
            let framebuffer = self
                .gl
                .create_framebuffer()
                .map_err(|e| anyhow!("glGenFramebuffers: {e}"))?;
            self.gl
                .bind_framebuffer(glow::FRAMEBUFFER, Some(framebuffer));
            let mut textures = Vec::new();
            let mut draw_buffers = Vec::new();
            for (i, &format) in colors.iter().enumerate() {
                let texture = self
                    .gl
                    .create_texture()
                    .map_err(|e| anyhow!("glGenTextures: {e}"))?;
                self.gl.bind_texture(glow::TEXTURE_2D, Some(texture));
                self.gl.tex_storage_2d(
                    glow::TEXTURE_2D,
                    1,
                    super::aux_native::internal_format(format),
                    width as i32,
                    height as i32,
                );
                super::aux_native::nearest_clamped(&self.gl, glow::TEXTURE_2D);
                let attachment = glow::COLOR_ATTACHMENT0 + i as u32;
                self.gl.framebuffer_texture_2d(
                    glow::FRAMEBUFFER,
                    attachment,
                    glow::TEXTURE_2D,
                    Some(texture),
                    0,
                );
                textures.push((texture, format));
                draw_buffers.push(attachment);
            }
            self.gl.draw_buffers(&draw_buffers);
            let depth_rb = if depth {
                let rb = self
                    .gl
                    .create_renderbuffer()
                    .map_err(|e| anyhow!("glGenRenderbuffers: {e}"))?;
                self.gl.bind_renderbuffer(glow::RENDERBUFFER, Some(rb));
                // 24-bit, as the webgl1 profile's DEPTH_STENCIL renderbuffer: same depth test.
                self.gl.renderbuffer_storage(
                    glow::RENDERBUFFER,
                    glow::DEPTH24_STENCIL8,
                    width as i32,
                    height as i32,
                );
                self.gl.framebuffer_renderbuffer(
                    glow::FRAMEBUFFER,
                    glow::DEPTH_STENCIL_ATTACHMENT,
                    glow::RENDERBUFFER,
                    Some(rb),
                );
                Some(rb)
            } else {
                None
            };
            let status = self.gl.check_framebuffer_status(glow::FRAMEBUFFER);
            if status != glow::FRAMEBUFFER_COMPLETE {
                bail!("framebuffer incomplete (status 0x{status:04X})");
            }
            Ok(Target {
                framebuffer,
                colors: textures,
                depth: depth_rb,
                width,
                height,
            })
        }
    }

    fn bind_target(&mut self, target: &Target) -> Result<()> {
        unsafe {
            self.gl
                .bind_framebuffer(glow::FRAMEBUFFER, Some(target.framebuffer));
            self.gl
                .viewport(0, 0, target.width as i32, target.height as i32);
        }
        Ok(())
    }

    fn clear(&mut self, color: [f32; 4]) -> Result<()> {
        unsafe {
            self.gl.clear_color(color[0], color[1], color[2], color[3]);
            // glClearDepthf: in OpenGL ES and in OpenGL 4.1 and later.
            self.gl.clear_depth_f32(1.0);
            self.gl
                .clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        }
        Ok(())
    }

    fn set_depth_test(&mut self, on: bool) -> Result<()> {
        unsafe {
            if on {
                self.gl.enable(glow::DEPTH_TEST);
                self.gl.depth_func(glow::LESS);
            } else {
                self.gl.disable(glow::DEPTH_TEST);
            }
        }
        Ok(())
    }

    fn use_program(&mut self, program: &Program) {
        unsafe { self.gl.use_program(Some(program.raw)) };
        self.wgsl_use(program);
    }

    fn set_uniform(&mut self, program: &Program, name: &str, value: Uniform) -> Result<()> {
        if self.webgpu.is_some() {
            return self.wgsl_set_uniform(program, name, value);
        }
        unsafe {
            let loc = self.gl.get_uniform_location(program.raw, name);
            if loc.is_none() {
                if include::declares(self.declared.get(&program.raw), name) {
                    // Declared, and removed by the compiler (this dialect does not read it).
                    return Ok(());
                }
                bail!("uniform `{name}` is not declared in the program");
            }
            let loc = loc.as_ref();
            match value {
                Uniform::Int(v) => self.gl.uniform_1_i32(loc, v),
                Uniform::Float(v) => self.gl.uniform_1_f32(loc, v),
                Uniform::Vec2(v) => self.gl.uniform_2_f32(loc, v[0], v[1]),
                Uniform::Vec3(v) => self.gl.uniform_3_f32(loc, v[0], v[1], v[2]),
                Uniform::Vec4(v) => self.gl.uniform_4_f32(loc, v[0], v[1], v[2], v[3]),
                Uniform::Mat3(m) => self.gl.uniform_matrix_3_f32_slice(loc, false, &m),
                Uniform::Mat4(m) => self.gl.uniform_matrix_4_f32_slice(loc, false, &m),
            }
        }
        Ok(())
    }

    fn bind_texture(&mut self, unit: u32, texture: glow::NativeTexture) -> Result<()> {
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + unit);
            self.gl.bind_texture(glow::TEXTURE_2D, Some(texture));
        }
        Ok(())
    }

    fn draw_mesh(&mut self, mesh: &GpuMesh) -> Result<()> {
        self.draw_indexed(mesh, glow::TRIANGLES, 1);
        Ok(())
    }

    fn draw_mesh_instanced(&mut self, mesh: &GpuMesh, instances: u32) -> Result<()> {
        self.draw_indexed(mesh, glow::TRIANGLES, instances);
        Ok(())
    }

    fn draw_patches(&mut self, mesh: &GpuMesh) -> Result<()> {
        self.refuse_tessellation("drawElements(PATCHES)")?;
        unsafe { self.gl.raw().patch_parameter_i32(glow::PATCH_VERTICES, 3) };
        self.draw_indexed(mesh, glow::PATCHES, 1);
        Ok(())
    }

    fn draw_fullscreen(&mut self) -> Result<()> {
        // glsl_gl4/fullscreen.vert builds the triangle from gl_VertexID: no attributes. The
        // thesis drew a 4-vertex strip through it, which draws the triangle twice.
        let draws = if self.faults.contains(ThesisFault::DoubledPasses) {
            2
        } else {
            1
        };
        self.wgsl_flush();
        for _ in 0..draws {
            unsafe {
                self.gl.disable_vertex_attrib_array(0);
                self.gl.draw_arrays(glow::TRIANGLES, 0, 3);
            }
        }
        Ok(())
    }

    fn read_rgba8(&mut self, target: &Target) -> Result<Vec<u8>> {
        let mut out = vec![0u8; target.width as usize * target.height as usize * 4];
        unsafe {
            self.gl
                .bind_framebuffer(glow::FRAMEBUFFER, Some(target.framebuffer));
            self.gl.read_buffer(glow::COLOR_ATTACHMENT0);
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 4);
            self.gl.read_pixels(
                0,
                0,
                target.width as i32,
                target.height as i32,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelPackData::Slice(Some(&mut out)),
            );
        }
        self.rows_as_gl(&mut out, target.width as usize * 4);
        Ok(out)
    }

    fn read_rgba_f32(&mut self, target: &Target) -> Result<Vec<f32>> {
        let mut out = vec![0f32; target.width as usize * target.height as usize * 4];
        unsafe {
            self.gl
                .bind_framebuffer(glow::FRAMEBUFFER, Some(target.framebuffer));
            self.gl.read_buffer(glow::COLOR_ATTACHMENT0);
            self.gl.read_pixels(
                0,
                0,
                target.width as i32,
                target.height as i32,
                glow::RGBA,
                glow::FLOAT,
                glow::PixelPackData::Slice(Some(crate::webgl1::gate::bytemuck_f32(&mut out))),
            );
        }
        self.rows_as_gl(&mut out, target.width as usize * 4);
        Ok(out)
    }

    fn float_targets(&self) -> bool {
        self.webgl2
            .as_ref()
            .is_none_or(|t| t.has(Webgl2Extension::EXT_color_buffer_float))
    }

    fn finish(&mut self) {
        unsafe { self.gl.finish() };
    }

    fn gl_error(&mut self) -> Option<u32> {
        let code = unsafe { self.gl.get_error() };
        (code != glow::NO_ERROR).then_some(code)
    }

    fn provoke_gl_error(&mut self) {
        unsafe { self.gl.enable(u32::MAX) };
    }

    fn delete_target(&mut self, target: Target) {
        unsafe {
            for (t, _) in target.colors {
                self.gl.delete_texture(t);
            }
            if let Some(rb) = target.depth {
                self.gl.delete_renderbuffer(rb);
            }
            self.gl.delete_framebuffer(target.framebuffer);
        }
    }

    fn delete_mesh(&mut self, mesh: GpuMesh) {
        for draw in mesh.draws {
            unsafe {
                self.gl.delete_buffer(draw.vertices);
                self.gl.delete_buffer(draw.indices);
            }
        }
    }

    // The AO passes' additions: see aux_native.rs.

    fn texture_arrays(&self) -> bool {
        true
    }

    fn create_texture_array(
        &mut self,
        width: u32,
        height: u32,
        layers: u32,
        format: ColorFormat,
    ) -> Result<super::TextureArray> {
        super::aux_native::create_texture_array(self, width, height, layers, format)
    }

    fn create_layer_target(
        &mut self,
        array: &super::TextureArray,
        first_layer: u32,
        count: u32,
    ) -> Result<super::LayerTarget> {
        super::aux_native::create_layer_target(self, array, first_layer, count)
    }

    fn bind_layer_target(&mut self, target: &super::LayerTarget) -> Result<()> {
        super::aux_native::bind_layer_target(self, target)
    }

    fn bind_texture_array(&mut self, unit: u32, array: &super::TextureArray) -> Result<()> {
        super::aux_native::bind_texture_array(self, unit, array)
    }

    fn create_data_texture(
        &mut self,
        width: u32,
        height: u32,
        texels: super::DataTexels<'_>,
    ) -> Result<glow::NativeTexture> {
        super::aux_native::create_data_texture(self, width, height, texels)
    }

    fn float_textures(&self) -> bool {
        true
    }

    fn max_draw_buffers(&self) -> u32 {
        self.limit(glow::MAX_DRAW_BUFFERS, |t| t.max_draw_buffers)
    }

    fn max_texture_units(&self) -> u32 {
        self.limit(glow::MAX_TEXTURE_IMAGE_UNITS, |t| t.max_texture_image_units)
    }

    fn fragment_highp(&self) -> bool {
        true
    }

    fn has_texel_fetch(&self) -> bool {
        true
    }

    fn loop_bounds_need_defines(&self) -> bool {
        false
    }

    fn one_channel_float_targets(&self) -> bool {
        true
    }

    fn shader_variants(&self) -> bool {
        self.webgpu.is_none()
    }

    fn output_precision(&self) -> &'static str {
        match (&self.webgl2, &self.webgpu) {
            (Some(_), _) => {
                "the target's format (R32F through EXT_color_buffer_float: fp32); GLSL ES 3.00 \
                 highp is fp32, and the outputs are written as on gl4: this machine's Mesa keeps \
                 an ES 3.00 output written in a branch at fp32 (a test pins it), unlike webgl1's \
                 gl_FragColor"
            }
            (None, Some(_)) => {
                "the target's format (r32float: fp32); WGSL's f32 is fp32 (it has no lower \
                 precision but the optional f16 type, which the passes do not use)"
            }
            (None, None) => "the target's format (R32F: fp32)",
        }
    }

    /// On a recording webgl2 backend, mark the pass's end with its outputs' read-back.
    fn pass_end(&mut self, pass: PassId) -> Result<()> {
        self.gl.mark_pass_end(pass)
    }

    fn delete_program(&mut self, program: Program) {
        self.wgsl_delete(&program);
        self.declared.remove(&program.raw);
        unsafe { self.gl.delete_program(program.raw) };
    }

    fn set_linear_filter(&mut self, texture: glow::NativeTexture) -> Result<()> {
        unsafe {
            self.gl.active_texture(glow::TEXTURE0);
            self.gl.bind_texture(glow::TEXTURE_2D, Some(texture));
            for pname in [glow::TEXTURE_MIN_FILTER, glow::TEXTURE_MAG_FILTER] {
                self.gl
                    .tex_parameter_i32(glow::TEXTURE_2D, pname, glow::LINEAR as i32);
            }
        }
        Ok(())
    }

    fn delete_texture(&mut self, texture: glow::NativeTexture) {
        unsafe { self.gl.delete_texture(texture) };
    }

    fn delete_texture_array(&mut self, array: super::TextureArray) {
        unsafe { self.gl.delete_texture(array.texture) };
    }

    fn delete_layer_target(&mut self, target: super::LayerTarget) {
        unsafe { self.gl.delete_framebuffer(target.framebuffer) };
    }
}
