//! Linearize depth: the AO passes' depth input from the G-buffer. The geometry pass already
//! writes linear view depth; this pass puts it in the form every AO pass reads many times:
//! gl4 R32F (4 bytes a pixel instead of the G-buffer's 16) with `texelFetch`; webgl1 the .x of
//! an RGBA float target (no one-channel float colour buffer in WebGL 1), or, without float
//! colour buffers, the geometry pass's RGBA8 packing of depth / far, copied byte for byte.

use super::{
    draw_fullscreen_pass, fullscreen_program, read_channel, target_size, DepthStorage, Storage,
};
use crate::faults::ThesisFault;
use crate::passes::geometry::{unpack_depth, GeometryPass};
use crate::passes::port::{Capability, Cause, Fallback, PortChange};
use crate::passes::{PassId, PassRecord};
use crate::render::{Gpu, Program, Target};
use crate::webgl1::rules;
use anyhow::{anyhow, Result};
use serde_json::json;

pub struct LinearizePass {
    program: Program,
    storage: Storage,
    pub output: Target,
}

impl LinearizePass {
    pub fn new(gpu: &mut dyn Gpu, storage: Storage, width: u32, height: u32) -> Result<Self> {
        let program = fullscreen_program(gpu, &storage, "linearize.frag", &[])?;
        let output = gpu.create_target(width, height, &[storage.depth_format()], false)?;
        if storage.reproduces(ThesisFault::LinearPackedDepth) {
            gpu.set_linear_filter(output.colors[0].0)?;
        }
        Ok(LinearizePass {
            program,
            storage,
            output,
        })
    }

    pub fn texture(&self) -> glow::NativeTexture {
        self.output.colors[0].0
    }

    pub fn draw(&self, gpu: &mut dyn Gpu, geometry: &GeometryPass) -> Result<()> {
        let source = match self.storage.depth {
            DepthStorage::Rgba8Packed => {
                geometry
                    .packed_depth
                    .as_ref()
                    .ok_or_else(|| {
                        anyhow!("linearize-depth: packed depth storage but the G-buffer has no packed depth target")
                    })?
                    .colors[0]
                    .0
            }
            DepthStorage::R32F | DepthStorage::RgbaF32 => geometry.gbuffer.colors[0].0,
        };
        let size = target_size(&self.output);
        draw_fullscreen_pass(
            gpu,
            &self.output,
            &self.program,
            &[("uSource", source)],
            &[size],
        )
    }

    /// The linear depth as the AO passes see it, decoded, rows top-down.
    pub fn read(&self, gpu: &mut dyn Gpu, far: f32) -> Result<Vec<f32>> {
        match self.storage.depth {
            DepthStorage::Rgba8Packed => {
                let (w, h) = (self.output.width as usize, self.output.height as usize);
                let bytes = gpu.read_rgba8(&self.output)?;
                let mut out = Vec::with_capacity(w * h);
                for y in (0..h).rev() {
                    for px in bytes[y * w * 4..(y + 1) * w * 4].chunks_exact(4) {
                        let c = [px[0], px[1], px[2], px[3]].map(|b| b as f32 / 255.0);
                        out.push(unpack_depth(c) * far);
                    }
                }
                Ok(out)
            }
            _ => read_channel(gpu, &self.output, self.storage.depth_format()),
        }
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        gpu.delete_target(self.output);
        gpu.delete_program(self.program);
    }

    pub fn record(&self) -> PassRecord {
        let depth = match self.storage.depth {
            DepthStorage::R32F => None,
            DepthStorage::RgbaF32 => Some(Fallback::new(
                PortChange::R32fToRgbaFloat,
                Cause::api(
                    Capability::OneChannelFloatTargets,
                    rules::COLOR_RENDERABLE.id,
                ),
                "linear depth in .x of an RGBA float target (OES_texture_float + \
                 WEBGL_color_buffer_float), 16 bytes a pixel instead of R32F's 4",
            )),
            DepthStorage::Rgba8Packed => Some(Fallback::new(
                PortChange::FloatTargetsToRgba8Packing,
                Cause::tier(Capability::FloatColourTargets),
                format!(
                    "linear depth stays as the geometry pass packed it, depth / far in RGBA8 (the \
                     pass copies the bytes; every AO pass decodes them {})",
                    if self.storage.highp {
                        "in highp, about 24 bits"
                    } else {
                        "in mediump: about 11 bits where the tier's mediump is fp16, about 24 at \
                         fp32"
                    }
                ),
            )),
        };
        PassRecord {
            pass: PassId::LinearizeDepth,
            fallbacks: [depth, self.storage.texel_reads()]
                .into_iter()
                .flatten()
                .collect(),
            params: json!({
                "input": match self.storage.depth {
                    DepthStorage::Rgba8Packed => "geometry pass's RGBA8-packed depth / far",
                    _ => "G-buffer .w (linear view depth)",
                },
                "output": self.storage.depth_description(),
                "size": [self.output.width, self.output.height],
                "storage": self.storage.json(),
            }),
        }
    }
}
