//! HBAO (Bavoil & Sainz 2008; the jitter of nvpro-samples gl_ssao's "classic" HBAO):
//! [`AoParams::hbao_directions`] image-space directions rotated per pixel by the 4×4 jitter,
//! [`AoParams::hbao_steps`] samples each over the projected radius R_px, sample j at
//! max(t²·R_px, j + 1) pixels with t = (j + jitter) / steps, normals reconstructed from
//! depth. The horizon integral is the one of Jimenez et al. 2016 (GTAO): each direction is one
//! side of the slice through the view vector; the normal projected into the slice has length
//! |n_p| and signed angle n; as the march finds a horizon angle θ (from the view vector) lower
//! than the current one θ₀ — starting at the tangent plane — the sample at
//! distance d adds W̄·(G(θ₀) − G(θ)), W̄ = 1 − (d₀² + d²)/(2R²) the falloff's mean over the gap
//! between it and the last sample read (at d₀, 0 for the first), where those rays stop, and
//! G(θ) = (−cos(2θ − n) + cos n + 2θ sin n)/4 (the cosine-weighted measure of the slice between
//! the view vector and θ). The sum of |n_p|·that
//! over directions, times 2/directions, estimates the same cosine-weighted obscurance with
//! W(d) = 1 − d²/R² as SSAO and the ray-traced ground truth (uniform screen directions are
//! the right measure for view-aligned slices). The angle bias acts on elevation: a sample counts
//! only if it is more than asin(bias) above the tangent plane; and since snapping a sample to a
//! texel moves it off the slice, a sample past the normal is placed in the slice no lower than
//! its elevation allows (θ ≥ n + acos(sin e / |n_p|)), so a flat surface never occludes itself.
//! nvpro's per-sample `(N·V − bias)·W` heuristic
//! is *not* used: on a floor meeting a wall it read about half the analytic obscurance; this
//! form reaches it within 3 % at 16 steps (the 4-step default reads 7–18 % low: the horizon
//! is found only at the step samples). Math: `glsl_shared/horizon.glsl`.

use super::tables::AoTables;
use super::{
    draw_fullscreen_pass, fullscreen_program, table_texture, AoParams, Storage, ViewUniforms,
};
use crate::passes::{PassId, PassRecord};
use crate::render::{Gpu, Program, Target, Uniform};
use anyhow::Result;
use serde_json::{json, Value};

pub struct HbaoPass {
    program: Program,
    jitter: glow::NativeTexture,
    tables: AoTables,
    params: AoParams,
    storage: Storage,
    pub output: Target,
}

/// The horizon-method parameters HBAO and HBAO+ share, for the run record.
pub fn horizon_json(a: &AoParams) -> Value {
    json!({
        "directions": a.hbao_directions,
        "steps": a.hbao_steps,
        "radius": a.radius,
        "angle_bias_sine": a.bias,
        "angle_bias": "a sample occludes only if its elevation above the tangent plane exceeds asin(bias)",
        "off_slice_samples": "a sample past the normal is placed in the slice no lower than its elevation allows: theta >= n + acos(sin(elevation) / |projected normal|)",
        "intensity": a.intensity,
        "seed": a.seed,
        "radius_pixels": "R * height * P[1][1] / (2 * depth)",
        "step": "sample j at max(t² radius_pixels, j + 1) pixels, t = (j + jitter.r) / steps, \
                 snapped with floor(x + 0.5); HBAO+: sample 0 from the full-resolution depth at \
                 max(t² radius_pixels, 1) pixels, samples j >= 1 on the slice at max(t² \
                 radius_pixels / 4, j) slice texels",
        "normals": "reconstructed from depth (nearer of the two one-pixel differences per axis)",
        "occlusion": "GTAO slice integral (Jimenez et al. 2016) with falloff: per direction (one side \
                      of the slice through the view vector), each new lowest horizon angle theta from \
                      the view vector adds (1 - (d_prev² + d²)/(2R²))(G(theta_prev) - G(theta)), \
                      d_prev the distance of the last sample read before it (0 for the first), G(t) = (-cos(2t - n) \
                      + cos n + 2t sin n) / 4, n the signed angle of the normal projected into the \
                      slice; the first horizon is the tangent plane; samples at \
                      d >= R, off-screen or on background are skipped; occlusion = 2 / directions * \
                      sum over directions of |projected normal| * that",
        "output": "clamp(1 - intensity * occlusion, 0, 1)",
    })
}

/// The loop-bound defines of both horizon shaders (`hbao.frag`, HBAO+'s `hbao_layer.frag`).
/// `full_res_first_step`: HBAO+ reads its first step from the full-resolution depth, the rest
/// on its slice; HBAO reads every step from its one grid, the full-resolution depth.
pub fn horizon_defines(a: &AoParams, full_res_first_step: bool) -> [(&'static str, String); 4] {
    let first = if full_res_first_step { "1" } else { "0" };
    [
        ("DIRECTIONS", a.hbao_directions.to_string()),
        ("STEPS", a.hbao_steps.to_string()),
        ("FULL_RES_FIRST_STEP", first.to_string()),
        ("FIRST_GRID_STEP", first.to_string()),
    ]
}

/// The projection and horizon-method uniforms both horizon shaders read, in the order they
/// are set: `uProjInfo`, `uParams` (radius, angle bias sine, intensity, far), `uRadiusToScreen`.
pub fn horizon_uniforms(a: &AoParams, view: &ViewUniforms) -> [(&'static str, Uniform); 3] {
    [
        ("uProjInfo", Uniform::Vec4(view.proj_info)),
        (
            "uParams",
            Uniform::Vec4([a.radius, a.bias, a.intensity, view.far]),
        ),
        ("uRadiusToScreen", Uniform::Float(view.radius_to_screen)),
    ]
}

impl HbaoPass {
    pub fn new(
        gpu: &mut dyn Gpu,
        storage: Storage,
        params: &AoParams,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        let tables = AoTables::new(params);
        let jitter = table_texture(
            gpu,
            &storage,
            &tables,
            AoTables::jitter_f32,
            AoTables::jitter_rgba8,
        )?;
        let program =
            fullscreen_program(gpu, &storage, "hbao.frag", &horizon_defines(params, false))?;
        let output = gpu.create_target(width, height, &[storage.ao], false)?;
        Ok(HbaoPass {
            program,
            jitter,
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
        view: &ViewUniforms,
    ) -> Result<()> {
        let [proj_info, params, radius_to_screen] = horizon_uniforms(&self.params, view);
        draw_fullscreen_pass(
            gpu,
            &self.output,
            &self.program,
            &[("uDepth", depth), ("uJitter", self.jitter)],
            &[
                ("uSize", Uniform::Vec4(view.size)),
                proj_info,
                params,
                radius_to_screen,
            ],
        )
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        gpu.delete_texture(self.jitter);
        gpu.delete_target(self.output);
        gpu.delete_program(self.program);
    }

    pub fn record(&self) -> PassRecord {
        let a = &self.params;
        let s = &self.storage;
        let fallbacks = [
            s.loop_bounds(&format!(
                "DIRECTIONS = {}, STEPS = {}",
                a.hbao_directions, a.hbao_steps
            )),
            s.texel_reads(),
            s.tables("jitter"),
        ];
        let mut params = horizon_json(a);
        params["jitter"] = json!("4x4 texture read at gl_FragCoord mod 4");
        params["tables"] = self.tables.jitter_json();
        params["storage"] = self.storage.json();
        PassRecord {
            pass: PassId::Hbao,
            fallbacks: fallbacks.into_iter().flatten().collect(),
            params,
        }
    }
}
