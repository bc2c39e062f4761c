//! The webgl1 backend: every GL call goes through the WebGL 1 gate.
//!
//! Fallbacks are chosen here from what the tier grants, never silently: the caller asks
//! [`Webgl1Gpu::float_targets`] and picks its documented fallback, and the run record says which
//! ran.

use super::{
    include, ColorFormat, Gpu, GpuMesh, IndexType, MeshDraw, Program, ShaderSource, Spacing,
    Target, Uniform,
};
use crate::faults::{ThesisFault, ThesisFaults};
use crate::profile::{Extension, ProfileKind, Tier};
use crate::scene::Mesh;
use crate::scene::PassId;
use crate::tess::{index_plan, split_draws, IndexPlan};
use crate::webgl1::angle::{ShaderError, Stage};
use crate::webgl1::gate::{Gate, ShaderFile};
use crate::webgl1::link::{link_error_in_sources, LinkError};
use crate::webgl1::precision::PrecisionSwitch;
use crate::webgl1::rules;
use crate::webgl1::trace::{self, Trace};
use anyhow::{bail, Result};
use std::collections::HashMap;
use std::sync::Arc;

pub struct Webgl1Gpu {
    gate: Gate,
    fullscreen: glow::NativeBuffer,
    float_color: bool,
    /// The uniforms each program's sources declare (see [`Gpu::link_program`]).
    declared: HashMap<glow::NativeProgram, Vec<String>>,
    /// The thesis faults of webgl1 being reproduced.
    faults: ThesisFaults,
}

impl Webgl1Gpu {
    /// Ask for the extensions the pipeline can use, as a page would at start-up; the tier
    /// decides which it gets. Floats are computed by the tier's precision model.
    pub fn new(gl: Arc<glow::Context>, tier: Tier) -> Result<Webgl1Gpu> {
        Webgl1Gpu::with_precision(gl, tier, PrecisionSwitch::Tier)
    }

    /// [`Webgl1Gpu::new`] with the precision switch: the tier's model or fp32 everywhere.
    pub fn with_precision(
        gl: Arc<glow::Context>,
        tier: Tier,
        precision: PrecisionSwitch,
    ) -> Result<Webgl1Gpu> {
        Webgl1Gpu::with_gate(Gate::with_precision(gl, tier, precision))
    }

    /// [`Webgl1Gpu::with_precision`] with the gate recording a trace from its first call
    /// ([`crate::webgl1::trace`]); [`Webgl1Gpu::take_trace`] ends it.
    pub fn new_recording(
        gl: Arc<glow::Context>,
        tier: Tier,
        precision: PrecisionSwitch,
    ) -> Result<Webgl1Gpu> {
        let mut gate = Gate::with_precision(gl, tier, precision);
        gate.start_recording();
        Webgl1Gpu::with_gate(gate)
    }

    fn with_gate(mut gate: Gate) -> Result<Webgl1Gpu> {
        for ext in [
            Extension::OES_element_index_uint,
            Extension::OES_texture_float,
            Extension::WEBGL_color_buffer_float,
            Extension::WEBGL_draw_buffers,
            Extension::WEBGL_depth_texture,
            Extension::OES_standard_derivatives,
            Extension::ANGLE_instanced_arrays,
        ] {
            gate.get_extension(ext);
        }
        let enabled = gate.enabled_extensions();
        let float_color = enabled.contains(&Extension::OES_texture_float)
            && enabled.contains(&Extension::WEBGL_color_buffer_float);
        let fullscreen = gate.create_buffer()?;
        gate.bind_buffer(glow::ARRAY_BUFFER, Some(fullscreen))?;
        gate.buffer_data(
            glow::ARRAY_BUFFER,
            &super::f32_bytes(&super::FULLSCREEN_TRIANGLE),
            glow::STATIC_DRAW,
        )?;
        Ok(Webgl1Gpu {
            gate,
            fullscreen,
            float_color,
            declared: HashMap::new(),
            faults: ThesisFaults::NONE,
        })
    }

    pub fn gate(&mut self) -> &mut Gate {
        &mut self.gate
    }

    pub fn tier(&self) -> &Tier {
        self.gate.tier()
    }

    /// Name the part of the frame the next passes' trace marks belong to (None: none).
    pub fn set_trace_section(&mut self, section: Option<&str>) {
        if let Some(r) = self.gate.recorder_mut() {
            r.set_section(section.map(str::to_string));
        }
    }

    /// Stop recording and hand back the trace (None when not recording).
    pub fn take_trace(&mut self) -> Option<Trace> {
        self.gate.take_recording()
    }
}

impl Webgl1Gpu {
    fn upload_draw(&mut self, mesh: &Mesh, index_type: IndexType) -> Result<MeshDraw> {
        let vertices = self.gate.create_buffer()?;
        self.gate.bind_buffer(glow::ARRAY_BUFFER, Some(vertices))?;
        self.gate.buffer_data(
            glow::ARRAY_BUFFER,
            &super::interleave(mesh),
            glow::STATIC_DRAW,
        )?;
        let indices = self.gate.create_buffer()?;
        self.gate
            .bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(indices))?;
        self.gate.buffer_data(
            glow::ELEMENT_ARRAY_BUFFER,
            &super::index_bytes(&mesh.indices, index_type),
            glow::STATIC_DRAW,
        )?;
        Ok(MeshDraw {
            vertices,
            indices,
            index_count: mesh.indices.len() as u32,
            index_type,
        })
    }
}

impl Gpu for Webgl1Gpu {
    fn thesis_faults(&self) -> ThesisFaults {
        self.faults
    }

    fn set_thesis_faults(&mut self, faults: ThesisFaults) {
        self.faults = faults.on(self.profile());
    }

    fn profile(&self) -> ProfileKind {
        ProfileKind::Webgl1
    }

    fn link_program(
        &mut self,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        attributes: &[&str],
    ) -> Result<Program> {
        let raw = self
            .gate
            .create_program(
                ShaderFile {
                    label: &vertex.label,
                    source: &vertex.text,
                },
                ShaderFile {
                    label: &fragment.label,
                    source: &fragment.text,
                },
                attributes,
            )
            .map_err(|e| in_original_lines(e, vertex, fragment))?;
        let mut declared = include::declared_uniforms(&vertex.text);
        declared.extend(include::declared_uniforms(&fragment.text));
        self.declared.insert(raw, declared);
        Ok(Program { raw })
    }

    fn tess_program(&mut self, _spacing: Spacing) -> Result<Program> {
        Err(self
            .gate
            .refusal(
                "createShader(TESS_CONTROL_SHADER, TESS_EVALUATION_SHADER)",
                &rules::NO_TESSELLATION,
                "tessellate on the CPU or in the vertex shader",
            )
            .into())
    }

    fn upload_mesh(&mut self, mesh: &Mesh) -> Result<GpuMesh> {
        let has_uint = self
            .gate
            .enabled_extensions()
            .contains(&Extension::OES_element_index_uint);
        // The thesis uploaded 16-bit indices whatever the vertex count: past 65535 they wrap.
        let plan = if self.faults.contains(ThesisFault::IndexWrap) {
            IndexPlan::U16
        } else {
            index_plan(mesh.positions.len(), has_uint, &mesh.indices)
        };
        let draws = match plan {
            IndexPlan::U16 => vec![self.upload_draw(mesh, IndexType::U16)?],
            IndexPlan::U32 => vec![self.upload_draw(mesh, IndexType::U32)?],
            IndexPlan::SplitDraws(ranges) => {
                split_draws(&mesh.positions, &mesh.normals, &mesh.indices, &ranges)
                    .into_iter()
                    .map(|batch| {
                        let part = Mesh {
                            positions: batch.positions,
                            normals: batch.normals,
                            indices: batch.indices.iter().map(|&i| i as u32).collect(),
                        };
                        self.upload_draw(&part, IndexType::U16)
                    })
                    .collect::<Result<_>>()?
            }
        };
        Ok(GpuMesh { draws })
    }

    fn create_target(
        &mut self,
        width: u32,
        height: u32,
        colors: &[ColorFormat],
        depth: bool,
    ) -> Result<Target> {
        let gate = &mut self.gate;
        if width == 0 || height == 0 {
            bail!("webgl1: a {width}x{height} target is empty");
        }
        let framebuffer = gate.create_framebuffer()?;
        gate.bind_framebuffer(Some(framebuffer));
        let mut textures = Vec::new();
        let mut draw_buffers = Vec::new();
        for (i, &format) in colors.iter().enumerate() {
            let texture = gate.create_texture()?;
            gate.active_texture(0)?;
            gate.bind_texture(glow::TEXTURE_2D, Some(texture))?;
            let ty =
                match format {
                    ColorFormat::Rgba8 => glow::UNSIGNED_BYTE,
                    ColorFormat::RgbaF32 => glow::FLOAT,
                    ColorFormat::R32F => return Err(gate
                        .refusal(
                            "createTarget(R32F)",
                            &rules::TEX_FORMAT_TYPE,
                            "WebGL 1 has no one-channel colour-renderable format (R32F is ES 3 / \
                             WebGL 2); use RGBA (float with WEBGL_color_buffer_float) or RGBA8",
                        )
                        .into()),
                };
            gate.tex_image_2d(
                glow::TEXTURE_2D,
                0,
                glow::RGBA,
                width,
                height,
                glow::RGBA,
                ty,
                None,
            )?;
            super::aux_webgl1::nearest_clamped(gate)?;
            let attachment = glow::COLOR_ATTACHMENT0 + i as u32;
            gate.framebuffer_texture_2d(attachment, Some(texture))?;
            textures.push((texture, format));
            draw_buffers.push(attachment);
        }
        if colors.len() > 1 {
            gate.draw_buffers_webgl(&draw_buffers)?;
        }
        let depth_rb = if depth {
            let rb = gate.create_renderbuffer()?;
            gate.bind_renderbuffer(Some(rb));
            // WebGL's DEPTH_STENCIL renderbuffer: 24-bit depth in practice, like gl4's.
            gate.renderbuffer_storage(glow::DEPTH_STENCIL, width, height)?;
            gate.framebuffer_renderbuffer(glow::DEPTH_STENCIL_ATTACHMENT, Some(rb))?;
            Some(rb)
        } else {
            None
        };
        gate.check_framebuffer_status()?;
        Ok(Target {
            framebuffer,
            colors: textures,
            depth: depth_rb,
            width,
            height,
        })
    }

    fn bind_target(&mut self, target: &Target) -> Result<()> {
        self.gate.bind_framebuffer(Some(target.framebuffer));
        self.gate
            .viewport(0, 0, target.width as i32, target.height as i32)?;
        Ok(())
    }

    fn clear(&mut self, color: [f32; 4]) -> Result<()> {
        self.gate
            .clear_color(color[0], color[1], color[2], color[3]);
        self.gate
            .clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT)?;
        Ok(())
    }

    fn set_depth_test(&mut self, on: bool) -> Result<()> {
        if on {
            self.gate.enable(glow::DEPTH_TEST)?;
            self.gate.depth_func(glow::LESS);
        } else {
            self.gate.disable(glow::DEPTH_TEST)?;
        }
        Ok(())
    }

    fn use_program(&mut self, program: &Program) {
        self.gate.use_program(Some(program.raw));
    }

    fn set_uniform(&mut self, program: &Program, name: &str, value: Uniform) -> Result<()> {
        let Some(loc) = self.gate.get_uniform_location(program.raw, name) else {
            if include::declares(self.declared.get(&program.raw), name) {
                // Declared, and removed by the compiler: getUniformLocation gives null and a
                // page's uniform*(null, ...) does nothing.
                return Ok(());
            }
            bail!("webgl1: uniform `{name}` is not declared in the program");
        };
        let loc = Some(&loc);
        match value {
            Uniform::Int(v) => self.gate.uniform_1_i(loc, v)?,
            Uniform::Float(v) => self.gate.uniform_1_f(loc, v),
            Uniform::Vec2(v) => self.gate.uniform_2_f(loc, v),
            Uniform::Vec3(v) => self.gate.uniform_3_f(loc, v),
            Uniform::Vec4(v) => self.gate.uniform_4_f(loc, v),
            Uniform::Mat3(m) => self.gate.uniform_matrix_3_fv(loc, &m),
            Uniform::Mat4(m) => self.gate.uniform_matrix_4_fv(loc, &m),
        }
        Ok(())
    }

    fn bind_texture(&mut self, unit: u32, texture: glow::NativeTexture) -> Result<()> {
        self.gate.active_texture(unit)?;
        self.gate.bind_texture(glow::TEXTURE_2D, Some(texture))?;
        Ok(())
    }

    fn draw_mesh(&mut self, mesh: &GpuMesh) -> Result<()> {
        let g = &mut self.gate;
        for draw in &mesh.draws {
            g.bind_buffer(glow::ARRAY_BUFFER, Some(draw.vertices))?;
            g.enable_vertex_attrib_array(0)?;
            g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 24, 0)?;
            g.enable_vertex_attrib_array(1)?;
            g.vertex_attrib_pointer(1, 3, glow::FLOAT, false, 24, 12)?;
            g.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(draw.indices))?;
            let ty = match draw.index_type {
                IndexType::U16 => glow::UNSIGNED_SHORT,
                IndexType::U32 => glow::UNSIGNED_INT,
            };
            g.draw_elements(glow::TRIANGLES, draw.index_count as i32, ty, 0)?;
            g.disable_vertex_attrib_array(1);
        }
        Ok(())
    }

    fn draw_patches(&mut self, _mesh: &GpuMesh) -> Result<()> {
        // The gate refuses GL_PATCHES like any mode WebGL 1 lacks.
        self.gate.draw_arrays(glow::PATCHES, 0, 3)?;
        bail!("webgl1: the WebGL 1 gate let GL_PATCHES through, which WebGL 1 does not have")
    }

    fn draw_mesh_instanced(&mut self, _mesh: &GpuMesh, _instances: u32) -> Result<()> {
        bail!(
            "webgl1: instanced draws need ANGLE_instanced_arrays, which only the vertex-shader \
             tessellation (passes::tess_vs) uses"
        )
    }

    fn draw_fullscreen(&mut self) -> Result<()> {
        let g = &mut self.gate;
        g.bind_buffer(glow::ARRAY_BUFFER, Some(self.fullscreen))?;
        g.enable_vertex_attrib_array(0)?;
        g.vertex_attrib_pointer(0, 2, glow::FLOAT, false, 8, 0)?;
        g.draw_arrays(glow::TRIANGLES, 0, 3)?;
        Ok(())
    }

    fn read_rgba8(&mut self, target: &Target) -> Result<Vec<u8>> {
        self.gate.bind_framebuffer(Some(target.framebuffer));
        Ok(self
            .gate
            .read_pixels_rgba8(0, 0, target.width, target.height)?)
    }

    fn read_rgba_f32(&mut self, target: &Target) -> Result<Vec<f32>> {
        self.gate.bind_framebuffer(Some(target.framebuffer));
        Ok(self
            .gate
            .read_pixels_rgba_f32(0, 0, target.width, target.height)?)
    }

    fn float_targets(&self) -> bool {
        self.float_color
    }

    fn finish(&mut self) {
        self.gate.finish();
    }

    fn gl_error(&mut self) -> Option<u32> {
        self.gate.driver_error()
    }

    fn provoke_gl_error(&mut self) {
        self.gate.provoke_driver_error();
    }

    fn delete_target(&mut self, target: Target) {
        for (t, _) in target.colors {
            self.gate.delete_texture(t);
        }
        if let Some(rb) = target.depth {
            self.gate.delete_renderbuffer(rb);
        }
        self.gate.delete_framebuffer(target.framebuffer);
    }

    fn delete_mesh(&mut self, mesh: GpuMesh) {
        for draw in mesh.draws {
            self.gate.delete_buffer(draw.vertices);
            self.gate.delete_buffer(draw.indices);
        }
    }

    // The AO passes' additions: see aux_webgl1.rs (all through the gate).

    fn texture_arrays(&self) -> bool {
        false
    }

    fn create_texture_array(
        &mut self,
        width: u32,
        height: u32,
        layers: u32,
        _format: ColorFormat,
    ) -> Result<super::TextureArray> {
        super::aux_webgl1::refuse_texture_array(
            self,
            &format!("createTextureArray({width}x{height}x{layers})"),
        )
    }

    fn create_layer_target(
        &mut self,
        _array: &super::TextureArray,
        first_layer: u32,
        count: u32,
    ) -> Result<super::LayerTarget> {
        super::aux_webgl1::refuse_texture_array(
            self,
            &format!(
                "framebufferTextureLayer(layers {first_layer}..{})",
                first_layer + count
            ),
        )
    }

    fn bind_layer_target(&mut self, _target: &super::LayerTarget) -> Result<()> {
        super::aux_webgl1::refuse_texture_array(self, "bindLayerTarget")
    }

    fn bind_texture_array(&mut self, unit: u32, _array: &super::TextureArray) -> Result<()> {
        super::aux_webgl1::refuse_texture_array(
            self,
            &format!("bindTexture(TEXTURE_2D_ARRAY) on unit {unit}"),
        )
    }

    fn create_data_texture(
        &mut self,
        width: u32,
        height: u32,
        texels: super::DataTexels<'_>,
    ) -> Result<glow::NativeTexture> {
        super::aux_webgl1::create_data_texture(self, width, height, texels)
    }

    fn float_textures(&self) -> bool {
        super::aux_webgl1::float_textures(self)
    }

    fn max_draw_buffers(&self) -> u32 {
        super::aux_webgl1::max_draw_buffers(self)
    }

    fn max_texture_units(&self) -> u32 {
        self.tier().max_texture_image_units
    }

    fn fragment_highp(&self) -> bool {
        self.tier().fragment_precision_high
    }

    fn has_texel_fetch(&self) -> bool {
        false
    }

    fn loop_bounds_need_defines(&self) -> bool {
        true
    }

    fn one_channel_float_targets(&self) -> bool {
        false
    }

    fn shader_variants(&self) -> bool {
        true
    }

    fn output_precision(&self) -> &'static str {
        "the tier's float model (webgl1::precision): gl_FragColor / gl_FragData are written once, \
         at the end, from highp values, so a driver that stores an output written in a branch at \
         fp16 (Mesa llvmpipe does) stores the target's precision; fp16 only where the tier's \
         formats say so, rounded deliberately"
    }

    fn delete_program(&mut self, program: Program) {
        self.declared.remove(&program.raw);
        self.gate.delete_program(program.raw);
    }

    fn pass_end(&mut self, pass: PassId) -> Result<()> {
        Ok(trace::mark_pass_end(&mut self.gate, pass)?)
    }

    fn set_linear_filter(&mut self, texture: glow::NativeTexture) -> Result<()> {
        let gate = &mut self.gate;
        gate.active_texture(0)?;
        gate.bind_texture(glow::TEXTURE_2D, Some(texture))?;
        for pname in [glow::TEXTURE_MIN_FILTER, glow::TEXTURE_MAG_FILTER] {
            gate.tex_parameter_i(glow::TEXTURE_2D, pname, glow::LINEAR)?;
        }
        Ok(())
    }

    fn delete_texture(&mut self, texture: glow::NativeTexture) {
        self.gate.delete_texture(texture);
    }

    fn delete_texture_array(&mut self, _array: super::TextureArray) {
        // create_texture_array always refuses on webgl1: there is none to free.
    }

    fn delete_layer_target(&mut self, _target: super::LayerTarget) {
        // create_layer_target always refuses on webgl1: there is none to free.
    }
}

/// A program error in the coordinates of the files the sources were expanded from: ANGLE's
/// (file and line of the first error, the whole log) and the link checks' (`LABEL (line N)`).
fn in_original_lines(e: anyhow::Error, vs: &ShaderSource, fs: &ShaderSource) -> anyhow::Error {
    if let Some(shader) = e.downcast_ref::<ShaderError>() {
        let source = match shader.stage {
            Stage::Vertex => vs,
            Stage::Fragment => fs,
        };
        let mapped = shader.clone().in_sources(&source.lines);
        let in_include = mapped.file != source.label;
        let e = anyhow::Error::new(mapped);
        // Name the entry file too when the error is in a file it includes.
        return if in_include {
            e.context(source.label.clone())
        } else {
            e
        };
    }
    if let Some(link) = e.downcast_ref::<LinkError>() {
        return link_error_in_sources(link.clone(), vs, fs).into();
    }
    e
}

impl Webgl1Gpu {
    /// The gate, read-only (for queries from `&self`).
    pub fn gate_ref(&self) -> &Gate {
        &self.gate
    }
}
