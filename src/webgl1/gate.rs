//! The WebGL 1 gate: the webgl1 profile's one door to GL.
//!
//! It exposes WebGL 1.0 calls only (names follow the WebGL IDL), checks every argument against
//! the WebGL 1.0 spec (§5–6) and the tier, and forwards to the driver. Extensions exist only
//! after [`Gate::get_extension`] was called for them *and* the tier grants them. A violation
//! is a [`GateError`] naming the call, what in it was wrong, the rule (from [`super::rules`]) and
//! the tier — the gate never falls back silently. Shaders go through ANGLE ([`super::angle`]) and the link-time checks
//! ([`super::link`]) before the driver sees them, and ANGLE's translation is rewritten to compute
//! by the tier's precision model ([`super::precision`]) whatever the driver does with precision
//! qualifiers.
//!
//! The driver underneath is an OpenGL ES 3.2 context (Mesa's answer to a 2.0 request), so the
//! gate maps WebGL's unsized float/half-float/depth formats to the sized ES 3 formats the driver
//! needs to render into them, as browsers do on ES 3 drivers.

use super::angle::{self, Stage};
use super::link;
use super::precision::{self, PrecisionSwitch, StageModel};
use super::rules::{self, Rule};
use super::trace::{self, Call, Recorder, Trace, TraceId};
use crate::profile::{Extension, PrecisionFormat, Tier};
use glow::HasContext;
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

/// HALF_FLOAT_OES: WebGL 1's enum for half-float texel data (ES 3's HALF_FLOAT is 0x140B).
pub const HALF_FLOAT_OES: u32 = 0x8D61;
/// UNSIGNED_INT_24_8_WEBGL from WEBGL_depth_texture.
pub const UNSIGNED_INT_24_8_WEBGL: u32 = 0x84FA;

/// A broken WebGL 1 rule: which call, what exactly was wrong in it, which rule, under which tier.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("WebGL 1 gate (tier `{tier}`): {call}: {detail} [rule: {rule}]")]
pub struct GateError {
    pub call: String,
    pub rule: &'static Rule,
    /// This call's values or objects that break the rule.
    pub detail: String,
    pub tier: String,
}

pub type GateResult<T> = Result<T, GateError>;

/// A shader source as a page would submit it, with the file it came from for error messages.
#[derive(Debug, Clone, Copy)]
pub struct ShaderFile<'a> {
    pub label: &'a str,
    pub source: &'a str,
}

#[derive(Debug, Clone, Copy)]
struct TextureInfo {
    width: u32,
    height: u32,
    /// WebGL `format` (RGBA, DEPTH_COMPONENT, ...) and `type` (UNSIGNED_BYTE, FLOAT, ...).
    format: u32,
    ty: u32,
    has_level0: bool,
    min_filter: u32,
    mag_filter: u32,
    wrap_s: u32,
    wrap_t: u32,
}

impl TextureInfo {
    fn is_pot(&self) -> bool {
        self.width.is_power_of_two() && self.height.is_power_of_two()
    }
}

#[derive(Debug, Default)]
struct ProgramInfo {
    /// Original (page) uniform name -> the name ANGLE gave it.
    uniform_names: HashMap<String, String>,
    /// Sampler uniform locations and the unit each was set to (0 until set).
    samplers: Vec<(glow::NativeUniformLocation, String, u32)>,
    labels: String,
}

#[derive(Debug, Default, Clone)]
struct FramebufferInfo {
    /// Attachment point -> texture.
    textures: HashMap<u32, glow::NativeTexture>,
    renderbuffers: HashMap<u32, (u32, u32, u32)>,
}

/// The gate over one GLES context.
pub struct Gate {
    gl: Arc<glow::Context>,
    tier: Tier,
    precision: PrecisionSwitch,
    enabled: HashSet<Extension>,
    buffer_targets: HashMap<glow::NativeBuffer, u32>,
    buffer_sizes: HashMap<glow::NativeBuffer, usize>,
    array_buffer: Option<glow::NativeBuffer>,
    element_buffer: Option<glow::NativeBuffer>,
    textures: HashMap<glow::NativeTexture, TextureInfo>,
    active_unit: u32,
    bound_textures: HashMap<u32, glow::NativeTexture>,
    programs: HashMap<glow::NativeProgram, ProgramInfo>,
    current_program: Option<glow::NativeProgram>,
    framebuffers: HashMap<glow::NativeFramebuffer, FramebufferInfo>,
    bound_framebuffer: Option<glow::NativeFramebuffer>,
    renderbuffers: HashMap<glow::NativeRenderbuffer, (u32, u32, u32)>,
    bound_renderbuffer: Option<glow::NativeRenderbuffer>,
    draw_call_count: u64,
    /// When on, every call forwarded is recorded as the page's WebGL call ([`super::trace`]).
    recorder: Option<Box<Recorder>>,
}

fn type_size(ty: u32) -> Option<u32> {
    match ty {
        glow::BYTE | glow::UNSIGNED_BYTE => Some(1),
        glow::SHORT | glow::UNSIGNED_SHORT => Some(2),
        glow::FLOAT => Some(4),
        _ => None,
    }
}

fn enum_name(e: u32) -> String {
    let name = match e {
        glow::RGBA => "RGBA",
        glow::RGB => "RGB",
        glow::ALPHA => "ALPHA",
        glow::LUMINANCE => "LUMINANCE",
        glow::LUMINANCE_ALPHA => "LUMINANCE_ALPHA",
        glow::DEPTH_COMPONENT => "DEPTH_COMPONENT",
        glow::DEPTH_STENCIL => "DEPTH_STENCIL",
        glow::UNSIGNED_BYTE => "UNSIGNED_BYTE",
        glow::UNSIGNED_SHORT => "UNSIGNED_SHORT",
        glow::UNSIGNED_INT => "UNSIGNED_INT",
        glow::FLOAT => "FLOAT",
        HALF_FLOAT_OES => "HALF_FLOAT_OES",
        glow::HALF_FLOAT => "HALF_FLOAT (ES 3)",
        glow::NEAREST => "NEAREST",
        glow::LINEAR => "LINEAR",
        glow::REPEAT => "REPEAT",
        glow::CLAMP_TO_EDGE => "CLAMP_TO_EDGE",
        glow::MIRRORED_REPEAT => "MIRRORED_REPEAT",
        glow::TEXTURE_2D => "TEXTURE_2D",
        glow::TEXTURE_2D_ARRAY => "TEXTURE_2D_ARRAY",
        glow::TEXTURE_3D => "TEXTURE_3D",
        glow::R32F => "R32F",
        glow::RGBA32F => "RGBA32F",
        glow::RGBA16F => "RGBA16F",
        glow::RED => "RED",
        glow::ARRAY_BUFFER => "ARRAY_BUFFER",
        glow::ELEMENT_ARRAY_BUFFER => "ELEMENT_ARRAY_BUFFER",
        glow::UNIFORM_BUFFER => "UNIFORM_BUFFER",
        glow::STATIC_DRAW => "STATIC_DRAW",
        glow::DYNAMIC_DRAW => "DYNAMIC_DRAW",
        glow::STREAM_DRAW => "STREAM_DRAW",
        glow::BYTE => "BYTE",
        glow::SHORT => "SHORT",
        glow::TEXTURE_CUBE_MAP => "TEXTURE_CUBE_MAP",
        glow::VERTEX_SHADER => "VERTEX_SHADER",
        glow::FRAGMENT_SHADER => "FRAGMENT_SHADER",
        glow::LOW_FLOAT => "LOW_FLOAT",
        glow::MEDIUM_FLOAT => "MEDIUM_FLOAT",
        glow::HIGH_FLOAT => "HIGH_FLOAT",
        glow::LOW_INT => "LOW_INT",
        glow::MEDIUM_INT => "MEDIUM_INT",
        glow::HIGH_INT => "HIGH_INT",
        _ => return format!("0x{e:04X}"),
    };
    name.to_string()
}

/// The detail for a texture target the gate does not implement.
fn texture_target(target: u32) -> String {
    format!("target {}", enum_name(target))
}

/// Byte size of one texel, for checking uploads.
fn texel_bytes(format: u32, ty: u32) -> Option<usize> {
    let channels = match format {
        glow::ALPHA | glow::LUMINANCE | glow::DEPTH_COMPONENT => 1,
        glow::LUMINANCE_ALPHA => 2,
        glow::RGB => 3,
        glow::RGBA => 4,
        _ => return None,
    };
    match ty {
        glow::UNSIGNED_BYTE => Some(channels),
        glow::UNSIGNED_SHORT_5_6_5
        | glow::UNSIGNED_SHORT_4_4_4_4
        | glow::UNSIGNED_SHORT_5_5_5_1 => Some(2),
        glow::FLOAT => Some(channels * 4),
        HALF_FLOAT_OES => Some(channels * 2),
        _ => None,
    }
}

impl Gate {
    /// A gate computing floats by the tier's precision model.
    pub fn new(gl: Arc<glow::Context>, tier: Tier) -> Gate {
        Gate::with_precision(gl, tier, PrecisionSwitch::Tier)
    }

    /// A gate computing floats by the tier's model or, with [`PrecisionSwitch::Fp32`], at fp32
    /// everywhere.
    pub fn with_precision(gl: Arc<glow::Context>, tier: Tier, precision: PrecisionSwitch) -> Gate {
        Gate {
            gl,
            tier,
            precision,
            enabled: HashSet::new(),
            buffer_targets: HashMap::new(),
            buffer_sizes: HashMap::new(),
            array_buffer: None,
            element_buffer: None,
            textures: HashMap::new(),
            active_unit: 0,
            bound_textures: HashMap::new(),
            programs: HashMap::new(),
            current_program: None,
            framebuffers: HashMap::new(),
            bound_framebuffer: None,
            renderbuffers: HashMap::new(),
            bound_renderbuffer: None,
            draw_call_count: 0,
            recorder: None,
        }
    }

    // ---- recording (webgl1::trace) ---------------------------------------------------------

    /// Record every call from now on, for a trace.
    pub fn start_recording(&mut self) {
        self.recorder = Some(Box::default());
    }

    /// The recorder, while recording.
    pub fn recorder_mut(&mut self) -> Option<&mut Recorder> {
        self.recorder.as_deref_mut()
    }

    /// Stop recording and hand back what was recorded (None if nothing was).
    pub fn take_recording(&mut self) -> Option<Trace> {
        let tier = &self.tier;
        self.recorder.take().map(|r| r.finish(tier))
    }

    /// Record the call `call` builds, when recording (it gets the recorder for its blobs).
    fn record(&mut self, call: impl FnOnce(&mut Recorder) -> Call) {
        if let Some(r) = self.recorder.as_deref_mut().filter(|r| r.is_on()) {
            let c = call(r);
            r.push(c);
        }
    }

    /// Record a draw call, and what it drew into and sampled (a pass's outputs are what it drew
    /// and did not sample again).
    fn record_draw(&mut self, call: Call) {
        if !self.recorder.as_deref().is_some_and(|r| r.is_on()) {
            return;
        }
        let drawn = self.bound_framebuffer.map(|fb| {
            let textures = self.framebuffers[&fb]
                .textures
                .values()
                .map(|t| t.trace_id())
                .collect();
            (fb.trace_id(), textures)
        });
        let sampled: Vec<u32> = self
            .current_program
            .and_then(|p| self.programs.get(&p))
            .map(|info| {
                info.samplers
                    .iter()
                    .filter_map(|(_, _, unit)| self.bound_textures.get(unit))
                    .map(|t| t.trace_id())
                    .collect()
            })
            .unwrap_or_default();
        if let Some(r) = self.recorder.as_deref_mut() {
            r.push(call);
            r.drawn(drawn, &sampled);
        }
    }

    /// The framebuffer bound now (None: the default one).
    pub fn bound_framebuffer(&self) -> Option<glow::NativeFramebuffer> {
        self.bound_framebuffer
    }

    /// The framebuffer with trace id `id`, its COLOR_ATTACHMENT0's width, height and WebGL type.
    pub fn color_attachment0(&self, id: u32) -> Option<(glow::NativeFramebuffer, u32, u32, u32)> {
        let (&fb, info) = self.framebuffers.iter().find(|(f, _)| f.trace_id() == id)?;
        let t = self
            .textures
            .get(info.textures.get(&glow::COLOR_ATTACHMENT0)?)?;
        Some((fb, t.width, t.height, t.ty))
    }

    pub fn tier(&self) -> &Tier {
        &self.tier
    }

    pub fn precision(&self) -> PrecisionSwitch {
        self.precision
    }

    /// What the driver compiles for a shader ANGLE translated to `code`: the translation
    /// rewritten to compute by this gate's precision model ([`precision::transform`]).
    fn driver_code(&self, stage: Stage, label: &str, code: &str) -> anyhow::Result<String> {
        let model = StageModel::of(&self.tier, stage, self.precision);
        precision::transform(code, stage, &model).map_err(|e| {
            anyhow::anyhow!(
                "{label}: the precision transform cannot rewrite ANGLE's translation, so the \
                 shader is not compiled: {e}"
            )
        })
    }

    /// Extensions the page asked for and got.
    pub fn enabled_extensions(&self) -> Vec<Extension> {
        let mut v: Vec<_> = self.enabled.iter().copied().collect();
        v.sort();
        v
    }

    pub fn draw_calls(&self) -> u64 {
        self.draw_call_count
    }

    /// The refusal of `call` by `rule` under this gate's tier; for the backend's own refusals of
    /// what WebGL 1 lacks, too.
    pub fn refusal(
        &self,
        call: impl Into<String>,
        rule: &'static Rule,
        detail: impl Into<String>,
    ) -> GateError {
        GateError {
            call: call.into(),
            rule,
            detail: detail.into(),
            tier: self.tier.name.clone(),
        }
    }

    fn err<T>(
        &self,
        call: impl Into<String>,
        rule: &'static Rule,
        detail: impl Into<String>,
    ) -> GateResult<T> {
        Err(self.refusal(call, rule, detail))
    }

    fn require(&self, ext: Extension, call: &str, what: &str) -> GateResult<()> {
        if self.enabled.contains(&ext) {
            return Ok(());
        }
        let name = ext.name();
        if self.tier.has(ext) {
            self.err(
                call,
                &rules::EXTENSION_NOT_ENABLED,
                format!("{what} needs {name}: call getExtension('{name}') first"),
            )
        } else {
            self.err(
                call,
                &rules::EXTENSION_NOT_GRANTED,
                format!("{what} needs {name}, which this tier does not grant"),
            )
        }
    }

    /// `getExtension(name)`: enables and returns true when the tier grants it.
    pub fn get_extension(&mut self, ext: Extension) -> bool {
        let granted = self.tier.has(ext);
        if granted {
            self.enabled.insert(ext);
        }
        self.record(|_| Call::GetExtension {
            name: ext.name().into(),
            granted,
        });
        granted
    }

    /// `getShaderPrecisionFormat(shadertype, precisiontype)`: the tier's format for that stage,
    /// qualifier and type (`[0, 0, 0]` for fragment highp on a tier without it, as ES 2.0 says).
    pub fn get_shader_precision_format(
        &self,
        shadertype: u32,
        precisiontype: u32,
    ) -> GateResult<PrecisionFormat> {
        let call = || {
            format!(
                "getShaderPrecisionFormat({}, {})",
                enum_name(shadertype),
                enum_name(precisiontype)
            )
        };
        let stage = match shadertype {
            glow::VERTEX_SHADER => &self.tier.precision.vertex,
            glow::FRAGMENT_SHADER => &self.tier.precision.fragment,
            other => {
                return self.err(
                    call(),
                    &rules::PRECISION_FORMAT_ENUMS,
                    format!("shadertype {} is not a shader type", enum_name(other)),
                )
            }
        };
        let format = match precisiontype {
            glow::LOW_FLOAT => stage.low_float,
            glow::MEDIUM_FLOAT => stage.medium_float,
            glow::HIGH_FLOAT => stage.high_float,
            glow::LOW_INT => stage.low_int,
            glow::MEDIUM_INT => stage.medium_int,
            glow::HIGH_INT => stage.high_int,
            other => {
                return self.err(
                    call(),
                    &rules::PRECISION_FORMAT_ENUMS,
                    format!("precisiontype {} is not a precision type", enum_name(other)),
                )
            }
        };
        Ok(format)
    }

    // ---- state -----------------------------------------------------------------------------

    pub fn viewport(&mut self, x: i32, y: i32, w: i32, h: i32) -> GateResult<()> {
        let max = self.tier.max_texture_size as i32;
        if w < 0 || h < 0 {
            return self.err(
                format!("viewport({x}, {y}, {w}, {h})"),
                &rules::VIEWPORT_NEGATIVE,
                "negative width or height",
            );
        }
        // The driver clamps to MAX_VIEWPORT_DIMS; WebGL pages see the tier's value, which for these
        // tiers equals MAX_TEXTURE_SIZE. Larger viewports would render differently, so refuse.
        if w > max || h > max {
            return self.err(
                format!("viewport({x}, {y}, {w}, {h})"),
                &rules::VIEWPORT_TOO_LARGE,
                format!("exceeds MAX_VIEWPORT_DIMS {max}"),
            );
        }
        self.record(|_| Call::Viewport {
            x,
            y,
            width: w,
            height: h,
        });
        unsafe { self.gl.viewport(x, y, w, h) };
        Ok(())
    }

    pub fn clear_color(&mut self, r: f32, g: f32, b: f32, a: f32) {
        let [red, green, blue, alpha] = trace::exact(&[r, g, b, a])[..] else {
            unreachable!("four values")
        };
        self.record(|_| Call::ClearColor {
            red,
            green,
            blue,
            alpha,
        });
        unsafe { self.gl.clear_color(r, g, b, a) };
    }

    pub fn clear(&mut self, mask: u32) -> GateResult<()> {
        let allowed = glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT | glow::STENCIL_BUFFER_BIT;
        if mask & !allowed != 0 {
            return self.err(
                format!("clear(0x{mask:X})"),
                &rules::CLEAR_MASK,
                format!("unknown bits 0x{:X} in the mask", mask & !allowed),
            );
        }
        self.check_framebuffer_complete("clear")?;
        self.record(|_| Call::Clear { mask });
        unsafe { self.gl.clear(mask) };
        Ok(())
    }

    pub fn enable(&mut self, cap: u32) -> GateResult<()> {
        self.check_cap(cap, "enable")?;
        self.record(|_| Call::Enable { cap });
        unsafe { self.gl.enable(cap) };
        Ok(())
    }

    pub fn disable(&mut self, cap: u32) -> GateResult<()> {
        self.check_cap(cap, "disable")?;
        self.record(|_| Call::Disable { cap });
        unsafe { self.gl.disable(cap) };
        Ok(())
    }

    fn check_cap(&self, cap: u32, call: &str) -> GateResult<()> {
        match cap {
            glow::BLEND
            | glow::CULL_FACE
            | glow::DEPTH_TEST
            | glow::DITHER
            | glow::POLYGON_OFFSET_FILL
            | glow::SAMPLE_ALPHA_TO_COVERAGE
            | glow::SAMPLE_COVERAGE
            | glow::SCISSOR_TEST
            | glow::STENCIL_TEST => Ok(()),
            other => self.err(
                format!("{call}({})", enum_name(other)),
                &rules::ENABLE_CAP,
                format!("{} is not a WebGL 1 capability", enum_name(other)),
            ),
        }
    }

    pub fn depth_func(&mut self, func: u32) {
        self.record(|_| Call::DepthFunc { func });
        unsafe { self.gl.depth_func(func) };
    }

    pub fn depth_mask(&mut self, flag: bool) {
        self.record(|_| Call::DepthMask { flag });
        unsafe { self.gl.depth_mask(flag) };
    }

    pub fn cull_face(&mut self, mode: u32) {
        self.record(|_| Call::CullFace { mode });
        unsafe { self.gl.cull_face(mode) };
    }

    pub fn blend_func(&mut self, src: u32, dst: u32) {
        self.record(|_| Call::BlendFunc {
            sfactor: src,
            dfactor: dst,
        });
        unsafe { self.gl.blend_func(src, dst) };
    }

    pub fn finish(&mut self) {
        self.record(|_| Call::Finish);
        unsafe { self.gl.finish() };
    }

    /// The driver's pending GL error, if any: the harness's own check after each pass (not a
    /// call of the page's, so it is not recorded in the trace).
    pub fn driver_error(&self) -> Option<u32> {
        let code = unsafe { self.gl.get_error() };
        (code != glow::NO_ERROR).then_some(code)
    }

    /// Make the driver raise GL_INVALID_ENUM behind the gate's back (a call the gate would
    /// refuse): the injected fault that tests [`Gate::driver_error`]'s check end to end.
    pub fn provoke_driver_error(&self) {
        unsafe { self.gl.enable(u32::MAX) };
    }

    // ---- buffers ---------------------------------------------------------------------------

    pub fn create_buffer(&mut self) -> GateResult<glow::NativeBuffer> {
        let b = unsafe { self.gl.create_buffer() }
            .or_else(|e| self.err("createBuffer()", &rules::DRIVER_ERROR, e))?;
        self.record(|_| Call::CreateBuffer { ret: b.trace_id() });
        Ok(b)
    }

    pub fn bind_buffer(
        &mut self,
        target: u32,
        buffer: Option<glow::NativeBuffer>,
    ) -> GateResult<()> {
        let call = || format!("bindBuffer({})", enum_name(target));
        if target != glow::ARRAY_BUFFER && target != glow::ELEMENT_ARRAY_BUFFER {
            return self.err(
                call(),
                &rules::BUFFER_TARGETS,
                format!("{} is not a WebGL 1 buffer target", enum_name(target)),
            );
        }
        if let Some(b) = buffer {
            match self.buffer_targets.get(&b) {
                Some(&first) if first != target => {
                    return self.err(
                        call(),
                        &rules::BUFFER_TARGET_FIXED,
                        format!("this buffer was first bound to {}", enum_name(first)),
                    )
                }
                Some(_) => {}
                None => {
                    self.buffer_targets.insert(b, target);
                }
            }
        }
        if target == glow::ARRAY_BUFFER {
            self.array_buffer = buffer;
        } else {
            self.element_buffer = buffer;
        }
        self.record(|_| Call::BindBuffer {
            target,
            buffer: trace::id_of(buffer),
        });
        unsafe { self.gl.bind_buffer(target, buffer) };
        Ok(())
    }

    pub fn buffer_data(&mut self, target: u32, data: &[u8], usage: u32) -> GateResult<()> {
        let call = || format!("bufferData({}, {} bytes)", enum_name(target), data.len());
        if !matches!(
            usage,
            glow::STATIC_DRAW | glow::DYNAMIC_DRAW | glow::STREAM_DRAW
        ) {
            return self.err(
                call(),
                &rules::BUFFER_USAGE,
                format!("usage {}", enum_name(usage)),
            );
        }
        let bound = match target {
            glow::ARRAY_BUFFER => self.array_buffer,
            glow::ELEMENT_ARRAY_BUFFER => self.element_buffer,
            _ => {
                return self.err(
                    call(),
                    &rules::BUFFER_TARGETS,
                    format!("{} is not a WebGL 1 buffer target", enum_name(target)),
                )
            }
        };
        let Some(buffer) = bound else {
            return self.err(
                call(),
                &rules::NO_BUFFER_BOUND,
                format!("no buffer bound to {}", enum_name(target)),
            );
        };
        self.buffer_sizes.insert(buffer, data.len());
        self.record(|r| Call::BufferData {
            target,
            data: r.blob(data),
            usage,
        });
        unsafe { self.gl.buffer_data_u8_slice(target, data, usage) };
        Ok(())
    }

    pub fn delete_buffer(&mut self, buffer: glow::NativeBuffer) {
        self.buffer_targets.remove(&buffer);
        self.buffer_sizes.remove(&buffer);
        if self.array_buffer == Some(buffer) {
            self.array_buffer = None;
        }
        if self.element_buffer == Some(buffer) {
            self.element_buffer = None;
        }
        self.record(|_| Call::DeleteBuffer {
            buffer: buffer.trace_id(),
        });
        unsafe { self.gl.delete_buffer(buffer) };
    }

    pub fn delete_texture(&mut self, texture: glow::NativeTexture) {
        self.textures.remove(&texture);
        self.bound_textures.retain(|_, t| *t != texture);
        self.record(|_| Call::DeleteTexture {
            texture: texture.trace_id(),
        });
        unsafe { self.gl.delete_texture(texture) };
    }

    pub fn delete_framebuffer(&mut self, fb: glow::NativeFramebuffer) {
        self.framebuffers.remove(&fb);
        if self.bound_framebuffer == Some(fb) {
            self.bound_framebuffer = None;
        }
        self.record(|_| Call::DeleteFramebuffer {
            framebuffer: fb.trace_id(),
        });
        unsafe { self.gl.delete_framebuffer(fb) };
    }

    pub fn delete_program(&mut self, program: glow::NativeProgram) {
        self.programs.remove(&program);
        if self.current_program == Some(program) {
            self.current_program = None;
        }
        self.record(|_| Call::DeleteProgram {
            program: program.trace_id(),
        });
        unsafe { self.gl.delete_program(program) };
    }

    pub fn delete_renderbuffer(&mut self, rb: glow::NativeRenderbuffer) {
        self.renderbuffers.remove(&rb);
        if self.bound_renderbuffer == Some(rb) {
            self.bound_renderbuffer = None;
        }
        self.record(|_| Call::DeleteRenderbuffer {
            renderbuffer: rb.trace_id(),
        });
        unsafe { self.gl.delete_renderbuffer(rb) };
    }

    // ---- vertex attributes -----------------------------------------------------------------

    pub fn vertex_attrib_pointer(
        &mut self,
        index: u32,
        size: i32,
        ty: u32,
        normalized: bool,
        stride: i32,
        offset: i32,
    ) -> GateResult<()> {
        let call = || {
            format!(
                "vertexAttribPointer({index}, {size}, {}, {stride}, {offset})",
                enum_name(ty)
            )
        };
        self.check_attrib_index(call(), index)?;
        if !(1..=4).contains(&size) {
            return self.err(call(), &rules::ATTRIB_SIZE, format!("size {size}"));
        }
        let Some(bytes) = type_size(ty) else {
            return self.err(
                call(),
                &rules::ATTRIB_TYPE,
                format!("type {}", enum_name(ty)),
            );
        };
        if self.array_buffer.is_none() {
            return self.err(
                call(),
                &rules::NO_CLIENT_ARRAYS,
                "no buffer bound to ARRAY_BUFFER",
            );
        }
        if !(0..=255).contains(&stride) {
            return self.err(call(), &rules::MAX_STRIDE, format!("stride {stride}"));
        }
        if offset < 0
            || !(offset as u32).is_multiple_of(bytes)
            || !(stride as u32).is_multiple_of(bytes)
        {
            return self.err(
                call(),
                &rules::OFFSET_ALIGNMENT,
                format!(
                    "offset {offset} and stride {stride} must be multiples of the type size {bytes}"
                ),
            );
        }
        self.record(|_| Call::VertexAttribPointer {
            index,
            size,
            ty,
            normalized,
            stride,
            offset,
        });
        unsafe {
            self.gl
                .vertex_attrib_pointer_f32(index, size, ty, normalized, stride, offset)
        };
        Ok(())
    }

    pub fn enable_vertex_attrib_array(&mut self, index: u32) -> GateResult<()> {
        self.check_attrib_index(format!("enableVertexAttribArray({index})"), index)?;
        self.record(|_| Call::EnableVertexAttribArray { index });
        unsafe { self.gl.enable_vertex_attrib_array(index) };
        Ok(())
    }

    fn check_attrib_index(&self, call: String, index: u32) -> GateResult<()> {
        let max = self.tier.max_vertex_attribs;
        if index >= max {
            return self.err(
                call,
                &rules::MAX_VERTEX_ATTRIBS,
                format!("index {index} >= MAX_VERTEX_ATTRIBS {max}"),
            );
        }
        Ok(())
    }

    pub fn disable_vertex_attrib_array(&mut self, index: u32) {
        self.record(|_| Call::DisableVertexAttribArray { index });
        unsafe { self.gl.disable_vertex_attrib_array(index) };
    }

    /// ANGLE_instanced_arrays' `vertexAttribDivisorANGLE`.
    pub fn vertex_attrib_divisor_angle(&mut self, index: u32, divisor: u32) -> GateResult<()> {
        self.require(
            Extension::ANGLE_instanced_arrays,
            "vertexAttribDivisorANGLE",
            "instancing",
        )?;
        self.check_attrib_index(
            format!("vertexAttribDivisorANGLE({index}, {divisor})"),
            index,
        )?;
        self.record(|_| Call::VertexAttribDivisorAngle { index, divisor });
        unsafe { self.gl.vertex_attrib_divisor(index, divisor) };
        Ok(())
    }

    // ---- textures --------------------------------------------------------------------------

    pub fn create_texture(&mut self) -> GateResult<glow::NativeTexture> {
        let t = unsafe { self.gl.create_texture() }
            .or_else(|e| self.err("createTexture()", &rules::DRIVER_ERROR, e))?;
        self.record(|_| Call::CreateTexture { ret: t.trace_id() });
        Ok(t)
    }

    pub fn active_texture(&mut self, unit: u32) -> GateResult<()> {
        let max = self.tier.max_combined_texture_image_units;
        if unit >= max {
            return self.err(
                format!("activeTexture(TEXTURE{unit})"),
                &rules::TEXTURE_UNIT_RANGE,
                format!("unit {unit} >= MAX_COMBINED_TEXTURE_IMAGE_UNITS {max}"),
            );
        }
        self.active_unit = unit;
        self.record(|_| Call::ActiveTexture {
            texture: glow::TEXTURE0 + unit,
        });
        unsafe { self.gl.active_texture(glow::TEXTURE0 + unit) };
        Ok(())
    }

    pub fn bind_texture(
        &mut self,
        target: u32,
        texture: Option<glow::NativeTexture>,
    ) -> GateResult<()> {
        if target != glow::TEXTURE_2D {
            let call = format!("bindTexture({})", enum_name(target));
            if target == glow::TEXTURE_2D_ARRAY || target == glow::TEXTURE_3D {
                return self.err(
                    call,
                    &rules::NO_TEXTURE_ARRAYS,
                    format!("{} does not exist in WebGL 1", enum_name(target)),
                );
            }
            return self.err(call, &rules::GATE_TEXTURE_2D_ONLY, texture_target(target));
        }
        match texture {
            Some(t) => {
                self.bound_textures.insert(self.active_unit, t);
            }
            None => {
                self.bound_textures.remove(&self.active_unit);
            }
        }
        self.record(|_| Call::BindTexture {
            target,
            texture: trace::id_of(texture),
        });
        unsafe { self.gl.bind_texture(target, texture) };
        Ok(())
    }

    fn bound_texture(&self, call: &str) -> GateResult<glow::NativeTexture> {
        match self.bound_textures.get(&self.active_unit) {
            Some(t) => Ok(*t),
            None => self.err(
                call,
                &rules::NO_TEXTURE_BOUND,
                format!("no texture bound to unit {}", self.active_unit),
            ),
        }
    }

    /// `texImage2D` with an optional byte upload. `internalformat` must equal `format`.
    #[allow(clippy::too_many_arguments)]
    pub fn tex_image_2d(
        &mut self,
        target: u32,
        level: i32,
        internalformat: u32,
        width: u32,
        height: u32,
        format: u32,
        ty: u32,
        data: Option<&[u8]>,
    ) -> GateResult<()> {
        let call = format!(
            "texImage2D({}, level {level}, {}, {width}x{height}, {}, {})",
            enum_name(target),
            enum_name(internalformat),
            enum_name(format),
            enum_name(ty)
        );
        if target != glow::TEXTURE_2D {
            return self.err(call, &rules::GATE_TEXTURE_2D_ONLY, texture_target(target));
        }
        if internalformat != format {
            return self.err(
                call,
                &rules::UNSIZED_FORMATS,
                format!(
                    "internalformat {} differs from format {}",
                    enum_name(internalformat),
                    enum_name(format)
                ),
            );
        }
        // A level-`level` image is at most MAX_TEXTURE_SIZE >> level on a side (ES 2.0 §3.7.1:
        // the levels of a full texture halve from MAX_TEXTURE_SIZE); the driver refuses more.
        let max = self.tier.max_texture_size;
        let level_max = max.checked_shr(level.max(0) as u32).unwrap_or(0);
        if width > level_max || height > level_max {
            let limit = if level > 0 {
                format!("MAX_TEXTURE_SIZE {max} >> level {level} = {level_max}")
            } else {
                format!("MAX_TEXTURE_SIZE {max}")
            };
            return self.err(
                call,
                &rules::MAX_TEXTURE_SIZE,
                format!("{width}x{height} is larger than {limit}"),
            );
        }
        let is_depth = matches!(format, glow::DEPTH_COMPONENT | glow::DEPTH_STENCIL);
        match (format, ty) {
            (
                glow::RGBA | glow::RGB | glow::ALPHA | glow::LUMINANCE | glow::LUMINANCE_ALPHA,
                glow::UNSIGNED_BYTE,
            ) => {}
            (glow::RGBA, glow::UNSIGNED_SHORT_4_4_4_4 | glow::UNSIGNED_SHORT_5_5_5_1)
            | (glow::RGB, glow::UNSIGNED_SHORT_5_6_5) => {}
            (
                glow::RGBA | glow::RGB | glow::ALPHA | glow::LUMINANCE | glow::LUMINANCE_ALPHA,
                glow::FLOAT,
            ) => self.require(Extension::OES_texture_float, &call, "a FLOAT texture")?,
            (
                glow::RGBA | glow::RGB | glow::ALPHA | glow::LUMINANCE | glow::LUMINANCE_ALPHA,
                HALF_FLOAT_OES,
            ) => self.require(
                Extension::OES_texture_half_float,
                &call,
                "a HALF_FLOAT_OES texture",
            )?,
            (glow::DEPTH_COMPONENT, glow::UNSIGNED_SHORT | glow::UNSIGNED_INT)
            | (glow::DEPTH_STENCIL, UNSIGNED_INT_24_8_WEBGL) => {
                self.require(Extension::WEBGL_depth_texture, &call, "a depth texture")?
            }
            (_, glow::HALF_FLOAT) => {
                return self.err(
                    call,
                    &rules::HALF_FLOAT_OES_ENUM,
                    "type HALF_FLOAT (0x140B); WebGL 1 uses HALF_FLOAT_OES (0x8D61)",
                )
            }
            _ => {
                return self.err(
                    call,
                    &rules::TEX_FORMAT_TYPE,
                    format!(
                        "{} with {} is not a WebGL 1 format/type combination",
                        enum_name(format),
                        enum_name(ty)
                    ),
                )
            }
        }
        if is_depth && (level != 0 || data.is_some()) {
            return self.err(
                call,
                &rules::DEPTH_TEXTURE_UPLOAD,
                if level != 0 {
                    format!("level {level}")
                } else {
                    "data given for a depth texture".to_string()
                },
            );
        }
        if level > 0 && !(width.is_power_of_two() && height.is_power_of_two()) {
            return self.err(
                call,
                &rules::NPOT_NO_MIPMAPS,
                format!("level {level} is {width}x{height}, not a power of two"),
            );
        }
        if let (Some(bytes), Some(texel)) = (data, texel_bytes(format, ty)) {
            // WebGL's default UNPACK_ALIGNMENT is 4.
            let row = (width as usize * texel).div_ceil(4) * 4;
            let need = if height == 0 {
                0
            } else {
                row * (height as usize - 1) + width as usize * texel
            };
            if bytes.len() < need {
                return self.err(
                    call,
                    &rules::UPLOAD_SIZE,
                    format!("data has {} bytes, {need} needed", bytes.len()),
                );
            }
        }
        let texture = self.bound_texture(&call)?;
        // The driver is ES 3: give it the sized format WebGL's unsized one stands for.
        let (driver_internal, driver_format, driver_type) = match (format, ty) {
            (glow::RGBA, glow::FLOAT) => (glow::RGBA32F, glow::RGBA, glow::FLOAT),
            (glow::RGB, glow::FLOAT) => (glow::RGB32F, glow::RGB, glow::FLOAT),
            (glow::RGBA, HALF_FLOAT_OES) => (glow::RGBA16F, glow::RGBA, glow::HALF_FLOAT),
            (glow::RGB, HALF_FLOAT_OES) => (glow::RGB16F, glow::RGB, glow::HALF_FLOAT),
            (glow::DEPTH_COMPONENT, glow::UNSIGNED_SHORT) => (
                glow::DEPTH_COMPONENT16,
                glow::DEPTH_COMPONENT,
                glow::UNSIGNED_SHORT,
            ),
            (glow::DEPTH_COMPONENT, glow::UNSIGNED_INT) => (
                glow::DEPTH_COMPONENT24,
                glow::DEPTH_COMPONENT,
                glow::UNSIGNED_INT,
            ),
            (glow::DEPTH_STENCIL, _) => (
                glow::DEPTH24_STENCIL8,
                glow::DEPTH_STENCIL,
                glow::UNSIGNED_INT_24_8,
            ),
            (f, t) => (f, f, t),
        };
        self.record(|r| Call::TexImage2d {
            target,
            level,
            internalformat,
            width,
            height,
            border: 0,
            format,
            ty,
            pixels: data.map(|d| r.blob(d)),
        });
        unsafe {
            self.gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 4);
            self.gl.tex_image_2d(
                target,
                level,
                driver_internal as i32,
                width as i32,
                height as i32,
                0,
                driver_format,
                driver_type,
                glow::PixelUnpackData::Slice(data),
            )
        };
        let info = self.textures.entry(texture).or_insert(TextureInfo {
            width,
            height,
            format,
            ty,
            has_level0: false,
            // WebGL defaults.
            min_filter: glow::NEAREST_MIPMAP_LINEAR,
            mag_filter: glow::LINEAR,
            wrap_s: glow::REPEAT,
            wrap_t: glow::REPEAT,
        });
        if level == 0 {
            info.width = width;
            info.height = height;
            info.format = format;
            info.ty = ty;
            info.has_level0 = true;
        }
        Ok(())
    }

    pub fn tex_parameter_i(&mut self, target: u32, pname: u32, param: u32) -> GateResult<()> {
        let call = format!(
            "texParameteri({}, 0x{pname:04X}, {})",
            enum_name(target),
            enum_name(param)
        );
        if target != glow::TEXTURE_2D {
            return self.err(call, &rules::GATE_TEXTURE_2D_ONLY, texture_target(target));
        }
        let ok = match pname {
            glow::TEXTURE_MIN_FILTER => matches!(
                param,
                glow::NEAREST
                    | glow::LINEAR
                    | glow::NEAREST_MIPMAP_NEAREST
                    | glow::LINEAR_MIPMAP_NEAREST
                    | glow::NEAREST_MIPMAP_LINEAR
                    | glow::LINEAR_MIPMAP_LINEAR
            ),
            glow::TEXTURE_MAG_FILTER => matches!(param, glow::NEAREST | glow::LINEAR),
            glow::TEXTURE_WRAP_S | glow::TEXTURE_WRAP_T => {
                matches!(
                    param,
                    glow::REPEAT | glow::CLAMP_TO_EDGE | glow::MIRRORED_REPEAT
                )
            }
            _ => {
                return self.err(
                    call,
                    &rules::TEX_PARAMETER,
                    format!("parameter 0x{pname:04X}"),
                )
            }
        };
        if !ok {
            return self.err(
                call,
                &rules::TEX_PARAMETER,
                format!(
                    "{} is not a value of parameter 0x{pname:04X}",
                    enum_name(param)
                ),
            );
        }
        let texture = self.bound_texture(&call)?;
        let info = self.textures.entry(texture).or_insert(TextureInfo {
            width: 0,
            height: 0,
            format: glow::RGBA,
            ty: glow::UNSIGNED_BYTE,
            has_level0: false,
            min_filter: glow::NEAREST_MIPMAP_LINEAR,
            mag_filter: glow::LINEAR,
            wrap_s: glow::REPEAT,
            wrap_t: glow::REPEAT,
        });
        match pname {
            glow::TEXTURE_MIN_FILTER => info.min_filter = param,
            glow::TEXTURE_MAG_FILTER => info.mag_filter = param,
            glow::TEXTURE_WRAP_S => info.wrap_s = param,
            _ => info.wrap_t = param,
        }
        self.record(|_| Call::TexParameteri {
            target,
            pname,
            param,
        });
        unsafe { self.gl.tex_parameter_i32(target, pname, param as i32) };
        Ok(())
    }

    /// Why a texture would sample as black (incomplete) in WebGL 1, if it would: the rule and
    /// what about this texture breaks it.
    fn texture_incomplete_reason(&self, info: &TextureInfo) -> Option<(&'static Rule, String)> {
        if !info.has_level0 {
            return Some((&rules::TEXTURE_COMPLETE, "it has no level 0 image".into()));
        }
        let mip = !matches!(info.min_filter, glow::NEAREST | glow::LINEAR);
        if mip {
            return Some((
                &rules::TEXTURE_COMPLETE,
                "its MIN_FILTER uses mipmaps but portloss never generates them; set NEAREST or LINEAR"
                    .into(),
            ));
        }
        if !info.is_pot()
            && (info.wrap_s != glow::CLAMP_TO_EDGE || info.wrap_t != glow::CLAMP_TO_EDGE)
        {
            return Some((
                &rules::NPOT_NEEDS_CLAMP,
                format!(
                    "it is {}x{} (not a power of two) and wraps with REPEAT/MIRRORED_REPEAT",
                    info.width, info.height
                ),
            ));
        }
        let linear = info.min_filter == glow::LINEAR || info.mag_filter == glow::LINEAR;
        if linear
            && info.ty == glow::FLOAT
            && !self.enabled.contains(&Extension::OES_texture_float_linear)
        {
            return Some((
                &rules::FLOAT_LINEAR_FILTER,
                "it is FLOAT with LINEAR filtering and OES_texture_float_linear is not enabled"
                    .into(),
            ));
        }
        if linear
            && info.ty == HALF_FLOAT_OES
            && !self
                .enabled
                .contains(&Extension::OES_texture_half_float_linear)
        {
            return Some((
                &rules::FLOAT_LINEAR_FILTER,
                "it is HALF_FLOAT_OES with LINEAR filtering and OES_texture_half_float_linear is \
                 not enabled"
                    .into(),
            ));
        }
        None
    }

    // ---- framebuffers ----------------------------------------------------------------------

    pub fn create_framebuffer(&mut self) -> GateResult<glow::NativeFramebuffer> {
        let fb = unsafe { self.gl.create_framebuffer() }
            .or_else(|e| self.err("createFramebuffer()", &rules::DRIVER_ERROR, e))?;
        self.framebuffers.insert(fb, FramebufferInfo::default());
        self.record(|_| Call::CreateFramebuffer { ret: fb.trace_id() });
        Ok(fb)
    }

    pub fn bind_framebuffer(&mut self, fb: Option<glow::NativeFramebuffer>) {
        self.bound_framebuffer = fb;
        self.record(|_| Call::BindFramebuffer {
            target: glow::FRAMEBUFFER,
            framebuffer: trace::id_of(fb),
        });
        unsafe { self.gl.bind_framebuffer(glow::FRAMEBUFFER, fb) };
    }

    fn color_attachment_index(&self, attachment: u32) -> Option<u32> {
        (glow::COLOR_ATTACHMENT0..=glow::COLOR_ATTACHMENT15)
            .contains(&attachment)
            .then(|| attachment - glow::COLOR_ATTACHMENT0)
    }

    pub fn framebuffer_texture_2d(
        &mut self,
        attachment: u32,
        texture: Option<glow::NativeTexture>,
    ) -> GateResult<()> {
        let call = format!("framebufferTexture2D(attachment 0x{attachment:04X})");
        let Some(fb) = self.bound_framebuffer else {
            return self.err(
                call,
                &rules::DEFAULT_FRAMEBUFFER_ATTACHMENTS,
                "no framebuffer object is bound",
            );
        };
        if let Some(i) = self.color_attachment_index(attachment) {
            if i > 0 {
                self.require(
                    Extension::WEBGL_draw_buffers,
                    &call,
                    "COLOR_ATTACHMENT1 and above",
                )?;
                if i >= self.tier.max_draw_buffers {
                    return self.err(
                        call,
                        &rules::MAX_COLOR_ATTACHMENTS,
                        format!(
                            "COLOR_ATTACHMENT{i} >= MAX_COLOR_ATTACHMENTS_WEBGL {}",
                            self.tier.max_draw_buffers
                        ),
                    );
                }
            }
        } else if attachment == glow::DEPTH_ATTACHMENT
            || attachment == glow::DEPTH_STENCIL_ATTACHMENT
        {
            if texture.is_some() {
                self.require(
                    Extension::WEBGL_depth_texture,
                    &call,
                    "a depth texture attachment",
                )?;
            }
        } else {
            return self.err(
                call,
                &rules::ATTACHMENT_POINTS,
                format!("0x{attachment:04X} is not a WebGL 1 attachment point"),
            );
        }
        let info = self
            .framebuffers
            .get_mut(&fb)
            .expect("bound framebuffers are tracked");
        match texture {
            Some(t) => {
                info.textures.insert(attachment, t);
            }
            None => {
                info.textures.remove(&attachment);
            }
        }
        self.record(|_| Call::FramebufferTexture2d {
            target: glow::FRAMEBUFFER,
            attachment,
            textarget: glow::TEXTURE_2D,
            texture: trace::id_of(texture),
            level: 0,
        });
        unsafe {
            self.gl.framebuffer_texture_2d(
                glow::FRAMEBUFFER,
                attachment,
                glow::TEXTURE_2D,
                texture,
                0,
            )
        };
        Ok(())
    }

    pub fn create_renderbuffer(&mut self) -> GateResult<glow::NativeRenderbuffer> {
        let rb = unsafe { self.gl.create_renderbuffer() }
            .or_else(|e| self.err("createRenderbuffer()", &rules::DRIVER_ERROR, e))?;
        self.record(|_| Call::CreateRenderbuffer { ret: rb.trace_id() });
        Ok(rb)
    }

    pub fn bind_renderbuffer(&mut self, rb: Option<glow::NativeRenderbuffer>) {
        self.bound_renderbuffer = rb;
        self.record(|_| Call::BindRenderbuffer {
            target: glow::RENDERBUFFER,
            renderbuffer: trace::id_of(rb),
        });
        unsafe { self.gl.bind_renderbuffer(glow::RENDERBUFFER, rb) };
    }

    pub fn renderbuffer_storage(
        &mut self,
        internalformat: u32,
        width: u32,
        height: u32,
    ) -> GateResult<()> {
        let call = format!("renderbufferStorage(0x{internalformat:04X}, {width}x{height})");
        let allowed = matches!(
            internalformat,
            glow::RGBA4
                | glow::RGB565
                | glow::RGB5_A1
                | glow::DEPTH_COMPONENT16
                | glow::STENCIL_INDEX8
        ) || internalformat == glow::DEPTH_STENCIL;
        if !allowed {
            return self.err(
                call,
                &rules::RENDERBUFFER_FORMATS,
                format!("0x{internalformat:04X} is not a WebGL 1 renderbuffer format"),
            );
        }
        let max = self.tier.max_renderbuffer_size;
        if width > max || height > max {
            return self.err(
                call,
                &rules::MAX_RENDERBUFFER_SIZE,
                format!("{width}x{height} is larger than MAX_RENDERBUFFER_SIZE {max}"),
            );
        }
        let Some(rb) = self.bound_renderbuffer else {
            return self.err(call, &rules::NO_RENDERBUFFER_BOUND, "no renderbuffer bound");
        };
        self.renderbuffers
            .insert(rb, (internalformat, width, height));
        self.record(|_| Call::RenderbufferStorage {
            target: glow::RENDERBUFFER,
            internalformat,
            width,
            height,
        });
        let driver_format = if internalformat == glow::DEPTH_STENCIL {
            glow::DEPTH24_STENCIL8
        } else {
            internalformat
        };
        unsafe {
            self.gl.renderbuffer_storage(
                glow::RENDERBUFFER,
                driver_format,
                width as i32,
                height as i32,
            )
        };
        Ok(())
    }

    pub fn framebuffer_renderbuffer(
        &mut self,
        attachment: u32,
        rb: Option<glow::NativeRenderbuffer>,
    ) -> GateResult<()> {
        let call = format!("framebufferRenderbuffer(attachment 0x{attachment:04X})");
        let Some(fb) = self.bound_framebuffer else {
            return self.err(
                call,
                &rules::DEFAULT_FRAMEBUFFER_ATTACHMENTS,
                "no framebuffer object is bound",
            );
        };
        if !matches!(
            attachment,
            glow::COLOR_ATTACHMENT0
                | glow::DEPTH_ATTACHMENT
                | glow::STENCIL_ATTACHMENT
                | glow::DEPTH_STENCIL_ATTACHMENT
        ) {
            return self.err(
                call,
                &rules::ATTACHMENT_POINTS,
                format!("a renderbuffer cannot attach to 0x{attachment:04X}"),
            );
        }
        let storage = rb.and_then(|r| self.renderbuffers.get(&r).copied());
        let info = self
            .framebuffers
            .get_mut(&fb)
            .expect("bound framebuffers are tracked");
        match storage {
            Some(s) => {
                info.renderbuffers.insert(attachment, s);
            }
            None => {
                info.renderbuffers.remove(&attachment);
            }
        }
        self.record(|_| Call::FramebufferRenderbuffer {
            target: glow::FRAMEBUFFER,
            attachment,
            renderbuffertarget: glow::RENDERBUFFER,
            renderbuffer: trace::id_of(rb),
        });
        unsafe {
            self.gl
                .framebuffer_renderbuffer(glow::FRAMEBUFFER, attachment, glow::RENDERBUFFER, rb)
        };
        Ok(())
    }

    /// WEBGL_draw_buffers' `drawBuffersWEBGL`.
    pub fn draw_buffers_webgl(&mut self, buffers: &[u32]) -> GateResult<()> {
        let call = format!("drawBuffersWEBGL({} buffers)", buffers.len());
        self.require(Extension::WEBGL_draw_buffers, &call, "drawBuffers")?;
        if buffers.len() as u32 > self.tier.max_draw_buffers {
            return self.err(
                call,
                &rules::MAX_DRAW_BUFFERS,
                format!(
                    "{} buffers, more than MAX_DRAW_BUFFERS_WEBGL {}",
                    buffers.len(),
                    self.tier.max_draw_buffers
                ),
            );
        }
        for (i, &b) in buffers.iter().enumerate() {
            if b != glow::NONE && b != glow::COLOR_ATTACHMENT0 + i as u32 {
                return self.err(
                    call,
                    &rules::DRAW_BUFFERS_ORDER,
                    format!("entry {i} is 0x{b:04X}, not NONE or COLOR_ATTACHMENT{i}_WEBGL"),
                );
            }
        }
        self.record(|_| Call::DrawBuffersWebgl {
            buffers: buffers.to_vec(),
        });
        unsafe { self.gl.draw_buffers(buffers) };
        Ok(())
    }

    /// The WebGL renderability rules for the bound framebuffer (WebGL 1.0 §6.6).
    fn check_framebuffer_complete(&self, call: &str) -> GateResult<()> {
        let Some(fb) = self.bound_framebuffer else {
            return Ok(());
        };
        let info = &self.framebuffers[&fb];
        let mut size: Option<(u32, u32)> = None;
        let mut same_size = |w: u32, h: u32| -> bool {
            match size {
                None => {
                    size = Some((w, h));
                    true
                }
                Some(s) => s == (w, h),
            }
        };
        for (&attachment, tex) in &info.textures {
            let Some(t) = self.textures.get(tex) else {
                return self.err(
                    call,
                    &rules::FRAMEBUFFER_COMPLETE,
                    format!(
                        "attachment 0x{attachment:04X} has no image \
                         (FRAMEBUFFER_INCOMPLETE_ATTACHMENT)"
                    ),
                );
            };
            if let Some(i) = self.color_attachment_index(attachment) {
                let renderable = match (t.format, t.ty) {
                    (glow::RGBA, glow::UNSIGNED_BYTE) | (glow::RGB, glow::UNSIGNED_BYTE) => true,
                    (glow::RGBA, glow::FLOAT) => {
                        self.enabled.contains(&Extension::WEBGL_color_buffer_float)
                    }
                    (glow::RGBA | glow::RGB, HALF_FLOAT_OES) => self
                        .enabled
                        .contains(&Extension::EXT_color_buffer_half_float),
                    _ => false,
                };
                if !renderable {
                    let need = match t.ty {
                        glow::FLOAT => " (FLOAT colour attachments need WEBGL_color_buffer_float)",
                        HALF_FLOAT_OES => {
                            " (HALF_FLOAT_OES colour attachments need EXT_color_buffer_half_float)"
                        }
                        _ => "",
                    };
                    return self.err(
                        call,
                        &rules::COLOR_RENDERABLE,
                        format!(
                            "COLOR_ATTACHMENT{i} ({} {}) is not colour-renderable{need}",
                            enum_name(t.format),
                            enum_name(t.ty)
                        ),
                    );
                }
            }
            if !same_size(t.width, t.height) {
                return self.err(
                    call,
                    &rules::FRAMEBUFFER_COMPLETE,
                    "attachments differ in size (FRAMEBUFFER_INCOMPLETE_DIMENSIONS)",
                );
            }
        }
        for &(_, w, h) in info.renderbuffers.values() {
            if !same_size(w, h) {
                return self.err(
                    call,
                    &rules::FRAMEBUFFER_COMPLETE,
                    "attachments differ in size (FRAMEBUFFER_INCOMPLETE_DIMENSIONS)",
                );
            }
        }
        let status = unsafe { self.gl.check_framebuffer_status(glow::FRAMEBUFFER) };
        if status != glow::FRAMEBUFFER_COMPLETE {
            return self.err(
                call,
                &rules::FRAMEBUFFER_COMPLETE,
                format!("the driver reports it incomplete (status 0x{status:04X})"),
            );
        }
        Ok(())
    }

    pub fn check_framebuffer_status(&mut self) -> GateResult<()> {
        self.check_framebuffer_complete("checkFramebufferStatus")?;
        self.record(|_| Call::CheckFramebufferStatus {
            target: glow::FRAMEBUFFER,
            expect: glow::FRAMEBUFFER_COMPLETE,
        });
        Ok(())
    }

    // ---- programs --------------------------------------------------------------------------

    /// Compile and link a program as a page would: both sources through ANGLE (WebGL spec,
    /// ESSL output, the tier's resources and the enabled extensions), the link-time rules, then
    /// the driver. Attribute `i` is bound to `attributes[i]` before linking.
    pub fn create_program(
        &mut self,
        vs: ShaderFile,
        fs: ShaderFile,
        attributes: &[&str],
    ) -> anyhow::Result<glow::NativeProgram> {
        let enabled = self.enabled_extensions();
        let vt = angle::translate(Stage::Vertex, vs.label, vs.source, &self.tier, &enabled)?;
        let ft = angle::translate(Stage::Fragment, fs.label, fs.source, &self.tier, &enabled)?;
        link::check_link(vs.label, vs.source, fs.label, fs.source, &self.tier)?;
        link::check_uniforms(Stage::Vertex, vs.label, &vt.code, &self.tier)?;
        link::check_uniforms(Stage::Fragment, fs.label, &ft.code, &self.tier)?;
        let vcode = self.driver_code(Stage::Vertex, vs.label, &vt.code)?;
        let fcode = self.driver_code(Stage::Fragment, fs.label, &ft.code)?;
        let labels = format!("{} + {}", vs.label, fs.label);
        let gl = &self.gl;
        unsafe {
            let program = gl
                .create_program()
                .map_err(|e| anyhow::anyhow!("{labels}: createProgram: {e}"))?;
            for (label, code, kind) in [
                (vs.label, &vcode, glow::VERTEX_SHADER),
                (fs.label, &fcode, glow::FRAGMENT_SHADER),
            ] {
                let shader = gl
                    .create_shader(kind)
                    .map_err(|e| anyhow::anyhow!("{label}: {e}"))?;
                gl.shader_source(shader, code);
                gl.compile_shader(shader);
                if !gl.get_shader_compile_status(shader) {
                    anyhow::bail!(
                        "{label}: ANGLE accepted it but the driver did not compile the translation:\n{}",
                        gl.get_shader_info_log(shader)
                    );
                }
                gl.attach_shader(program, shader);
                gl.delete_shader(shader);
            }
            for (i, name) in attributes.iter().enumerate() {
                // ANGLE renames user attributes; bind the name it chose.
                let mapped = angle_mapped_name(&vt.code, name);
                gl.bind_attrib_location(program, i as u32, &mapped);
            }
            gl.link_program(program);
            if !gl.get_program_link_status(program) {
                anyhow::bail!(
                    "{labels}: link failed in the driver:\n{}",
                    gl.get_program_info_log(program)
                );
            }
            let mut info = ProgramInfo {
                labels,
                ..Default::default()
            };
            info.uniform_names.extend(vt.uniform_names);
            info.uniform_names.extend(ft.uniform_names);
            let count = gl.get_active_uniforms(program);
            for index in 0..count {
                let Some(u) = gl.get_active_uniform(program, index) else {
                    continue;
                };
                if u.utype == glow::SAMPLER_2D || u.utype == glow::SAMPLER_CUBE {
                    for element in 0..u.size.max(1) {
                        let base = u.name.trim_end_matches("[0]");
                        let name = if u.size > 1 {
                            format!("{base}[{element}]")
                        } else {
                            base.to_string()
                        };
                        if let Some(loc) = gl.get_uniform_location(program, &name) {
                            info.samplers.push((loc, name, 0));
                        }
                    }
                }
            }
            self.record_program(program, vs, fs, attributes);
            self.programs.insert(program, info);
            Ok(program)
        }
    }

    /// Record a linked `program` as the calls a page makes for it: createShader, shaderSource
    /// (the page's source, before ANGLE), compileShader for each stage, createProgram,
    /// attachShader, bindAttribLocation (`attributes[i]` at i, the page's names), linkProgram,
    /// deleteShader.
    fn record_program(
        &mut self,
        program: glow::NativeProgram,
        vs: ShaderFile,
        fs: ShaderFile,
        attributes: &[&str],
    ) {
        let Some(r) = self.recorder.as_deref_mut().filter(|r| r.is_on()) else {
            return;
        };
        let program = program.trace_id();
        let mut shaders = Vec::new();
        for (file, ty) in [(vs, glow::VERTEX_SHADER), (fs, glow::FRAGMENT_SHADER)] {
            let shader = r.new_shader_id();
            r.push(Call::CreateShader { ty, ret: shader });
            let source = r.shader_source(shader, ty == glow::FRAGMENT_SHADER, file.source);
            r.push(Call::ShaderSource {
                shader,
                label: file.label.into(),
                source,
            });
            r.push(Call::CompileShader { shader });
            shaders.push(shader);
        }
        r.push(Call::CreateProgram { ret: program });
        for &shader in &shaders {
            r.push(Call::AttachShader { program, shader });
        }
        for (i, name) in attributes.iter().enumerate() {
            r.push(Call::BindAttribLocation {
                program,
                index: i as u32,
                name: name.to_string(),
            });
        }
        r.push(Call::LinkProgram { program });
        for shader in shaders {
            r.push(Call::DeleteShader { shader });
        }
    }

    pub fn use_program(&mut self, program: Option<glow::NativeProgram>) {
        self.current_program = program;
        self.record(|_| Call::UseProgram {
            program: trace::id_of(program),
        });
        unsafe { self.gl.use_program(program) };
    }

    /// `getUniformLocation` with the page's name (ANGLE's renaming is undone here).
    pub fn get_uniform_location(
        &mut self,
        program: glow::NativeProgram,
        name: &str,
    ) -> Option<glow::NativeUniformLocation> {
        let info = self.programs.get(&program)?;
        let (base, suffix) = match name.find('[') {
            Some(i) => (&name[..i], &name[i..]),
            None => (name, ""),
        };
        let mapped_base = info
            .uniform_names
            .get(base)
            .map(String::as_str)
            .unwrap_or(base);
        let mapped = format!("{mapped_base}{suffix}");
        let location = unsafe { self.gl.get_uniform_location(program, &mapped) };
        if let Some(loc) = &location {
            let id = program.trace_id();
            self.record(|r| Call::GetUniformLocation {
                program: id,
                name: name.into(),
                ret: r.location_id(id, loc.0),
            });
        }
        location
    }

    /// The trace id of `loc` in the current program.
    fn location_id(&mut self, loc: Option<&glow::NativeUniformLocation>) -> Option<u32> {
        let program = self.current_program?.trace_id();
        let r = self.recorder.as_deref_mut()?;
        loc.map(|l| r.location_id(program, l.0))
    }

    fn current(&self, call: &str) -> GateResult<glow::NativeProgram> {
        match self.current_program {
            Some(p) => Ok(p),
            None => self.err(call, &rules::NO_CURRENT_PROGRAM, "no program in use"),
        }
    }

    pub fn uniform_1_i(
        &mut self,
        loc: Option<&glow::NativeUniformLocation>,
        v: i32,
    ) -> GateResult<()> {
        let program = self.current("uniform1i")?;
        if let Some(loc) = loc {
            let max = self.tier.max_combined_texture_image_units as i32;
            let info = self
                .programs
                .get_mut(&program)
                .expect("programs are tracked");
            if let Some(s) = info.samplers.iter_mut().find(|s| &s.0 == loc) {
                if !(0..max).contains(&v) {
                    let name = s.1.clone();
                    return self.err(
                        format!("uniform1i({name}, {v})"),
                        &rules::TEXTURE_UNIT_RANGE,
                        format!(
                            "sampler unit {v} outside 0..MAX_COMBINED_TEXTURE_IMAGE_UNITS {max}"
                        ),
                    );
                }
                s.2 = v as u32;
            }
        }
        let location = self.location_id(loc);
        self.record(|_| Call::Uniform1i { location, value: v });
        unsafe { self.gl.uniform_1_i32(loc, v) };
        Ok(())
    }

    pub fn uniform_1_f(&mut self, loc: Option<&glow::NativeUniformLocation>, v: f32) {
        let location = self.location_id(loc);
        self.record(|_| Call::Uniform1f {
            location,
            value: v as f64,
        });
        unsafe { self.gl.uniform_1_f32(loc, v) };
    }

    pub fn uniform_2_f(&mut self, loc: Option<&glow::NativeUniformLocation>, v: [f32; 2]) {
        let location = self.location_id(loc);
        self.record(|_| Call::Uniform2f {
            location,
            value: v.map(f64::from),
        });
        unsafe { self.gl.uniform_2_f32(loc, v[0], v[1]) };
    }

    pub fn uniform_3_f(&mut self, loc: Option<&glow::NativeUniformLocation>, v: [f32; 3]) {
        let location = self.location_id(loc);
        self.record(|_| Call::Uniform3f {
            location,
            value: v.map(f64::from),
        });
        unsafe { self.gl.uniform_3_f32(loc, v[0], v[1], v[2]) };
    }

    pub fn uniform_4_f(&mut self, loc: Option<&glow::NativeUniformLocation>, v: [f32; 4]) {
        let location = self.location_id(loc);
        self.record(|_| Call::Uniform4f {
            location,
            value: v.map(f64::from),
        });
        unsafe { self.gl.uniform_4_f32(loc, v[0], v[1], v[2], v[3]) };
    }

    pub fn uniform_3_fv(&mut self, loc: Option<&glow::NativeUniformLocation>, v: &[f32]) {
        let location = self.location_id(loc);
        self.record(|_| Call::Uniform3fv {
            location,
            value: trace::exact(v),
        });
        unsafe { self.gl.uniform_3_f32_slice(loc, v) };
    }

    /// `uniformMatrix4fv`; WebGL 1 requires `transpose = false`, so the gate takes none.
    pub fn uniform_matrix_4_fv(
        &mut self,
        loc: Option<&glow::NativeUniformLocation>,
        m: &[f32; 16],
    ) {
        let location = self.location_id(loc);
        self.record(|_| Call::UniformMatrix4fv {
            location,
            transpose: false,
            value: trace::exact(m),
        });
        unsafe { self.gl.uniform_matrix_4_f32_slice(loc, false, m) };
    }

    pub fn uniform_matrix_3_fv(&mut self, loc: Option<&glow::NativeUniformLocation>, m: &[f32; 9]) {
        let location = self.location_id(loc);
        self.record(|_| Call::UniformMatrix3fv {
            location,
            transpose: false,
            value: trace::exact(m),
        });
        unsafe { self.gl.uniform_matrix_3_f32_slice(loc, false, m) };
    }

    // ---- drawing ---------------------------------------------------------------------------

    fn check_draw(&self, call: &str) -> GateResult<()> {
        let program = self.current(call)?;
        self.check_framebuffer_complete(call)?;
        let info = &self.programs[&program];
        let call = format!("{call} with program {}", info.labels);
        let call = call.as_str();
        for (_, name, unit) in &info.samplers {
            let Some(tex) = self.bound_textures.get(unit) else {
                return self.err(
                    call,
                    &rules::SAMPLER_UNIT_EMPTY,
                    format!("sampler {name} reads unit {unit}, which has no texture"),
                );
            };
            if let Some((rule, reason)) = self
                .textures
                .get(tex)
                .and_then(|t| self.texture_incomplete_reason(t))
            {
                return self.err(
                    call,
                    rule,
                    format!("the texture on unit {unit} (sampler {name}): {reason}"),
                );
            }
        }
        Ok(())
    }

    fn check_mode(&self, call: &str, mode: u32) -> GateResult<()> {
        match mode {
            glow::POINTS
            | glow::LINE_STRIP
            | glow::LINE_LOOP
            | glow::LINES
            | glow::TRIANGLE_STRIP
            | glow::TRIANGLE_FAN
            | glow::TRIANGLES => Ok(()),
            _ => self.err(
                call,
                &rules::PRIMITIVE_MODES,
                format!("mode 0x{mode:X} is not a WebGL 1 primitive mode"),
            ),
        }
    }

    pub fn draw_arrays(&mut self, mode: u32, first: i32, count: i32) -> GateResult<()> {
        let call = format!("drawArrays(0x{mode:X}, {first}, {count})");
        self.check_mode(&call, mode)?;
        self.check_draw(&call)?;
        self.draw_call_count += 1;
        self.record_draw(Call::DrawArrays { mode, first, count });
        unsafe { self.gl.draw_arrays(mode, first, count) };
        Ok(())
    }

    pub fn draw_elements(&mut self, mode: u32, count: i32, ty: u32, offset: i32) -> GateResult<()> {
        let call = format!(
            "drawElements(0x{mode:X}, {count}, {}, {offset})",
            enum_name(ty)
        );
        self.check_mode(&call, mode)?;
        let bytes = match ty {
            glow::UNSIGNED_BYTE => 1,
            glow::UNSIGNED_SHORT => 2,
            glow::UNSIGNED_INT => {
                self.require(
                    Extension::OES_element_index_uint,
                    &call,
                    "UNSIGNED_INT indices",
                )?;
                4
            }
            _ => {
                return self.err(
                    call,
                    &rules::INDEX_TYPES,
                    format!("index type {}", enum_name(ty)),
                )
            }
        };
        let Some(buffer) = self.element_buffer else {
            return self.err(
                call,
                &rules::NO_CLIENT_ARRAYS,
                "no buffer bound to ELEMENT_ARRAY_BUFFER",
            );
        };
        if offset < 0 || offset % bytes != 0 {
            return self.err(
                call,
                &rules::OFFSET_ALIGNMENT,
                format!("offset {offset} is not a multiple of the index size {bytes}"),
            );
        }
        let size = self.buffer_sizes.get(&buffer).copied().unwrap_or(0);
        let end = offset as usize + count.max(0) as usize * bytes as usize;
        if end > size {
            return self.err(
                call,
                &rules::INDEX_BUFFER_BOUNDS,
                format!("reads to byte {end}, past the end of the {size}-byte index buffer"),
            );
        }
        self.check_draw(&call)?;
        self.draw_call_count += 1;
        self.record_draw(Call::DrawElements {
            mode,
            count,
            ty,
            offset,
        });
        unsafe { self.gl.draw_elements(mode, count, ty, offset) };
        Ok(())
    }

    /// ANGLE_instanced_arrays' `drawArraysInstancedANGLE`.
    pub fn draw_arrays_instanced_angle(
        &mut self,
        mode: u32,
        first: i32,
        count: i32,
        instances: i32,
    ) -> GateResult<()> {
        let call = format!("drawArraysInstancedANGLE({count} x {instances})");
        self.require(
            Extension::ANGLE_instanced_arrays,
            &call,
            "instanced drawing",
        )?;
        self.check_mode(&call, mode)?;
        self.check_draw(&call)?;
        self.draw_call_count += 1;
        self.record_draw(Call::DrawArraysInstancedAngle {
            mode,
            first,
            count,
            primcount: instances,
        });
        unsafe { self.gl.draw_arrays_instanced(mode, first, count, instances) };
        Ok(())
    }

    // ---- read-back -------------------------------------------------------------------------

    /// `readPixels(RGBA, UNSIGNED_BYTE)` of the bound framebuffer.
    pub fn read_pixels_rgba8(&mut self, x: i32, y: i32, w: u32, h: u32) -> GateResult<Vec<u8>> {
        self.check_framebuffer_complete("readPixels")?;
        self.record(|_| Call::ReadPixels {
            x,
            y,
            width: w,
            height: h,
            format: glow::RGBA,
            ty: glow::UNSIGNED_BYTE,
        });
        let mut out = vec![0u8; w as usize * h as usize * 4];
        unsafe {
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 4);
            self.gl.read_pixels(
                x,
                y,
                w as i32,
                h as i32,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelPackData::Slice(Some(&mut out)),
            )
        };
        Ok(out)
    }

    /// `readPixels(RGBA, FLOAT)`: only from a float framebuffer with WEBGL_color_buffer_float.
    pub fn read_pixels_rgba_f32(&mut self, x: i32, y: i32, w: u32, h: u32) -> GateResult<Vec<f32>> {
        let call = "readPixels(RGBA, FLOAT)";
        self.require(Extension::WEBGL_color_buffer_float, call, "reading floats")?;
        self.check_framebuffer_complete(call)?;
        self.record(|_| Call::ReadPixels {
            x,
            y,
            width: w,
            height: h,
            format: glow::RGBA,
            ty: glow::FLOAT,
        });
        let mut out = vec![0f32; w as usize * h as usize * 4];
        unsafe {
            self.gl.read_pixels(
                x,
                y,
                w as i32,
                h as i32,
                glow::RGBA,
                glow::FLOAT,
                glow::PixelPackData::Slice(Some(bytemuck_f32(&mut out))),
            )
        };
        Ok(out)
    }
}

/// The name ANGLE gave a user variable in its output: `_u` + name for WebGL output, or the name
/// itself if ANGLE kept it.
fn angle_mapped_name(translated: &str, name: &str) -> String {
    let prefixed = format!("_u{name}");
    let has_token = |t: &str| {
        translated
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .any(|tok| tok == t)
    };
    if has_token(&prefixed) {
        prefixed
    } else {
        name.to_string()
    }
}

pub(crate) fn bytemuck_f32(v: &mut [f32]) -> &mut [u8] {
    // SAFETY: f32 has no invalid bit patterns and u8 has alignment 1.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr() as *mut u8, std::mem::size_of_val(v)) }
}
