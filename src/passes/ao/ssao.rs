//! SSAO: a hemisphere kernel of [`AoParams::ssao_samples`] points around the G-buffer normal,
//! rotated per pixel by 4×4 noise, each compared with the depth buffer (bias, range check).
//! With cosine-weighted kernel directions and lengths `sqrt(u)·R`, the fraction of occluded
//! samples estimates the obscurance of [`super`] (W(d) = 1 − d²/R²) under the depth-buffer
//! occupancy assumption. Math: `glsl_shared/ssao.glsl`.

use super::tables::AoTables;
use super::{
    draw_fullscreen_pass, fullscreen_program, table_texture, AoParams, Storage, ViewUniforms,
};
use crate::passes::geometry::GeometryPass;
use crate::passes::{PassId, PassRecord};
use crate::render::{Gpu, Program, Target, Uniform};
use anyhow::Result;
use serde_json::json;

pub struct SsaoPass {
    program: Program,
    kernel: glow::NativeTexture,
    noise: glow::NativeTexture,
    tables: AoTables,
    params: AoParams,
    storage: Storage,
    pub output: Target,
}

impl SsaoPass {
    pub fn new(
        gpu: &mut dyn Gpu,
        storage: Storage,
        params: &AoParams,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        let tables = AoTables::new(params);
        let kernel = table_texture(
            gpu,
            &storage,
            &tables,
            AoTables::kernel_f32,
            AoTables::kernel_rgba8,
        )?;
        let noise = table_texture(
            gpu,
            &storage,
            &tables,
            AoTables::noise_f32,
            AoTables::noise_rgba8,
        )?;
        let program = fullscreen_program(
            gpu,
            &storage,
            "ssao.frag",
            &[("SAMPLES", params.ssao_samples.to_string())],
        )?;
        let output = gpu.create_target(width, height, &[storage.ao], false)?;
        Ok(SsaoPass {
            program,
            kernel,
            noise,
            tables,
            params: *params,
            storage,
            output,
        })
    }

    pub fn texture(&self) -> glow::NativeTexture {
        self.output.colors[0].0
    }

    pub fn draw(
        &self,
        gpu: &mut dyn Gpu,
        depth: glow::NativeTexture,
        geometry: &GeometryPass,
        view: &ViewUniforms,
    ) -> Result<()> {
        let a = &self.params;
        draw_fullscreen_pass(
            gpu,
            &self.output,
            &self.program,
            &[
                ("uDepth", depth),
                ("uNormals", geometry.gbuffer.colors[0].0),
                ("uKernel", self.kernel),
                ("uNoise", self.noise),
            ],
            &[
                ("uSize", Uniform::Vec4(view.size)),
                ("uProjInfo", Uniform::Vec4(view.proj_info)),
                (
                    "uParams",
                    Uniform::Vec4([a.radius, a.ssao_bias_px, a.intensity, view.far]),
                ),
            ],
        )
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        gpu.delete_texture(self.kernel);
        gpu.delete_texture(self.noise);
        gpu.delete_target(self.output);
        gpu.delete_program(self.program);
    }

    pub fn record(&self) -> PassRecord {
        let a = &self.params;
        let s = &self.storage;
        let fallbacks = [
            s.loop_bounds(&format!("SAMPLES = {}", a.ssao_samples)),
            s.texel_reads(),
            s.tables("kernel and noise"),
        ];
        PassRecord {
            pass: PassId::Ssao,
            fallbacks: fallbacks.into_iter().flatten().collect(),
            params: json!({
                "samples": a.ssao_samples,
                "radius": a.radius,
                "depth_bias_px": a.ssao_bias_px,
                "intensity": a.intensity,
                "seed": a.seed,
                "kernel": "cosine-weighted hemisphere directions about the G-buffer normal, \
                           lengths sqrt(u) R with u stratified: P(occluded) = W(d) = 1 - d²/R²",
                "noise": "4x4 rotations about the normal, read at gl_FragCoord mod 4",
                "occluded_when": "stored depth < sample depth - (depth_bias_px + slope) * pixel \
                                  size at depth 1 * stored depth, slope = half a pixel's depth change \
                                  of a surface tilted like the centre's (0.5 * tan(view angle), view \
                                  angle cosine clamped at 0.05): NEAREST reads depth at the texel \
                                  centre, not where the sample projects",
                "range_check": "clamp(2.5 - |depth - stored depth| / R, 0, 1): full weight to 1.5 R in depth, none past 2.5 R",
                "output": "clamp(1 - intensity * occluded fraction, 0, 1)",
                "off_screen_and_background_samples": "unoccluded",
                "tables": self.tables.ssao_json(),
                "storage": self.storage.json(),
            }),
        }
    }
}
