//! Ambient occlusion: the parameters every AO pass, both profiles and the ray-traced ground
//! truth share, and the one definition of the quantity they all estimate.
//!
//! The quantity is ambient *obscurance* with a distance falloff (Zhukov et al. 1998; the form
//! HBAO uses, Bavoil & Sainz 2008):
//!
//! ```text
//! occlusion(p, n) = (1/π) ∫_hemisphere(n) W(d(ω)) cosθ dω,   W(d) = max(0, 1 − d²/R²)
//! ```
//!
//! where `d(ω)` is the distance to the first surface hit along ω from `p` (no hit: W = 0) and `R`
//! is [`AoParams::radius`] in world units. The image every method writes is
//! [`AoParams::shade`]`(occlusion) = clamp(1 − intensity·occlusion, 0, 1)`: 1 is unoccluded.

pub mod blur;
pub mod composite;
pub mod footprint;
pub mod hbao;
pub mod hbao_plus;
pub mod linearize;
pub mod ssao;
pub mod tables;

use crate::faults::{ThesisFault, ThesisFaults};
use crate::measure::image_diff::Image;
use crate::measure::timing::PassTimer;
use crate::passes::geometry::{GBufferLayout, GeometryPass};
use crate::passes::port::{Capability, Cause, Fallback, PortChange};
use crate::passes::{FrameParams, PassId, PassRecord};
use crate::profile::ProfileKind;
use crate::render::{
    ColorFormat, DataTexels, Gpu, Program, Target, Uniform, FULLSCREEN_ATTRIBUTES,
};
use crate::scene::AoMethod;
use crate::webgl1::rules;
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};

/// Parameters of the AO passes. Defaults follow nvpro-samples `gl_ssao` (radius 2, angle bias
/// 0.1, intensity 1.5, blur sharpness 40) and the thesis (16 SSAO samples, 8 directions × 4
/// steps); SSAO's depth bias is in pixels (1 px: measured on `hall`, docs/results.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AoParams {
    /// World-space radius R of the falloff.
    pub radius: f32,
    /// HBAO and HBAO+ angle bias: the sine of the elevation a sample must exceed.
    pub bias: f32,
    /// SSAO depth bias in pixels of the footprint at the sample's depth (a sample is occluded
    /// when the depth buffer is in front of it by more than this many pixels' width).
    pub ssao_bias_px: f32,
    /// Multiplier of the occlusion in [`AoParams::shade`].
    pub intensity: f32,
    /// Cross-bilateral blur sharpness (depth weight).
    pub blur_sharpness: f32,
    /// Blur radius in pixels (each of the two passes).
    pub blur_radius: u32,
    /// SSAO hemisphere kernel size.
    pub ssao_samples: u32,
    /// HBAO / HBAO+ directions and steps per direction.
    pub hbao_directions: u32,
    pub hbao_steps: u32,
    /// Seed of every random table (SSAO kernel and noise, HBAO jitter): runs repeat bit for bit.
    pub seed: u64,
}

impl Default for AoParams {
    fn default() -> Self {
        AoParams {
            radius: 2.0,
            bias: 0.1,
            ssao_bias_px: 1.0,
            intensity: 1.5,
            blur_sharpness: 40.0,
            blur_radius: 4,
            ssao_samples: 16,
            hbao_directions: 8,
            hbao_steps: 4,
            seed: 0x5eed_a0a0,
        }
    }
}

impl AoParams {
    /// The falloff W(d) = max(0, 1 − d²/R²).
    pub fn falloff(&self, distance: f32) -> f32 {
        (1.0 - distance * distance / (self.radius * self.radius)).max(0.0)
    }

    /// The AO value written to the image from an occlusion estimate in [0, 1].
    pub fn shade(&self, occlusion: f32) -> f32 {
        (1.0 - self.intensity * occlusion).clamp(0.0, 1.0)
    }
}

pub use crate::measure::rng::SplitMix64;

impl AoParams {
    /// Refuse parameters the passes cannot honour, with the reason (never clamped silently).
    /// Loop bounds are compile-time constants in both dialects, so they are bounded here.
    pub fn validate(&self) -> Result<()> {
        let finite_nonneg = |name: &str, v: f32| -> Result<()> {
            if !(v.is_finite() && v >= 0.0) {
                bail!("AO parameter {name} = {v}: must be finite and >= 0");
            }
            Ok(())
        };
        finite_nonneg("radius", self.radius)?;
        finite_nonneg("intensity", self.intensity)?;
        finite_nonneg("blur_sharpness", self.blur_sharpness)?;
        finite_nonneg("ssao_bias_px", self.ssao_bias_px)?;
        if !(self.bias.is_finite() && (0.0..1.0).contains(&self.bias)) {
            bail!(
                "AO parameter bias = {}: must be in [0, 1) (the sine of an elevation angle \
                 below 90°)",
                self.bias
            );
        }
        for (name, v, max) in [
            ("ssao_samples", self.ssao_samples, 256),
            ("hbao_directions", self.hbao_directions, 64),
            ("hbao_steps", self.hbao_steps, 64),
        ] {
            if !(1..=max).contains(&v) {
                bail!("AO parameter {name} = {v}: must be 1 to {max} (a constant loop bound)");
            }
        }
        if self.blur_radius > 32 {
            bail!(
                "AO parameter blur_radius = {}: must be 0 to 32 (a constant loop bound)",
                self.blur_radius
            );
        }
        Ok(())
    }
}

/// How linear depth is stored for the AO passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum DepthStorage {
    /// gl4: one 32-bit float channel.
    R32F,
    /// webgl1 with float colour buffers: .x of an RGBA float texel.
    RgbaF32,
    /// webgl1 without: linear depth / far packed into RGBA8 (the geometry pass's packing).
    Rgba8Packed,
}

/// What the AO passes use on one profile: formats of depth and AO, how the G-buffer holds
/// normals, whether data tables can be float textures, whether fragments get highp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Storage {
    pub profile: ProfileKind,
    pub depth: DepthStorage,
    /// Format of every AO target (raw AO, HBAO+ slices, blur): R32F on gl4, RGBA float or RGBA8.
    pub ao: ColorFormat,
    /// G-buffer normals as n·0.5+0.5 in RGBA8 (the geometry pass's fallback).
    pub normals_packed: bool,
    /// Tables (kernel, noise, jitter) as float textures; else RGBA8, two bytes a value.
    pub data_float: bool,
    pub highp: bool,
    /// HBAO+'s slices in one texture array (gl4); else 16 separate textures.
    pub texture_arrays: bool,
    /// Texels read with texelFetch; else texture2D at texel centres (NEAREST).
    pub texel_fetch: bool,
    /// Loop bounds must be constants: the `#define`s of each pass are its loop bounds.
    pub constant_loops: bool,
    /// The shaders take the storage variants as defines ([`Gpu::shader_variants`]).
    pub variants: bool,
    /// How a pass's output reaches its target ([`Gpu::output_precision`]).
    pub output_precision: &'static str,
    /// The thesis faults the passes reproduce (none by default; [`crate::faults`]).
    pub faults: ThesisFaults,
}

impl Storage {
    /// The storage the profile allows: decided from the same capability queries the geometry
    /// pass uses ([`Gpu::float_targets`]).
    pub fn for_gpu(gpu: &dyn Gpu) -> Storage {
        // webgl2 without EXT_color_buffer_float refuses the R32F targets (its rule); webgpu's
        // r32float is colour-renderable in its core.
        let (depth, ao, normals_packed) = if gpu.one_channel_float_targets() {
            (DepthStorage::R32F, ColorFormat::R32F, false)
        } else if gpu.float_targets() {
            (DepthStorage::RgbaF32, ColorFormat::RgbaF32, false)
        } else {
            (DepthStorage::Rgba8Packed, ColorFormat::Rgba8, true)
        };
        Storage {
            profile: gpu.profile(),
            depth,
            ao,
            normals_packed,
            data_float: gpu.float_textures(),
            highp: gpu.fragment_highp(),
            texture_arrays: gpu.texture_arrays(),
            texel_fetch: gpu.has_texel_fetch(),
            constant_loops: gpu.loop_bounds_need_defines(),
            variants: gpu.shader_variants(),
            output_precision: gpu.output_precision(),
            faults: gpu.thesis_faults(),
        }
    }

    /// Texture reads without texelFetch.
    pub fn texel_reads(&self) -> Option<Fallback> {
        (!self.texel_fetch).then(|| {
            Fallback::new(
                PortChange::TexelFetchToTexture2D,
                Cause::api(Capability::TexelFetch, rules::NO_TEXEL_FETCH.id),
                "texture2D at texel centres (NEAREST) instead of texelFetch",
            )
        })
    }

    /// Loop bounds as constants where the profile needs them: `bounds` says which
    /// (`"SAMPLES = 16"`).
    pub fn loop_bounds(&self, bounds: &str) -> Option<Fallback> {
        self.constant_loops.then(|| {
            Fallback::new(
                PortChange::LoopBoundsToDefines,
                Cause::api(Capability::DynamicLoopBounds, rules::LOOP_FORM.id),
                format!("constant loop bounds ({bounds} as #defines)"),
            )
        })
    }

    /// The AO targets' format where it is not gl4's R32F.
    pub fn ao_targets(&self) -> Option<Fallback> {
        let detail = format!("AO targets {}", self.ao_description());
        match self.ao {
            ColorFormat::R32F => None,
            ColorFormat::RgbaF32 => Some(Fallback::new(
                PortChange::R32fToRgbaFloat,
                Cause::api(
                    Capability::OneChannelFloatTargets,
                    rules::COLOR_RENDERABLE.id,
                ),
                detail,
            )),
            ColorFormat::Rgba8 => Some(Fallback::new(
                PortChange::FloatTargetsToRgba8Packing,
                Cause::tier(Capability::FloatColourTargets),
                detail,
            )),
        }
    }

    /// The data tables (`what`: "kernel and noise") where they cannot be float textures.
    pub fn tables(&self, what: &str) -> Option<Fallback> {
        (!self.data_float).then(|| {
            Fallback::new(
                PortChange::FloatTablesToRgba8,
                Cause::tier(Capability::FloatTextures),
                format!("{what} in {}", self.tables_description()),
            )
        })
    }

    /// Whether the passes reproduce `fault` here (LINEAR filtering applies to packed depth
    /// only: float depth has no bytes to blend).
    pub fn reproduces(&self, fault: ThesisFault) -> bool {
        self.faults.contains(fault)
            && (fault != ThesisFault::LinearPackedDepth || self.depth == DepthStorage::Rgba8Packed)
    }

    pub fn depth_format(&self) -> ColorFormat {
        match self.depth {
            DepthStorage::R32F => ColorFormat::R32F,
            DepthStorage::RgbaF32 => ColorFormat::RgbaF32,
            DepthStorage::Rgba8Packed => ColorFormat::Rgba8,
        }
    }

    /// The shader variants this storage selects, given to both dialects (gl4's storage is all
    /// float: 0, 0, 0).
    pub fn defines(&self) -> Vec<(&'static str, String)> {
        // The WGSL passes have one storage (float everywhere) and no thesis faults: no variants
        // to select (a pipeline constant the module does not declare is an error in WebGPU).
        if !self.variants {
            return Vec::new();
        }
        let flag = |b: bool| if b { "1" } else { "0" }.to_string();
        let mut defines = vec![
            (
                "PACKED_DEPTH",
                flag(self.depth == DepthStorage::Rgba8Packed),
            ),
            ("PACKED_NORMALS", flag(self.normals_packed)),
            ("DATA_RGBA8", flag(!self.data_float)),
        ];
        // The thesis faults' variants, present only when reproduced: the correct passes' sources
        // carry no trace of them.
        for (fault, define) in [
            (ThesisFault::DoubledPasses, "THESIS_AO_SQUARED"),
            (ThesisFault::FloorForRound, "THESIS_FLOOR_FOR_ROUND"),
            (
                ThesisFault::ReinterleaveOffByTwo,
                "THESIS_REINTERLEAVE_OFF_BY_TWO",
            ),
            (ThesisFault::LinearPackedDepth, "THESIS_LINEAR_PACKED_DEPTH"),
        ] {
            if self.reproduces(fault) {
                defines.push((define, "1".to_string()));
            }
        }
        defines
    }

    /// The AO parameters the passes use: `params`, with the thesis' radius faults applied
    /// (4× the radius, and negative after the flipped view ray).
    pub fn pass_params(&self, params: &AoParams) -> AoParams {
        let mut p = *params;
        if self.reproduces(ThesisFault::RadiusX4) {
            p.radius *= 4.0;
        }
        if self.reproduces(ThesisFault::FlippedViewRay) {
            p.radius = -p.radius;
        }
        p
    }

    pub fn depth_description(&self) -> String {
        match self.depth {
            DepthStorage::R32F => "R32F linear view depth (texelFetch)".into(),
            DepthStorage::RgbaF32 => {
                "RGBA float texture, linear view depth in .x (texture2D at texel centres, NEAREST)"
                    .into()
            }
            DepthStorage::Rgba8Packed => format!(
                "RGBA8, linear view depth / far packed into 4 bytes: 32 bits stored; decoded \
                 {}",
                self.packed_precision()
            ),
        }
    }

    fn packed_precision(&self) -> &'static str {
        if self.highp {
            "in highp: about 24 bits, a step of far / 2^24 (1.2e-4 at far 2000)"
        } else {
            "in mediump (this tier has no fragment highp): the spec guarantees only a 10-bit \
             mantissa, about far / 2^11 (1 unit at far 2000) where mediump is fp16, as the \
             tier's model computes it (binary16 rounding on min and mobile; fp32 under \
             --precision fp32)"
        }
    }

    pub fn ao_description(&self) -> &'static str {
        match self.ao {
            ColorFormat::R32F => "R32F",
            ColorFormat::RgbaF32 => "RGBA float, AO in .x",
            ColorFormat::Rgba8 => "RGBA8, AO in .x quantized to 8 bits (steps of 1/255)",
        }
    }

    pub fn tables_description(&self) -> &'static str {
        if self.data_float {
            "float textures"
        } else if self.highp {
            "RGBA8 textures, two bytes a value (no OES_texture_float): the same 16-bit values"
        } else {
            "RGBA8 textures, two bytes a value (no OES_texture_float): the same 16-bit values, \
             decoded in mediump (about 11 bits survive where the tier's mediump is fp16)"
        }
    }

    /// The parts of a record every AO pass shares.
    pub fn json(&self) -> serde_json::Value {
        let mut record = serde_json::json!({
            "profile": self.profile.name(),
            "depth": self.depth_description(),
            "ao_format": self.ao_description(),
            "normals": if self.normals_packed {
                "G-buffer RGBA8, n * 0.5 + 0.5 (8 bits a component)"
            } else {
                "G-buffer float, view-space unit normal"
            },
            "tables": self.tables_description(),
            "fragment_precision": if self.highp { "highp" } else { "mediump" },
            "output_precision": self.output_precision,
        });
        let reproduced: Vec<&str> = self
            .faults
            .iter()
            .filter(|&f| self.reproduces(f))
            .map(ThesisFault::name)
            .collect();
        if !reproduced.is_empty() {
            record["thesis_faults"] = serde_json::json!(reproduced);
        }
        record
    }
}

/// Per-frame view constants every AO shader gets.
#[derive(Debug, Clone, Copy)]
pub struct ViewUniforms {
    /// (w, h, 1/w, 1/h).
    pub size: [f32; 4],
    /// View position from a pixel: `xy = (uv * info.xy + info.zw) * depth`, `z = -depth`, with
    /// `uv = (pixel + 0.5) / size` (any perspective projection with w = -z).
    pub proj_info: [f32; 4],
    /// The AO radius R in pixels at view depth 1: `R · h · P[1][1] / 2`.
    pub radius_to_screen: f32,
    pub far: f32,
}

/// `(w, h, 1/w, 1/h)` of a `width`×`height` image: the `uSize` / `uQuarterSize` layout.
pub(crate) fn size_vec4(width: u32, height: u32) -> [f32; 4] {
    let (w, h) = (width as f32, height as f32);
    [w, h, 1.0 / w, 1.0 / h]
}

impl ViewUniforms {
    pub fn new(frame: &FrameParams, params: &AoParams) -> ViewUniforms {
        let p = frame.projection;
        let (p00, p11, p20, p21) = (p.x_axis.x, p.y_axis.y, p.z_axis.x, p.z_axis.y);
        let h = frame.height as f32;
        ViewUniforms {
            size: size_vec4(frame.width, frame.height),
            proj_info: [2.0 / p00, 2.0 / p11, (p20 - 1.0) / p00, (p21 - 1.0) / p11],
            radius_to_screen: params.radius * h * p11 * 0.5,
            far: frame.far,
        }
    }
}

/// Set several uniforms of `program`; every name must be active.
pub(crate) fn set_uniforms(
    gpu: &mut dyn Gpu,
    program: &Program,
    values: &[(&str, Uniform)],
) -> Result<()> {
    for (name, v) in values {
        gpu.set_uniform(program, name, *v)?;
    }
    Ok(())
}

/// The fullscreen program of `fragment` with this storage's shader variants plus `extra`
/// defines (loop bounds). Every AO pass builds its program this way, so the variant defines
/// cannot drift between passes.
pub(crate) fn fullscreen_program(
    gpu: &mut dyn Gpu,
    storage: &Storage,
    fragment: &str,
    extra: &[(&'static str, String)],
) -> Result<Program> {
    let mut defines = storage.defines();
    defines.extend_from_slice(extra);
    gpu.program_with_defines(
        "fullscreen.vert",
        fragment,
        &FULLSCREEN_ATTRIBUTES,
        &defines,
    )
}

/// One fullscreen draw of `program` into `target`: texture `samplers[i].1` on unit i, its
/// sampler uniform `samplers[i].0` set to i, then `uniforms`. The single-draw AO passes
/// (linearize, SSAO, HBAO, each blur direction, composite) all bind and draw in this order.
pub(crate) fn draw_fullscreen_pass(
    gpu: &mut dyn Gpu,
    target: &Target,
    program: &Program,
    samplers: &[(&str, glow::NativeTexture)],
    uniforms: &[(&str, Uniform)],
) -> Result<()> {
    gpu.bind_target(target)?;
    gpu.use_program(program);
    for (unit, (_, texture)) in samplers.iter().enumerate() {
        gpu.bind_texture(unit as u32, *texture)?;
    }
    for (unit, (name, _)) in samplers.iter().enumerate() {
        gpu.set_uniform(program, name, Uniform::Int(unit as i32))?;
    }
    set_uniforms(gpu, program, uniforms)?;
    gpu.draw_fullscreen()
}

/// `uSize` of `target`: (w, h, 1/w, 1/h).
pub(crate) fn target_size(target: &Target) -> (&'static str, Uniform) {
    (
        "uSize",
        Uniform::Vec4(size_vec4(target.width, target.height)),
    )
}

/// One of the random tables (SSAO kernel or noise, HBAO jitter) as a float texture where the
/// profile samples float textures, else as RGBA8, two bytes a value: both passes choose alike.
pub(crate) fn table_texture(
    gpu: &mut dyn Gpu,
    storage: &Storage,
    tables: &tables::AoTables,
    float: fn(&tables::AoTables) -> (u32, u32, Vec<f32>),
    rgba8: fn(&tables::AoTables) -> (u32, u32, Vec<u8>),
) -> Result<glow::NativeTexture> {
    if storage.data_float {
        let (w, h, v) = float(tables);
        gpu.create_data_texture(w, h, DataTexels::RgbaF32(&v))
    } else {
        let (w, h, v) = rgba8(tables);
        gpu.create_data_texture(w, h, DataTexels::Rgba8(&v))
    }
}

/// Read an AO target's first channel, rows top-down.
pub(crate) fn read_channel(
    gpu: &mut dyn Gpu,
    target: &Target,
    format: ColorFormat,
) -> Result<Vec<f32>> {
    let (w, h) = (target.width as usize, target.height as usize);
    let bottom_up: Vec<f32> = match format {
        ColorFormat::Rgba8 => gpu
            .read_rgba8(target)?
            .chunks_exact(4)
            .map(|p| p[0] as f32 / 255.0)
            .collect(),
        ColorFormat::RgbaF32 | ColorFormat::R32F => gpu
            .read_rgba_f32(target)?
            .chunks_exact(4)
            .map(|p| p[0])
            .collect(),
    };
    let mut out = Vec::with_capacity(w * h);
    for y in (0..h).rev() {
        out.extend_from_slice(&bottom_up[y * w..(y + 1) * w]);
    }
    Ok(out)
}

enum AoPass {
    Ssao(ssao::SsaoPass),
    Hbao(hbao::HbaoPass),
    HbaoPlus(hbao_plus::HbaoPlusPass),
}

/// The AO part of a frame (docs/DESIGN.md §2): linearize depth, one AO method, the two-pass
/// cross-bilateral blur and the composite, on either profile, from the geometry pass's
/// G-buffer. The same [`AoParams`] and the same fixed-seed [`tables::AoTables`] on every
/// profile; where a profile lacks a feature each pass's record names the fallback that ran.
pub struct AoPipeline {
    method: AoMethod,
    params: AoParams,
    storage: Storage,
    width: u32,
    height: u32,
    linearize: linearize::LinearizePass,
    ao: AoPass,
    blur: blur::BlurPass,
    composite: composite::CompositePass,
}

impl AoPipeline {
    /// Build the passes of `method` for a `width`×`height` frame
    /// whose G-buffer `geometry` holds. Compiles only that method's programs and allocates
    /// only its targets (no deinterleaved textures unless HBAO+).
    pub fn new(
        gpu: &mut dyn Gpu,
        method: AoMethod,
        params: &AoParams,
        width: u32,
        height: u32,
        geometry: &GeometryPass,
    ) -> Result<AoPipeline> {
        params.validate()?;
        let (gw, gh) = (geometry.gbuffer.width, geometry.gbuffer.height);
        if (gw, gh) != (width, height) {
            bail!("AO pipeline {width}x{height} over a {gw}x{gh} G-buffer: the sizes must match");
        }
        let storage = Storage::for_gpu(gpu);
        // The parameters as the passes use them: the thesis' radius faults, when reproduced.
        let params = &storage.pass_params(params);
        let gbuffer_packed = geometry.layout == GBufferLayout::Rgba8Packed;
        if gbuffer_packed != storage.normals_packed {
            bail!(
                "AO pipeline: the G-buffer layout ({:?}) does not match what this profile's \
                 capabilities give the AO passes (packed normals: {})",
                geometry.layout,
                storage.normals_packed
            );
        }
        let linearize = linearize::LinearizePass::new(gpu, storage, width, height)?;
        let ao = match method {
            AoMethod::Ssao => {
                AoPass::Ssao(ssao::SsaoPass::new(gpu, storage, params, width, height)?)
            }
            AoMethod::Hbao => {
                AoPass::Hbao(hbao::HbaoPass::new(gpu, storage, params, width, height)?)
            }
            AoMethod::HbaoPlus => AoPass::HbaoPlus(hbao_plus::HbaoPlusPass::new(
                gpu, storage, params, width, height,
            )?),
        };
        let blur = blur::BlurPass::new(gpu, storage, params, width, height)?;
        let composite = composite::CompositePass::new(gpu, storage, width, height)?;
        Ok(AoPipeline {
            method,
            params: *params,
            storage,
            width,
            height,
            linearize,
            ao,
            blur,
            composite,
        })
    }

    pub fn method(&self) -> AoMethod {
        self.method
    }

    pub fn params(&self) -> &AoParams {
        &self.params
    }

    pub fn storage(&self) -> Storage {
        self.storage
    }

    /// Draw the AO passes of one frame after the geometry pass, each timed under its own name:
    /// "linearize-depth", the method ("ssao", "hbao", "hbao+": HBAO+'s deinterleave, 16 slices
    /// and reinterleave together), "blur" (both directions), "composite".
    pub fn draw(
        &self,
        gpu: &mut dyn Gpu,
        geometry: &GeometryPass,
        frame: &FrameParams,
        timer: &mut PassTimer,
    ) -> Result<()> {
        if (frame.width, frame.height) != (self.width, self.height) {
            bail!(
                "AO pipeline built for {}x{}, frame is {}x{}",
                self.width,
                self.height,
                frame.width,
                frame.height
            );
        }
        let view = ViewUniforms::new(frame, &self.params);
        timer.time(gpu, PassId::LinearizeDepth, |g| {
            self.linearize.draw(g, geometry)
        })?;
        let depth = self.linearize.texture();
        let raw = match &self.ao {
            AoPass::Ssao(p) => {
                timer.time(gpu, PassId::Ssao, |g| p.draw(g, depth, geometry, &view))?;
                p.texture()
            }
            AoPass::Hbao(p) => {
                timer.time(gpu, PassId::Hbao, |g| p.draw(g, depth, &view))?;
                p.texture()
            }
            AoPass::HbaoPlus(p) => {
                timer.time(gpu, PassId::HbaoPlus, |g| p.draw(g, depth, &view))?;
                p.texture()
            }
        };
        timer.time(gpu, PassId::Blur, |g| self.blur.draw(g, raw, depth, &view))?;
        timer.time(gpu, PassId::Composite, |g| {
            self.composite.draw(g, geometry, self.blur.texture())
        })
    }

    /// The blurred AO (the composite's input), rows top-down, one value a pixel in [0, 1].
    pub fn read_ao(&self, gpu: &mut dyn Gpu) -> Result<Vec<f32>> {
        read_channel(gpu, self.blur.output(), self.storage.ao)
    }

    /// The method's AO before the blur, rows top-down.
    pub fn read_unblurred_ao(&self, gpu: &mut dyn Gpu) -> Result<Vec<f32>> {
        let target = match &self.ao {
            AoPass::Ssao(p) => &p.output,
            AoPass::Hbao(p) => &p.output,
            AoPass::HbaoPlus(p) => &p.output,
        };
        read_channel(gpu, target, self.storage.ao)
    }

    /// `values` (one a pixel, rows top-down: a truth) through this pipeline's blur and
    /// composite over the depth and G-buffer of the last frame drawn, as the method's own
    /// output goes through them: the blurred values and the final image. Afterwards the blur's
    /// and the composite's targets hold these, not the method's.
    pub fn blur_and_composite(
        &self,
        gpu: &mut dyn Gpu,
        geometry: &GeometryPass,
        frame: &FrameParams,
        values: &[f32],
    ) -> Result<(Vec<f32>, Image)> {
        let (w, h) = (self.width as usize, self.height as usize);
        if values.len() != w * h {
            bail!(
                "AO pipeline {}x{}: {} values to blur",
                self.width,
                self.height,
                values.len()
            );
        }
        // GL rows are bottom-up.
        let mut texels = Vec::with_capacity(w * h * 4);
        for row in values.chunks_exact(w).rev() {
            for &v in row {
                texels.extend_from_slice(&[v, v, v, 1.0]);
            }
        }
        let input =
            gpu.create_data_texture(self.width, self.height, DataTexels::RgbaF32(&texels))?;
        let view = ViewUniforms::new(frame, &self.params);
        let drawn = self
            .blur
            .draw(gpu, input, self.linearize.texture(), &view)
            .and_then(|_| self.composite.draw(gpu, geometry, self.blur.texture()));
        gpu.delete_texture(input);
        drawn?;
        Ok((self.read_ao(gpu)?, self.read_final(gpu)?))
    }

    /// Linear view depth as the AO passes read it (decoded with `far` where packed), rows
    /// top-down; 0 = background.
    pub fn read_linear_depth(&self, gpu: &mut dyn Gpu, far: f32) -> Result<Vec<f32>> {
        self.linearize.read(gpu, far)
    }

    /// The composite (final image), RGBA8, rows top-down.
    pub fn read_final(&self, gpu: &mut dyn Gpu) -> Result<Image> {
        let t = &self.composite.output;
        Ok(Image::from_gl_rgba8(t.width, t.height, &gpu.read_rgba8(t)?))
    }

    /// Free every target, texture and program of the pipeline. Call it
    /// when a run builds many pipelines on one context (sweeps): each holds several full-size
    /// targets (HBAO+ also 32 quarter-size ones on webgl1).
    pub fn delete(self, gpu: &mut dyn Gpu) {
        self.linearize.delete(gpu);
        match self.ao {
            AoPass::Ssao(p) => p.delete(gpu),
            AoPass::Hbao(p) => p.delete(gpu),
            AoPass::HbaoPlus(p) => p.delete(gpu),
        }
        self.blur.delete(gpu);
        self.composite.delete(gpu);
    }

    /// One record a pass that ran, in order, each with every parameter and its fallback.
    pub fn records(&self) -> Vec<PassRecord> {
        let method = match &self.ao {
            AoPass::Ssao(p) => p.record(),
            AoPass::Hbao(p) => p.record(),
            AoPass::HbaoPlus(p) => p.record(),
        };
        vec![
            self.linearize.record(),
            method,
            self.blur.record(),
            self.composite.record(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn falloff_and_shade_follow_their_definitions() {
        let p = AoParams::default();
        assert_eq!(p.falloff(0.0), 1.0);
        assert_eq!(p.falloff(p.radius), 0.0);
        assert_eq!(p.falloff(10.0 * p.radius), 0.0);
        assert!((p.falloff(1.0) - 0.75).abs() < 1e-6);
        assert_eq!(p.shade(0.0), 1.0);
        assert_eq!(p.shade(1.0), 0.0);
    }

    #[test]
    fn the_generator_is_deterministic_and_in_range() {
        let (mut a, mut b) = (SplitMix64(7), SplitMix64(7));
        for _ in 0..1000 {
            let x = a.next_f32();
            assert_eq!(x, b.next_f32());
            assert!((0.0..1.0).contains(&x));
        }
    }
}
