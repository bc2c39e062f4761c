//! The native backend's GL calls, each forwarded to glow and, while recording (the webgl2 profile
//! under `run --trace`), recorded as the WebGL 2 call a page would make, in the trace format of
//! [`crate::webgl1::trace`].
//!
//! Every call of the backend's that WebGL 2 has goes through here, under glow's name and
//! arguments, so that no call site can leave a call out of a trace. Queries (`getParameter`,
//! compile and link status, info logs, `getError`) are forwarded unrecorded: a page asks its own,
//! and the replay checks every compile, link and error itself. [`RecordedGl::raw`] is the
//! context unrecorded, for what WebGL 2 has not (gl4's tessellation, webgpu's programs) and for
//! the tessellation table's transform feedback capture, which no run draws.
//!
//! To mark a pass's end as the webgl1 gate does, it keeps what the calls say: the framebuffer
//! bound and each framebuffer's colour textures, each texture's size and format, the textures
//! bound to each unit and which units each program's samplers read.

use crate::scene::PassId;
use crate::webgl1::trace::WebglVersion;
use crate::webgl1::trace::{exact, id_of, Call, MarkedOutput, Recorder, Trace, TraceId};
use anyhow::{bail, Result};
use glow::HasContext;
use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

pub(super) struct RecordedGl {
    gl: Arc<glow::Context>,
    /// Some while recording: from the backend's first call to [`RecordedGl::take_trace`].
    recording: Option<RefCell<Recording>>,
}

#[derive(Default)]
struct Recording {
    recorder: Recorder,
    /// Shader -> its trace id (numbered in the order made, as webgl1's) and whether it is a
    /// fragment shader. Every shader is here: the recording starts with the context.
    shaders: HashMap<glow::NativeShader, (u32, bool)>,
    active_unit: u32,
    /// (unit, target) -> the texture bound there.
    bound_textures: HashMap<(u32, u32), u32>,
    textures: HashMap<u32, TextureInfo>,
    framebuffers: HashMap<u32, FramebufferInfo>,
    bound_framebuffer: Option<glow::NativeFramebuffer>,
    program: Option<u32>,
    /// Program -> its samplers (what a draw with it samples).
    samplers: HashMap<u32, Vec<Sampler>>,
}

#[derive(Debug, Clone, Copy)]
struct TextureInfo {
    width: u32,
    height: u32,
    internal_format: u32,
}

#[derive(Debug, Clone)]
struct FramebufferInfo {
    framebuffer: glow::NativeFramebuffer,
    /// Colour attachment -> texture (a layer of an array counts as the array).
    colors: BTreeMap<u32, u32>,
}

#[derive(Debug, Clone, Copy)]
struct Sampler {
    location: u32,
    target: u32,
    unit: u32,
}

impl Recording {
    /// The texture bound to `target` on the active unit.
    fn bound(&self, target: u32) -> Option<u32> {
        self.bound_textures
            .get(&(self.active_unit, target))
            .copied()
    }

    /// A draw: what it drew into and what it sampled, for the pass's outputs.
    fn drawn(&mut self) {
        let drawn = self.bound_framebuffer.map(|fb| {
            let id = fb.trace_id();
            let colors = self
                .framebuffers
                .get(&id)
                .map(|f| f.colors.values().copied());
            (id, colors.into_iter().flatten().collect())
        });
        let sampled: Vec<u32> = self
            .program
            .and_then(|p| self.samplers.get(&p))
            .into_iter()
            .flatten()
            .filter_map(|s| self.bound_textures.get(&(s.unit, s.target)).copied())
            .collect();
        self.recorder.drawn(drawn, &sampled);
    }
}

/// The texture target a sampler type reads (None: not a sampler).
fn sampler_target(ty: u32) -> Option<u32> {
    match ty {
        glow::SAMPLER_2D
        | glow::SAMPLER_2D_SHADOW
        | glow::INT_SAMPLER_2D
        | glow::UNSIGNED_INT_SAMPLER_2D => Some(glow::TEXTURE_2D),
        glow::SAMPLER_2D_ARRAY
        | glow::SAMPLER_2D_ARRAY_SHADOW
        | glow::INT_SAMPLER_2D_ARRAY
        | glow::UNSIGNED_INT_SAMPLER_2D_ARRAY => Some(glow::TEXTURE_2D_ARRAY),
        glow::SAMPLER_3D | glow::INT_SAMPLER_3D | glow::UNSIGNED_INT_SAMPLER_3D => {
            Some(glow::TEXTURE_3D)
        }
        glow::SAMPLER_CUBE
        | glow::SAMPLER_CUBE_SHADOW
        | glow::INT_SAMPLER_CUBE
        | glow::UNSIGNED_INT_SAMPLER_CUBE => Some(glow::TEXTURE_CUBE_MAP),
        _ => None,
    }
}

/// The `readPixels` type a colour attachment of `internal_format` is read back with.
fn read_type(internal_format: u32) -> Option<u32> {
    match internal_format {
        glow::RGBA8 => Some(glow::UNSIGNED_BYTE),
        glow::RGBA32F | glow::R32F => Some(glow::FLOAT),
        _ => None,
    }
}

impl RecordedGl {
    /// `gl`, recording from its first call when `recording`.
    pub(super) fn new(gl: Arc<glow::Context>, recording: bool) -> RecordedGl {
        RecordedGl {
            gl,
            recording: recording.then(RefCell::default),
        }
    }

    /// The context, unrecorded (see the module's comment for what uses it).
    pub(super) fn raw(&self) -> &glow::Context {
        &self.gl
    }

    pub(super) fn arc(&self) -> Arc<glow::Context> {
        self.gl.clone()
    }

    /// Run `f` on the recording, while recording.
    fn with(&self, f: impl FnOnce(&mut Recording)) {
        if let Some(r) = &self.recording {
            f(&mut r.borrow_mut());
        }
    }

    /// Record the call `call` builds, while recording.
    fn record(&self, call: impl FnOnce(&mut Recording) -> Call) {
        self.with(|r| {
            let c = call(r);
            r.recorder.push(c);
        });
    }

    /// Record a draw call, and what it drew into and sampled.
    fn record_draw(&self, call: Call) {
        self.with(|r| {
            r.recorder.push(call);
            r.drawn();
        });
    }

    /// Name the part of the frame the next passes' marks belong to (None: none).
    pub(super) fn set_section(&self, section: Option<&str>) {
        self.with(|r| r.recorder.set_section(section.map(str::to_string)));
    }

    /// Stop recording and hand back the trace (None when not recording).
    pub(super) fn take_trace(
        &mut self,
        webgl: WebglVersion,
        tier: &str,
        fragment_precision_high: bool,
    ) -> Option<Trace> {
        let recording = self.recording.take()?.into_inner();
        Some(
            recording
                .recorder
                .finish(webgl, tier, fragment_precision_high),
        )
    }

    /// `getExtension(name)` as a page asks at start-up, recorded only: an OpenGL ES 3.2 driver
    /// has the WebGL 2 extensions built in, with nothing to enable; `granted` is the tier's
    /// answer (the replay enables only what it granted).
    pub(super) fn get_extension(&self, name: &str, granted: bool) {
        self.record(|_| Call::GetExtension {
            name: name.into(),
            granted,
        });
    }

    /// Mark the end of `pass`: read each of its outputs back (`readPixels` RGBA/UNSIGNED_BYTE,
    /// or RGBA/FLOAT for a float target), unrecorded, and restore the framebuffer binding.
    /// Nothing when not recording.
    pub(super) fn mark_pass_end(&self, pass: PassId) -> Result<()> {
        let Some(cell) = &self.recording else {
            return Ok(());
        };
        let mut r = cell.borrow_mut();
        let mut outputs = Vec::new();
        for id in r.recorder.take_pass_outputs() {
            // A framebuffer deleted within the pass has nothing left to compare.
            let Some(fb) = r.framebuffers.get(&id) else {
                continue;
            };
            let Some(texture) = fb.colors.get(&glow::COLOR_ATTACHMENT0) else {
                bail!("{pass}: output framebuffer {id} has no COLOR_ATTACHMENT0 to read back");
            };
            let Some(info) = r.textures.get(texture) else {
                bail!("{pass}: output framebuffer {id}'s texture {texture} has no storage");
            };
            let Some(ty) = read_type(info.internal_format) else {
                bail!(
                    "{pass}: output framebuffer {id} is in format 0x{:04X}, which a trace does \
                     not read back",
                    info.internal_format
                );
            };
            let (w, h) = (info.width, info.height);
            let mut bytes =
                vec![0u8; w as usize * h as usize * 4 * if ty == glow::FLOAT { 4 } else { 1 }];
            unsafe {
                self.gl
                    .bind_framebuffer(glow::FRAMEBUFFER, Some(fb.framebuffer));
                self.gl.read_pixels(
                    0,
                    0,
                    w as i32,
                    h as i32,
                    glow::RGBA,
                    ty,
                    glow::PixelPackData::Slice(Some(&mut bytes)),
                );
            }
            let output = MarkedOutput {
                framebuffer: id,
                width: w,
                height: h,
                ty,
                reference: String::new(),
            };
            outputs.push((output, bytes));
        }
        unsafe {
            self.gl
                .bind_framebuffer(glow::FRAMEBUFFER, r.bound_framebuffer)
        };
        r.recorder.mark(pass, outputs);
        Ok(())
    }
}

/// The calls WebGL 2 has, recorded. Safety: each is glow's call of the same name, with its
/// contract.
impl RecordedGl {
    pub(super) unsafe fn create_vertex_array(&self) -> Result<glow::NativeVertexArray, String> {
        let vao = self.gl.create_vertex_array()?;
        self.record(|_| Call::CreateVertexArray {
            ret: vao.trace_id(),
        });
        Ok(vao)
    }

    pub(super) unsafe fn bind_vertex_array(&self, vao: Option<glow::NativeVertexArray>) {
        self.record(|_| Call::BindVertexArray { array: id_of(vao) });
        self.gl.bind_vertex_array(vao);
    }

    pub(super) unsafe fn create_shader(&self, kind: u32) -> Result<glow::NativeShader, String> {
        let shader = self.gl.create_shader(kind)?;
        self.record(|r| {
            let id = r.recorder.new_shader_id();
            r.shaders
                .insert(shader, (id, kind == glow::FRAGMENT_SHADER));
            Call::CreateShader { ty: kind, ret: id }
        });
        Ok(shader)
    }

    /// glShaderSource, with `label` naming where the source came from (the trace keeps it).
    pub(super) unsafe fn shader_source(
        &self,
        shader: glow::NativeShader,
        label: &str,
        source: &str,
    ) {
        self.record(|r| {
            let (id, fragment) = r.shaders[&shader];
            Call::ShaderSource {
                shader: id,
                label: label.into(),
                source: r.recorder.shader_source(id, fragment, source),
            }
        });
        self.gl.shader_source(shader, source);
    }

    pub(super) unsafe fn compile_shader(&self, shader: glow::NativeShader) {
        self.record(|r| Call::CompileShader {
            shader: r.shaders[&shader].0,
        });
        self.gl.compile_shader(shader);
    }

    pub(super) unsafe fn delete_shader(&self, shader: glow::NativeShader) {
        self.record(|r| Call::DeleteShader {
            shader: r.shaders.remove(&shader).expect("made while recording").0,
        });
        self.gl.delete_shader(shader);
    }

    pub(super) unsafe fn create_program(&self) -> Result<glow::NativeProgram, String> {
        let program = self.gl.create_program()?;
        self.record(|_| Call::CreateProgram {
            ret: program.trace_id(),
        });
        Ok(program)
    }

    pub(super) unsafe fn attach_shader(
        &self,
        program: glow::NativeProgram,
        shader: glow::NativeShader,
    ) {
        self.record(|r| Call::AttachShader {
            program: program.trace_id(),
            shader: r.shaders[&shader].0,
        });
        self.gl.attach_shader(program, shader);
    }

    pub(super) unsafe fn bind_attrib_location(
        &self,
        program: glow::NativeProgram,
        index: u32,
        name: &str,
    ) {
        self.record(|_| Call::BindAttribLocation {
            program: program.trace_id(),
            index,
            name: name.into(),
        });
        self.gl.bind_attrib_location(program, index, name);
    }

    pub(super) unsafe fn transform_feedback_varyings(
        &self,
        program: glow::NativeProgram,
        varyings: &[&str],
        buffer_mode: u32,
    ) {
        self.record(|_| Call::TransformFeedbackVaryings {
            program: program.trace_id(),
            varyings: varyings.iter().map(|v| v.to_string()).collect(),
            buffer_mode,
        });
        self.gl
            .transform_feedback_varyings(program, varyings, buffer_mode);
    }

    /// glLinkProgram; while recording, a linked program's samplers are noted (at unit 0 until
    /// `uniform1i` sets them), for what its draws sample.
    pub(super) unsafe fn link_program(&self, program: glow::NativeProgram) {
        self.record(|_| Call::LinkProgram {
            program: program.trace_id(),
        });
        self.gl.link_program(program);
        if self.recording.is_none() || !self.gl.get_program_link_status(program) {
            return;
        }
        let mut samplers = Vec::new();
        for index in 0..self.gl.get_active_uniforms(program) {
            let Some(u) = self.gl.get_active_uniform(program, index) else {
                continue;
            };
            let Some(target) = sampler_target(u.utype) else {
                continue;
            };
            // An array's elements are `name[k]`, each its own location.
            let base = u.name.strip_suffix("[0]").unwrap_or(&u.name);
            for k in 0..u.size.max(1) {
                let name = if u.size > 1 {
                    format!("{base}[{k}]")
                } else {
                    u.name.clone()
                };
                if let Some(loc) = self.gl.get_uniform_location(program, &name) {
                    samplers.push(Sampler {
                        location: loc.0,
                        target,
                        unit: 0,
                    });
                }
            }
        }
        self.with(|r| drop(r.samplers.insert(program.trace_id(), samplers)));
    }

    pub(super) unsafe fn use_program(&self, program: Option<glow::NativeProgram>) {
        self.record(|r| {
            r.program = id_of(program);
            Call::UseProgram {
                program: id_of(program),
            }
        });
        self.gl.use_program(program);
    }

    pub(super) unsafe fn delete_program(&self, program: glow::NativeProgram) {
        self.record(|_| Call::DeleteProgram {
            program: program.trace_id(),
        });
        self.gl.delete_program(program);
    }

    /// glGetUniformLocation, recorded as the page's `getUniformLocation` when the uniform is
    /// active (a null location is never used: the backend skips setting it).
    pub(super) unsafe fn get_uniform_location(
        &self,
        program: glow::NativeProgram,
        name: &str,
    ) -> Option<glow::NativeUniformLocation> {
        let location = self.gl.get_uniform_location(program, name);
        if let Some(loc) = &location {
            let id = program.trace_id();
            self.record(|r| Call::GetUniformLocation {
                program: id,
                name: name.into(),
                ret: r.recorder.location_id(id, loc.0),
            });
        }
        location
    }

    /// The trace id of `loc` in the current program.
    fn location_id(r: &mut Recording, loc: Option<&glow::NativeUniformLocation>) -> Option<u32> {
        let program = r.program?;
        loc.map(|l| r.recorder.location_id(program, l.0))
    }

    pub(super) unsafe fn uniform_1_i32(&self, loc: Option<&glow::NativeUniformLocation>, v: i32) {
        self.record(|r| {
            // A sampler's unit.
            let current = r.program.and_then(|p| r.samplers.get_mut(&p));
            for s in current.into_iter().flatten() {
                if loc.is_some_and(|l| l.0 == s.location) {
                    s.unit = v as u32;
                }
            }
            Call::Uniform1i {
                location: Self::location_id(r, loc),
                value: v,
            }
        });
        self.gl.uniform_1_i32(loc, v);
    }

    pub(super) unsafe fn uniform_1_f32(&self, loc: Option<&glow::NativeUniformLocation>, v: f32) {
        self.record(|r| Call::Uniform1f {
            location: Self::location_id(r, loc),
            value: exact(&[v])[0],
        });
        self.gl.uniform_1_f32(loc, v);
    }

    pub(super) unsafe fn uniform_2_f32(
        &self,
        loc: Option<&glow::NativeUniformLocation>,
        x: f32,
        y: f32,
    ) {
        self.record(|r| Call::Uniform2f {
            location: Self::location_id(r, loc),
            value: [x as f64, y as f64],
        });
        self.gl.uniform_2_f32(loc, x, y);
    }

    pub(super) unsafe fn uniform_3_f32(
        &self,
        loc: Option<&glow::NativeUniformLocation>,
        x: f32,
        y: f32,
        z: f32,
    ) {
        self.record(|r| Call::Uniform3f {
            location: Self::location_id(r, loc),
            value: [x as f64, y as f64, z as f64],
        });
        self.gl.uniform_3_f32(loc, x, y, z);
    }

    pub(super) unsafe fn uniform_4_f32(
        &self,
        loc: Option<&glow::NativeUniformLocation>,
        x: f32,
        y: f32,
        z: f32,
        w: f32,
    ) {
        self.record(|r| Call::Uniform4f {
            location: Self::location_id(r, loc),
            value: [x as f64, y as f64, z as f64, w as f64],
        });
        self.gl.uniform_4_f32(loc, x, y, z, w);
    }

    pub(super) unsafe fn uniform_matrix_3_f32_slice(
        &self,
        loc: Option<&glow::NativeUniformLocation>,
        transpose: bool,
        v: &[f32],
    ) {
        self.record(|r| Call::UniformMatrix3fv {
            location: Self::location_id(r, loc),
            transpose,
            value: exact(v),
        });
        self.gl.uniform_matrix_3_f32_slice(loc, transpose, v);
    }

    pub(super) unsafe fn uniform_matrix_4_f32_slice(
        &self,
        loc: Option<&glow::NativeUniformLocation>,
        transpose: bool,
        v: &[f32],
    ) {
        self.record(|r| Call::UniformMatrix4fv {
            location: Self::location_id(r, loc),
            transpose,
            value: exact(v),
        });
        self.gl.uniform_matrix_4_f32_slice(loc, transpose, v);
    }

    pub(super) unsafe fn create_buffer(&self) -> Result<glow::NativeBuffer, String> {
        let buffer = self.gl.create_buffer()?;
        self.record(|_| Call::CreateBuffer {
            ret: buffer.trace_id(),
        });
        Ok(buffer)
    }

    pub(super) unsafe fn bind_buffer(&self, target: u32, buffer: Option<glow::NativeBuffer>) {
        self.record(|_| Call::BindBuffer {
            target,
            buffer: id_of(buffer),
        });
        self.gl.bind_buffer(target, buffer);
    }

    pub(super) unsafe fn buffer_data_u8_slice(&self, target: u32, data: &[u8], usage: u32) {
        self.record(|r| Call::BufferData {
            target,
            data: r.recorder.blob(data),
            usage,
        });
        self.gl.buffer_data_u8_slice(target, data, usage);
    }

    pub(super) unsafe fn delete_buffer(&self, buffer: glow::NativeBuffer) {
        self.record(|_| Call::DeleteBuffer {
            buffer: buffer.trace_id(),
        });
        self.gl.delete_buffer(buffer);
    }

    pub(super) unsafe fn enable_vertex_attrib_array(&self, index: u32) {
        self.record(|_| Call::EnableVertexAttribArray { index });
        self.gl.enable_vertex_attrib_array(index);
    }

    pub(super) unsafe fn disable_vertex_attrib_array(&self, index: u32) {
        self.record(|_| Call::DisableVertexAttribArray { index });
        self.gl.disable_vertex_attrib_array(index);
    }

    pub(super) unsafe fn vertex_attrib_pointer_f32(
        &self,
        index: u32,
        size: i32,
        ty: u32,
        normalized: bool,
        stride: i32,
        offset: i32,
    ) {
        self.record(|_| Call::VertexAttribPointer {
            index,
            size,
            ty,
            normalized,
            stride,
            offset,
        });
        self.gl
            .vertex_attrib_pointer_f32(index, size, ty, normalized, stride, offset);
    }

    pub(super) unsafe fn create_texture(&self) -> Result<glow::NativeTexture, String> {
        let texture = self.gl.create_texture()?;
        self.record(|_| Call::CreateTexture {
            ret: texture.trace_id(),
        });
        Ok(texture)
    }

    pub(super) unsafe fn active_texture(&self, unit: u32) {
        self.record(|r| {
            r.active_unit = unit.wrapping_sub(glow::TEXTURE0);
            Call::ActiveTexture { texture: unit }
        });
        self.gl.active_texture(unit);
    }

    pub(super) unsafe fn bind_texture(&self, target: u32, texture: Option<glow::NativeTexture>) {
        self.record(|r| {
            let key = (r.active_unit, target);
            match texture {
                Some(t) => drop(r.bound_textures.insert(key, t.trace_id())),
                None => drop(r.bound_textures.remove(&key)),
            }
            Call::BindTexture {
                target,
                texture: id_of(texture),
            }
        });
        self.gl.bind_texture(target, texture);
    }

    /// Note the storage of the texture bound to `target`.
    fn stored(r: &mut Recording, target: u32, width: u32, height: u32, internal_format: u32) {
        if let Some(t) = r.bound(target) {
            r.textures.insert(
                t,
                TextureInfo {
                    width,
                    height,
                    internal_format,
                },
            );
        }
    }

    pub(super) unsafe fn tex_storage_2d(
        &self,
        target: u32,
        levels: i32,
        internal_format: u32,
        width: i32,
        height: i32,
    ) {
        self.record(|r| {
            Self::stored(r, target, width as u32, height as u32, internal_format);
            Call::TexStorage2d {
                target,
                levels,
                internalformat: internal_format,
                width: width as u32,
                height: height as u32,
            }
        });
        self.gl
            .tex_storage_2d(target, levels, internal_format, width, height);
    }

    pub(super) unsafe fn tex_storage_3d(
        &self,
        target: u32,
        levels: i32,
        internal_format: u32,
        width: i32,
        height: i32,
        depth: i32,
    ) {
        self.record(|r| {
            Self::stored(r, target, width as u32, height as u32, internal_format);
            Call::TexStorage3d {
                target,
                levels,
                internalformat: internal_format,
                width: width as u32,
                height: height as u32,
                depth: depth as u32,
            }
        });
        self.gl
            .tex_storage_3d(target, levels, internal_format, width, height, depth);
    }

    /// glTexImage2D from `pixels` (None: storage only).
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn tex_image_2d(
        &self,
        target: u32,
        level: i32,
        internal_format: i32,
        width: i32,
        height: i32,
        border: i32,
        format: u32,
        ty: u32,
        pixels: Option<&[u8]>,
    ) {
        self.record(|r| {
            Self::stored(
                r,
                target,
                width as u32,
                height as u32,
                internal_format as u32,
            );
            Call::TexImage2d {
                target,
                level,
                internalformat: internal_format as u32,
                width: width as u32,
                height: height as u32,
                border,
                format,
                ty,
                pixels: pixels.map(|p| r.recorder.blob(p)),
            }
        });
        self.gl.tex_image_2d(
            target,
            level,
            internal_format,
            width,
            height,
            border,
            format,
            ty,
            glow::PixelUnpackData::Slice(pixels),
        );
    }

    pub(super) unsafe fn tex_parameter_i32(&self, target: u32, pname: u32, param: i32) {
        self.record(|_| Call::TexParameteri {
            target,
            pname,
            param: param as u32,
        });
        self.gl.tex_parameter_i32(target, pname, param);
    }

    pub(super) unsafe fn pixel_store_i32(&self, pname: u32, param: i32) {
        self.record(|_| Call::PixelStorei { pname, param });
        self.gl.pixel_store_i32(pname, param);
    }

    pub(super) unsafe fn delete_texture(&self, texture: glow::NativeTexture) {
        self.record(|r| {
            let id = texture.trace_id();
            // Deleting a texture unbinds it.
            r.bound_textures.retain(|_, t| *t != id);
            r.textures.remove(&id);
            Call::DeleteTexture { texture: id }
        });
        self.gl.delete_texture(texture);
    }

    pub(super) unsafe fn create_framebuffer(&self) -> Result<glow::NativeFramebuffer, String> {
        let framebuffer = self.gl.create_framebuffer()?;
        self.record(|r| {
            r.framebuffers.insert(
                framebuffer.trace_id(),
                FramebufferInfo {
                    framebuffer,
                    colors: BTreeMap::new(),
                },
            );
            Call::CreateFramebuffer {
                ret: framebuffer.trace_id(),
            }
        });
        Ok(framebuffer)
    }

    pub(super) unsafe fn bind_framebuffer(
        &self,
        target: u32,
        framebuffer: Option<glow::NativeFramebuffer>,
    ) {
        self.record(|r| {
            r.bound_framebuffer = framebuffer;
            Call::BindFramebuffer {
                target,
                framebuffer: id_of(framebuffer),
            }
        });
        self.gl.bind_framebuffer(target, framebuffer);
    }

    /// Note `texture` as the bound framebuffer's `attachment`, when a colour one.
    fn attached(r: &mut Recording, attachment: u32, texture: Option<glow::NativeTexture>) {
        let colors = (glow::COLOR_ATTACHMENT0..=glow::COLOR_ATTACHMENT31).contains(&attachment);
        let fb = r.bound_framebuffer.map(|f| f.trace_id());
        let Some(info) = fb
            .and_then(|f| r.framebuffers.get_mut(&f))
            .filter(|_| colors)
        else {
            return;
        };
        match texture {
            Some(t) => drop(info.colors.insert(attachment, t.trace_id())),
            None => drop(info.colors.remove(&attachment)),
        }
    }

    pub(super) unsafe fn framebuffer_texture_2d(
        &self,
        target: u32,
        attachment: u32,
        textarget: u32,
        texture: Option<glow::NativeTexture>,
        level: i32,
    ) {
        self.record(|r| {
            Self::attached(r, attachment, texture);
            Call::FramebufferTexture2d {
                target,
                attachment,
                textarget,
                texture: id_of(texture),
                level,
            }
        });
        self.gl
            .framebuffer_texture_2d(target, attachment, textarget, texture, level);
    }

    pub(super) unsafe fn framebuffer_texture_layer(
        &self,
        target: u32,
        attachment: u32,
        texture: Option<glow::NativeTexture>,
        level: i32,
        layer: i32,
    ) {
        self.record(|r| {
            Self::attached(r, attachment, texture);
            Call::FramebufferTextureLayer {
                target,
                attachment,
                texture: id_of(texture),
                level,
                layer,
            }
        });
        self.gl
            .framebuffer_texture_layer(target, attachment, texture, level, layer);
    }

    pub(super) unsafe fn draw_buffers(&self, buffers: &[u32]) {
        self.record(|_| Call::DrawBuffers {
            buffers: buffers.to_vec(),
        });
        self.gl.draw_buffers(buffers);
    }

    /// glCheckFramebufferStatus, recorded with the status the driver gave (the replay checks
    /// the browser gives the same).
    pub(super) unsafe fn check_framebuffer_status(&self, target: u32) -> u32 {
        let status = self.gl.check_framebuffer_status(target);
        self.record(|_| Call::CheckFramebufferStatus {
            target,
            expect: status,
        });
        status
    }

    pub(super) unsafe fn delete_framebuffer(&self, framebuffer: glow::NativeFramebuffer) {
        self.record(|r| {
            let id = framebuffer.trace_id();
            r.framebuffers.remove(&id);
            // Deleting the bound framebuffer binds the default one.
            if r.bound_framebuffer == Some(framebuffer) {
                r.bound_framebuffer = None;
            }
            Call::DeleteFramebuffer { framebuffer: id }
        });
        self.gl.delete_framebuffer(framebuffer);
    }

    pub(super) unsafe fn create_renderbuffer(&self) -> Result<glow::NativeRenderbuffer, String> {
        let rb = self.gl.create_renderbuffer()?;
        self.record(|_| Call::CreateRenderbuffer { ret: rb.trace_id() });
        Ok(rb)
    }

    pub(super) unsafe fn bind_renderbuffer(
        &self,
        target: u32,
        rb: Option<glow::NativeRenderbuffer>,
    ) {
        self.record(|_| Call::BindRenderbuffer {
            target,
            renderbuffer: id_of(rb),
        });
        self.gl.bind_renderbuffer(target, rb);
    }

    pub(super) unsafe fn renderbuffer_storage(
        &self,
        target: u32,
        internal_format: u32,
        width: i32,
        height: i32,
    ) {
        self.record(|_| Call::RenderbufferStorage {
            target,
            internalformat: internal_format,
            width: width as u32,
            height: height as u32,
        });
        self.gl
            .renderbuffer_storage(target, internal_format, width, height);
    }

    pub(super) unsafe fn framebuffer_renderbuffer(
        &self,
        target: u32,
        attachment: u32,
        renderbuffer_target: u32,
        rb: Option<glow::NativeRenderbuffer>,
    ) {
        self.record(|_| Call::FramebufferRenderbuffer {
            target,
            attachment,
            renderbuffertarget: renderbuffer_target,
            renderbuffer: id_of(rb),
        });
        self.gl
            .framebuffer_renderbuffer(target, attachment, renderbuffer_target, rb);
    }

    pub(super) unsafe fn delete_renderbuffer(&self, rb: glow::NativeRenderbuffer) {
        self.record(|_| Call::DeleteRenderbuffer {
            renderbuffer: rb.trace_id(),
        });
        self.gl.delete_renderbuffer(rb);
    }

    pub(super) unsafe fn viewport(&self, x: i32, y: i32, width: i32, height: i32) {
        self.record(|_| Call::Viewport {
            x,
            y,
            width,
            height,
        });
        self.gl.viewport(x, y, width, height);
    }

    pub(super) unsafe fn clear_color(&self, red: f32, green: f32, blue: f32, alpha: f32) {
        self.record(|_| Call::ClearColor {
            red: red as f64,
            green: green as f64,
            blue: blue as f64,
            alpha: alpha as f64,
        });
        self.gl.clear_color(red, green, blue, alpha);
    }

    pub(super) unsafe fn clear_depth_f32(&self, depth: f32) {
        self.record(|_| Call::ClearDepth {
            depth: depth as f64,
        });
        self.gl.clear_depth_f32(depth);
    }

    pub(super) unsafe fn clear(&self, mask: u32) {
        self.record(|_| Call::Clear { mask });
        self.gl.clear(mask);
    }

    pub(super) unsafe fn enable(&self, cap: u32) {
        self.record(|_| Call::Enable { cap });
        self.gl.enable(cap);
    }

    pub(super) unsafe fn disable(&self, cap: u32) {
        self.record(|_| Call::Disable { cap });
        self.gl.disable(cap);
    }

    pub(super) unsafe fn depth_func(&self, func: u32) {
        self.record(|_| Call::DepthFunc { func });
        self.gl.depth_func(func);
    }

    pub(super) unsafe fn draw_arrays(&self, mode: u32, first: i32, count: i32) {
        self.record_draw(Call::DrawArrays { mode, first, count });
        self.gl.draw_arrays(mode, first, count);
    }

    pub(super) unsafe fn draw_elements(&self, mode: u32, count: i32, ty: u32, offset: i32) {
        self.record_draw(Call::DrawElements {
            mode,
            count,
            ty,
            offset,
        });
        self.gl.draw_elements(mode, count, ty, offset);
    }

    pub(super) unsafe fn draw_elements_instanced(
        &self,
        mode: u32,
        count: i32,
        ty: u32,
        offset: i32,
        instance_count: i32,
    ) {
        self.record_draw(Call::DrawElementsInstanced {
            mode,
            count,
            ty,
            offset,
            instance_count,
        });
        self.gl
            .draw_elements_instanced(mode, count, ty, offset, instance_count);
    }

    pub(super) unsafe fn read_buffer(&self, src: u32) {
        self.record(|_| Call::ReadBuffer { src });
        self.gl.read_buffer(src);
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn read_pixels(
        &self,
        x: i32,
        y: i32,
        width: i32,
        height: i32,
        format: u32,
        ty: u32,
        pixels: glow::PixelPackData,
    ) {
        self.record(|_| Call::ReadPixels {
            x,
            y,
            width: width as u32,
            height: height as u32,
            format,
            ty,
        });
        self.gl.read_pixels(x, y, width, height, format, ty, pixels);
    }

    pub(super) unsafe fn finish(&self) {
        self.record(|_| Call::Finish);
        self.gl.finish();
    }
}

/// Queries, unrecorded: a page asks its own (the replay checks compile and link status and
/// `getError` itself).
impl RecordedGl {
    pub(super) unsafe fn get_shader_compile_status(&self, shader: glow::NativeShader) -> bool {
        self.gl.get_shader_compile_status(shader)
    }

    pub(super) unsafe fn get_shader_info_log(&self, shader: glow::NativeShader) -> String {
        self.gl.get_shader_info_log(shader)
    }

    pub(super) unsafe fn get_program_link_status(&self, program: glow::NativeProgram) -> bool {
        self.gl.get_program_link_status(program)
    }

    pub(super) unsafe fn get_program_info_log(&self, program: glow::NativeProgram) -> String {
        self.gl.get_program_info_log(program)
    }

    pub(super) unsafe fn get_error(&self) -> u32 {
        self.gl.get_error()
    }
}
