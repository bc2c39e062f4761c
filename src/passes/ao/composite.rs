//! Composite: the shade pass's directional lighting (`glsl_shared/lighting.glsl`) times the
//! blurred AO, into RGBA8: the final image of AO scenes.

use super::{draw_fullscreen_pass, fullscreen_program, target_size, Storage};
use crate::passes::geometry::GeometryPass;
use crate::passes::port::{Capability, Cause, Fallback, PortChange};
use crate::passes::{PassId, PassRecord};
use crate::render::{ColorFormat, Gpu, Program, Target};
use anyhow::Result;
use serde_json::json;

pub struct CompositePass {
    program: Program,
    storage: Storage,
    pub output: Target,
}

impl CompositePass {
    pub fn new(gpu: &mut dyn Gpu, storage: Storage, width: u32, height: u32) -> Result<Self> {
        let program = fullscreen_program(gpu, &storage, "composite.frag", &[])?;
        let output = gpu.create_target(width, height, &[ColorFormat::Rgba8], false)?;
        Ok(CompositePass {
            program,
            storage,
            output,
        })
    }

    pub fn draw(
        &self,
        gpu: &mut dyn Gpu,
        geometry: &GeometryPass,
        ao: glow::NativeTexture,
    ) -> Result<()> {
        let size = target_size(&self.output);
        draw_fullscreen_pass(
            gpu,
            &self.output,
            &self.program,
            &[("uGBuffer", geometry.gbuffer.colors[0].0), ("uAo", ao)],
            &[size],
        )
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        gpu.delete_target(self.output);
        gpu.delete_program(self.program);
    }

    pub fn record(&self) -> PassRecord {
        let packed = self.storage.normals_packed.then(|| {
            Fallback::new(
                PortChange::FloatTargetsToRgba8Packing,
                Cause::tier(Capability::FloatColourTargets),
                "normals from the RGBA8 G-buffer (8 bits a component)",
            )
        });
        PassRecord {
            pass: PassId::Composite,
            fallbacks: [self.storage.texel_reads(), packed]
                .into_iter()
                .flatten()
                .collect(),
            params: json!({
                "output": "RGBA8: albedo * (ambient + diffuse * max(n . l, 0)) * AO",
                "light_dir_view": [0.3, 0.5, 0.8],
                "albedo": [0.80, 0.78, 0.74],
                "ambient": 0.25,
                "diffuse": 0.75,
                "background": [0.08, 0.09, 0.11],
                "ao": "blurred AO, multiplied once",
                "storage": self.storage.json(),
            }),
        }
    }
}
