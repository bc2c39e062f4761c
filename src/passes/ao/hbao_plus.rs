//! HBAO+ as the thesis means it: nvpro-samples gl_ssao's "cache-aware HBAO" (deinterleaved
//! texturing, Bavoil 2014), not NVIDIA's HBAO+ library.
//!
//! 1. Deinterleave: the linear depth into 16 quarter-resolution slices; texel q of slice
//!    k = 4·(y mod 4) + (x mod 4) is full-resolution pixel 4q + (k mod 4, k div 4) (GL pixel
//!    coordinates, y = 0 at the bottom); texels past the image edge hold 0 (background).
//! 2. AO per slice: the horizon math of [`super::hbao`] at quarter resolution (steps in slice
//!    texels, radius / 4), with the slice's jitter as a per-draw constant — the jitter HBAO
//!    reads for the same pixels — normals reconstructed from the full-resolution depth. The
//!    first step of each direction reads the full-resolution depth, at least one pixel out: a
//!    first step of one slice texel lands 4 pixels out and steps over the crease beside the
//!    pixel (issue 10: the share of hall's occlusion found at 16×8, docs/results.md).
//! 3. Reinterleave: full-resolution pixel p takes slice 4·(p.y mod 4) + (p.x mod 4) at p / 4.
//!
//! gl4: a 16-layer R32F texture array, deinterleaved by 2 draws into 8 layers each (MRT via
//! `glFramebufferTextureLayer`), 16 AO draws into the layers of a second array, reinterleave with
//! `texelFetch`. webgl1: 16 separate textures; the deinterleave writes 8 or 4 of them a draw
//! through WEBGL_draw_buffers, or one a draw without it; reads are texture2D at texel centres
//! with NEAREST; the reinterleave chooses the slice by an if-else chain over 16 samplers, or in
//! two passes of 8 where the tier has only 8 texture units (each pass discards the pixels of the
//! other half).

use super::hbao::{horizon_defines, horizon_json, horizon_uniforms};
use super::tables::AoTables;
use super::{
    fullscreen_program, set_uniforms, size_vec4, target_size, AoParams, DepthStorage, Storage,
    ViewUniforms,
};
use crate::faults::ThesisFault;
use crate::passes::port::{Capability, Cause, Fallback, PortChange};
use crate::passes::{PassId, PassRecord};
use crate::render::{ColorFormat, Gpu, LayerTarget, Program, Target, TextureArray, Uniform};
use crate::webgl1::rules;
use anyhow::{bail, Result};
use serde_json::json;

/// Slices of the 4×4 interleave.
pub const SLICES: u32 = 16;

enum Backend {
    /// gl4: texture arrays and layered framebuffers.
    Array {
        depth: TextureArray,
        results: TextureArray,
        /// Two framebuffers of 8 depth layers each.
        deinterleave: Vec<LayerTarget>,
        /// One framebuffer a result layer.
        layers: Vec<LayerTarget>,
    },
    /// webgl1: 16 separate textures.
    Slices {
        /// Deinterleave targets, `mrt` slices each (16 / mrt of them).
        depth_groups: Vec<Target>,
        /// One AO target a slice.
        results: Vec<Target>,
        mrt: u32,
        /// Samplers of one reinterleave pass: 16, or 8 (two passes).
        slices_per_pass: u32,
        /// The tier's MAX_TEXTURE_IMAGE_UNITS, for the record.
        units: u32,
    },
}

pub struct HbaoPlusPass {
    deinterleave_program: Program,
    layer_program: Program,
    reinterleave_program: Program,
    backend: Backend,
    tables: AoTables,
    params: AoParams,
    storage: Storage,
    quarter: (u32, u32),
    pub output: Target,
}

/// Slice k's offset in its 4×4 block.
pub fn slice_offset(k: u32) -> (u32, u32) {
    (k % 4, k / 4)
}

/// The slice a full-resolution pixel (GL coordinates) comes from.
pub fn slice_of(x: u32, y: u32) -> u32 {
    4 * (y % 4) + (x % 4)
}

impl HbaoPlusPass {
    pub fn new(
        gpu: &mut dyn Gpu,
        storage: Storage,
        params: &AoParams,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        let quarter = (width.div_ceil(4), height.div_ceil(4));
        let (qw, qh) = quarter;
        let tables = AoTables::new(params);
        let layer_program = fullscreen_program(
            gpu,
            &storage,
            "hbao_layer.frag",
            &horizon_defines(params, true),
        )?;
        let (backend, deinterleave_program, reinterleave_program) = if storage.texture_arrays {
            if gpu.max_draw_buffers() < 8 {
                bail!(
                    "hbao+ (texture arrays): the deinterleave writes 8 layers a draw, \
                     GL_MAX_DRAW_BUFFERS is {}",
                    gpu.max_draw_buffers()
                );
            }
            let depth = gpu.create_texture_array(qw, qh, SLICES, ColorFormat::R32F)?;
            let results = gpu.create_texture_array(qw, qh, SLICES, storage.ao)?;
            let deinterleave = (0..2)
                .map(|g| gpu.create_layer_target(&depth, 8 * g, 8))
                .collect::<Result<Vec<_>>>()?;
            let layers = (0..SLICES)
                .map(|k| gpu.create_layer_target(&results, k, 1))
                .collect::<Result<Vec<_>>>()?;
            let de = fullscreen_program(gpu, &storage, "hbao_deinterleave.frag", &[])?;
            let re = fullscreen_program(gpu, &storage, "hbao_reinterleave.frag", &[])?;
            let backend = Backend::Array {
                depth,
                results,
                deinterleave,
                layers,
            };
            (backend, de, re)
        } else {
            let max_draw = gpu.max_draw_buffers();
            let mrt = if max_draw >= 8 {
                8
            } else if max_draw >= 4 {
                4
            } else {
                1
            };
            let units = gpu.max_texture_units();
            let slices_per_pass = if units >= 16 {
                16
            } else if units >= 8 {
                8
            } else {
                bail!(
                    "hbao+ (webgl1): the reinterleave needs at least 8 texture units \
                     (the WebGL 1 minimum); the tier has MAX_TEXTURE_IMAGE_UNITS {units}"
                );
            };
            let depth_format = storage.depth_format();
            let depth_groups = (0..SLICES / mrt)
                .map(|_| gpu.create_target(qw, qh, &vec![depth_format; mrt as usize], false))
                .collect::<Result<Vec<_>>>()?;
            if storage.reproduces(ThesisFault::LinearPackedDepth) {
                for t in depth_groups.iter().flat_map(|g| &g.colors) {
                    gpu.set_linear_filter(t.0)?;
                }
            }
            let results = (0..SLICES)
                .map(|_| gpu.create_target(qw, qh, &[storage.ao], false))
                .collect::<Result<Vec<_>>>()?;
            let de = fullscreen_program(
                gpu,
                &storage,
                "hbao_deinterleave.frag",
                &[("MRT", mrt.to_string())],
            )?;
            let re = fullscreen_program(
                gpu,
                &storage,
                "hbao_reinterleave.frag",
                &[("SLICES", slices_per_pass.to_string())],
            )?;
            let backend = Backend::Slices {
                depth_groups,
                results,
                mrt,
                slices_per_pass,
                units,
            };
            (backend, de, re)
        };
        let output = gpu.create_target(width, height, &[storage.ao], false)?;
        Ok(HbaoPlusPass {
            deinterleave_program,
            layer_program,
            reinterleave_program,
            backend,
            tables,
            params: *params,
            storage,
            quarter,
            output,
        })
    }

    pub fn texture(&self) -> glow::NativeTexture {
        self.output.colors[0].0
    }

    fn quarter_size(&self) -> [f32; 4] {
        size_vec4(self.quarter.0, self.quarter.1)
    }

    /// Step 1: `source` (full resolution, the linear-depth format) into the 16 slices, as
    /// many a draw as the backend's targets hold.
    pub fn deinterleave(&self, gpu: &mut dyn Gpu, source: glow::NativeTexture) -> Result<()> {
        let p = &self.deinterleave_program;
        let size = size_vec4(self.output.width, self.output.height);
        let (draws, _, _) = self.draw_calls();
        for g in 0..draws {
            match &self.backend {
                Backend::Array { deinterleave, .. } => {
                    gpu.bind_layer_target(&deinterleave[g as usize])?
                }
                Backend::Slices { depth_groups, .. } => {
                    gpu.bind_target(&depth_groups[g as usize])?
                }
            }
            gpu.use_program(p);
            gpu.bind_texture(0, source)?;
            let first = g * SLICES / draws;
            set_uniforms(
                gpu,
                p,
                &[
                    ("uDepth", Uniform::Int(0)),
                    ("uSize", Uniform::Vec4(size)),
                    ("uFirstSlice", Uniform::Float(first as f32)),
                ],
            )?;
            gpu.draw_fullscreen()?;
        }
        Ok(())
    }

    /// Step 2: HBAO on each slice, or (`check`) the interleave check of
    /// [`reinterleave_slice_ids`] with its program.
    fn slices(
        &self,
        gpu: &mut dyn Gpu,
        full_depth: glow::NativeTexture,
        view: &ViewUniforms,
        check: Option<&Program>,
    ) -> Result<()> {
        let p = check.unwrap_or(&self.layer_program);
        let [proj_info, params, radius_to_screen] = horizon_uniforms(&self.params, view);
        let horizon = [
            ("uSize", Uniform::Vec4(view.size)),
            proj_info,
            params,
            radius_to_screen,
        ];
        for k in 0..SLICES {
            // The slice's target and its depth on unit 0: a layer of the arrays, or its own
            // textures.
            match &self.backend {
                Backend::Array { depth, layers, .. } => {
                    gpu.bind_layer_target(&layers[k as usize])?;
                    gpu.use_program(p);
                    gpu.bind_texture_array(0, depth)?;
                }
                Backend::Slices {
                    depth_groups,
                    results,
                    mrt,
                    ..
                } => {
                    gpu.bind_target(&results[k as usize])?;
                    gpu.use_program(p);
                    let group = &depth_groups[(k / mrt) as usize];
                    gpu.bind_texture(0, group.colors[(k % mrt) as usize].0)?;
                }
            }
            set_uniforms(
                gpu,
                p,
                &[
                    ("uSliceDepth", Uniform::Int(0)),
                    ("uLayer", Uniform::Float(k as f32)),
                    ("uQuarterSize", Uniform::Vec4(self.quarter_size())),
                ],
            )?;
            if check.is_none() {
                let j = self.tables.hbao_jitter[k as usize];
                let (ox, oy) = slice_offset(k);
                gpu.bind_texture(1, full_depth)?;
                set_uniforms(gpu, p, &[("uDepth", Uniform::Int(1))])?;
                set_uniforms(gpu, p, &horizon)?;
                set_uniforms(
                    gpu,
                    p,
                    &[
                        ("uJitter", Uniform::Vec4([j[0], j[1], j[2], 0.0])),
                        ("uOffset", Uniform::Vec2([ox as f32, oy as f32])),
                    ],
                )?;
            }
            gpu.draw_fullscreen()?;
        }
        Ok(())
    }

    /// Step 3: the 16 slice results into [`HbaoPlusPass::output`], as many a pass as the
    /// backend's samplers reach.
    pub fn reinterleave(&self, gpu: &mut dyn Gpu) -> Result<()> {
        let p = &self.reinterleave_program;
        gpu.bind_target(&self.output)?;
        let (_, _, passes) = self.draw_calls();
        for pass in 0..passes {
            let first = pass * SLICES / passes;
            gpu.use_program(p);
            match &self.backend {
                Backend::Array { results, .. } => {
                    gpu.bind_texture_array(0, results)?;
                    gpu.set_uniform(p, "uResults", Uniform::Int(0))?;
                }
                Backend::Slices { results, .. } => {
                    for i in 0..SLICES / passes {
                        gpu.bind_texture(i, results[(first + i) as usize].colors[0].0)?;
                        gpu.set_uniform(p, &format!("uSlice{i}"), Uniform::Int(i as i32))?;
                    }
                }
            }
            set_uniforms(
                gpu,
                p,
                &[
                    ("uQuarterSize", Uniform::Vec4(self.quarter_size())),
                    ("uFirstSlice", Uniform::Float(first as f32)),
                    target_size(&self.output),
                ],
            )?;
            gpu.draw_fullscreen()?;
        }
        Ok(())
    }

    /// Deinterleave `depth`, AO on every slice, reinterleave.
    pub fn draw(
        &self,
        gpu: &mut dyn Gpu,
        depth: glow::NativeTexture,
        view: &ViewUniforms,
    ) -> Result<()> {
        self.deinterleave(gpu, depth)?;
        self.slices(gpu, depth, view, None)?;
        self.reinterleave(gpu)
    }

    /// Draw calls of one frame: (deinterleave, slices, reinterleave).
    pub fn draw_calls(&self) -> (u32, u32, u32) {
        match &self.backend {
            Backend::Array { .. } => (2, SLICES, 1),
            Backend::Slices {
                mrt,
                slices_per_pass,
                ..
            } => (SLICES / mrt, SLICES, SLICES / slices_per_pass),
        }
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        match self.backend {
            Backend::Array {
                depth,
                results,
                deinterleave,
                layers,
            } => {
                for t in deinterleave.into_iter().chain(layers) {
                    gpu.delete_layer_target(t);
                }
                gpu.delete_texture_array(depth);
                gpu.delete_texture_array(results);
            }
            Backend::Slices {
                depth_groups,
                results,
                ..
            } => {
                for t in depth_groups.into_iter().chain(results) {
                    gpu.delete_target(t);
                }
            }
        }
        gpu.delete_target(self.output);
        for p in [
            self.deinterleave_program,
            self.layer_program,
            self.reinterleave_program,
        ] {
            gpu.delete_program(p);
        }
    }

    pub fn record(&self) -> PassRecord {
        let (de, sl, re) = self.draw_calls();
        let (qw, qh) = self.quarter;
        let mut fallbacks = Vec::new();
        if let Backend::Slices {
            mrt,
            slices_per_pass,
            units,
            ..
        } = &self.backend
        {
            let depth = match self.storage.depth {
                DepthStorage::Rgba8Packed => "RGBA8-packed depth / far (copied bytes)",
                _ => "float depth in .x of RGBA float textures",
            };
            let deinterleave = if *mrt > 1 {
                format!("through WEBGL_draw_buffers, {mrt} render targets a draw, {de} draws")
            } else {
                "in 16 single-target draws".to_string()
            };
            let reinterleave = if *slices_per_pass == 16 {
                "in one pass choosing among 16 samplers".to_string()
            } else {
                format!("in {re} passes of {slices_per_pass} samplers")
            };
            fallbacks.push(Fallback::new(
                PortChange::ArrayToTexturesAndIfChain,
                Cause::api(Capability::TextureArrays, rules::NO_TEXTURE_ARRAYS.id),
                format!(
                    "16 separate {qw}x{qh} textures instead of a 16-layer array, holding \
                     {depth}; deinterleave {deinterleave}; per-slice AO in 16 draws; reinterleave \
                     {reinterleave} by an if-else chain (samplers are indexed by constants only)"
                ),
            ));
            if *mrt < 8 {
                fallbacks.push(Fallback::new(
                    PortChange::TargetsToRepeatedDraws,
                    Cause::tier(Capability::DrawBuffers),
                    if *mrt > 1 {
                        format!("MAX_DRAW_BUFFERS_WEBGL < 8: deinterleave in {de} draws of {mrt} targets")
                    } else {
                        "no WEBGL_draw_buffers (the tier does not grant it): deinterleave in 16 \
                         single-target draws"
                            .to_string()
                    },
                ));
            }
            if *slices_per_pass < 16 {
                fallbacks.push(Fallback::new(
                    PortChange::SamplersOverPasses,
                    Cause::tier(Capability::TextureUnits),
                    format!(
                        "MAX_TEXTURE_IMAGE_UNITS {units} < 16: reinterleave in {re} passes of \
                         {slices_per_pass} samplers (if-else chain), each discarding the pixels \
                         of the other slices"
                    ),
                ));
            }
        }
        let s = &self.storage;
        let a = &self.params;
        let bounds = format!(
            "DIRECTIONS = {}, STEPS = {}",
            a.hbao_directions, a.hbao_steps
        );
        fallbacks.extend(
            [s.loop_bounds(&bounds), s.texel_reads(), s.ao_targets()]
                .into_iter()
                .flatten(),
        );
        let mut params = horizon_json(&self.params);
        params["interleave"] = json!({
            "slices": SLICES,
            "slice_of_pixel": "4 * (y mod 4) + (x mod 4), GL pixel coordinates",
            "quarter_size": [qw, qh],
            "deinterleave_draws": de,
            "slice_draws": sl,
            "reinterleave_draws": re,
            "layout": match &self.backend {
                Backend::Array { .. } => "gl4: 16-layer R32F texture array (MRT 8 x 2 draws via glFramebufferTextureLayer), \
                                          16 AO draws into a 16-layer array, reinterleave with texelFetch".to_string(),
                Backend::Slices { mrt, slices_per_pass, .. } => format!(
                    "webgl1: 16 separate textures, MRT {mrt}, reinterleave {slices_per_pass} samplers a pass"
                ),
            },
        });
        params["radius_pixels"] = json!("R * height * P[1][1] / (2 * depth) / 4 in slice texels");
        params["jitter"] = json!("slice k = x + 4y of the 4x4 table, a per-draw constant");
        params["tables"] = self.tables.jitter_json();
        params["storage"] = self.storage.json();
        PassRecord {
            pass: PassId::HbaoPlus,
            fallbacks,
            params,
        }
    }
}

/// Render every pixel's slice id through this profile's deinterleave / reinterleave path (the
/// HBAO+ programs and targets at `width`×`height`, with an interleave check in place of the
/// per-slice AO). A source image holding at each pixel its own slice id `4·(y mod 4) + (x mod 4)`
/// is deinterleaved; slice k writes k where its texel holds k (else 255); the reinterleave
/// gathers the slices. Returns one byte a pixel, rows **bottom-up** (GL order, y = GL row): a
/// correct path gives `4·(y mod 4) + (x mod 4)` everywhere; 255 marks a texel the deinterleave
/// put in the wrong slice, another id a pixel the reinterleave read from the wrong slice.
pub fn reinterleave_slice_ids(gpu: &mut dyn Gpu, width: u32, height: u32) -> Result<Vec<u8>> {
    let storage = Storage::for_gpu(gpu);
    let params = AoParams::default();
    let pass = HbaoPlusPass::new(gpu, storage, &params, width, height)?;
    let source = gpu.create_target(width, height, &[storage.depth_format()], false)?;
    let ids = fullscreen_program(gpu, &storage, "slice_ids.frag", &[])?;
    gpu.bind_target(&source)?;
    gpu.use_program(&ids);
    let (name, size) = target_size(&source);
    gpu.set_uniform(&ids, name, size)?;
    gpu.draw_fullscreen()?;
    pass.deinterleave(gpu, source.colors[0].0)?;
    let check = fullscreen_program(gpu, &storage, "slice_check.frag", &[])?;
    let check_view = ViewUniforms {
        size: size_vec4(width, height),
        proj_info: [0.0; 4],
        radius_to_screen: 0.0,
        far: 1.0,
    };
    pass.slices(gpu, source.colors[0].0, &check_view, Some(&check))?;
    pass.reinterleave(gpu)?;
    let out: Vec<u8> = match storage.ao {
        ColorFormat::Rgba8 => gpu
            .read_rgba8(&pass.output)?
            .chunks_exact(4)
            .map(|p| p[0])
            .collect(),
        ColorFormat::RgbaF32 | ColorFormat::R32F => gpu
            .read_rgba_f32(&pass.output)?
            .chunks_exact(4)
            .map(|p| (p[0] * 255.0).round().clamp(0.0, 255.0) as u8)
            .collect(),
    };
    gpu.delete_target(source);
    pass.delete(gpu);
    Ok(out)
}
