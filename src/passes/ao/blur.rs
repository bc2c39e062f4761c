//! Cross-bilateral (depth-aware) blur of the AO, two passes: x, then y. Weight of a tap at r
//! pixels with depth d against the centre's d0: `exp2(-r²/(2σ²) - ((d - d0)·sharpness)²)`,
//! σ = radius / 2 (nvpro-samples gl_ssao's bilateral blur, depth in view units). Math:
//! `glsl_shared/blur.glsl`.

use super::{draw_fullscreen_pass, fullscreen_program, AoParams, Storage, ViewUniforms};
use crate::passes::{PassId, PassRecord};
use crate::render::{Gpu, Program, Target, Uniform};
use anyhow::Result;
use serde_json::json;

pub struct BlurPass {
    program: Program,
    params: AoParams,
    storage: Storage,
    /// After the x pass, after the y pass.
    targets: [Target; 2],
}

impl BlurPass {
    pub fn new(
        gpu: &mut dyn Gpu,
        storage: Storage,
        params: &AoParams,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        let program = fullscreen_program(
            gpu,
            &storage,
            "blur.frag",
            &[("BLUR_RADIUS", params.blur_radius.to_string())],
        )?;
        let a = gpu.create_target(width, height, &[storage.ao], false)?;
        let b = gpu.create_target(width, height, &[storage.ao], false)?;
        Ok(BlurPass {
            program,
            params: *params,
            storage,
            targets: [a, b],
        })
    }

    /// The blurred AO.
    pub fn output(&self) -> &Target {
        &self.targets[1]
    }

    pub fn texture(&self) -> glow::NativeTexture {
        self.targets[1].colors[0].0
    }

    pub fn draw(
        &self,
        gpu: &mut dyn Gpu,
        ao: glow::NativeTexture,
        depth: glow::NativeTexture,
        view: &ViewUniforms,
    ) -> Result<()> {
        let passes = [
            (ao, &self.targets[0], [1.0f32, 0.0]),
            (self.targets[0].colors[0].0, &self.targets[1], [0.0, 1.0]),
        ];
        for (source, target, direction) in passes {
            draw_fullscreen_pass(
                gpu,
                target,
                &self.program,
                &[("uAo", source), ("uDepth", depth)],
                &[
                    ("uSize", Uniform::Vec4(view.size)),
                    ("uDirection", Uniform::Vec2(direction)),
                    (
                        "uBlur",
                        Uniform::Vec2([self.params.blur_sharpness, view.far]),
                    ),
                ],
            )?;
        }
        Ok(())
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        let [a, b] = self.targets;
        gpu.delete_target(a);
        gpu.delete_target(b);
        gpu.delete_program(self.program);
    }

    pub fn record(&self) -> PassRecord {
        let a = &self.params;
        let s = &self.storage;
        let fallbacks = [
            s.loop_bounds(&format!("BLUR_RADIUS = {}", a.blur_radius)),
            s.texel_reads(),
            s.ao_targets(),
        ];
        PassRecord {
            pass: PassId::Blur,
            fallbacks: fallbacks.into_iter().flatten().collect(),
            params: json!({
                "passes": ["x", "y"],
                "radius_pixels": a.blur_radius,
                "sigma_pixels": a.blur_radius as f32 * 0.5,
                "sharpness": a.blur_sharpness,
                "weight": "exp2(-r² / (2 sigma²) - ((depth - centre depth) * sharpness)²)",
                "skipped_taps": "off-image and background",
                "storage": self.storage.json(),
            }),
        }
    }
}
