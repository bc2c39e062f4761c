//! HBAO (Bavoil & Sainz 2008, the structure of nvpro-samples gl_ssao's "classic" HBAO):
//! [`AoParams::hbao_directions`] image-space directions rotated per pixel by the 4×4 jitter,
//! [`AoParams::hbao_steps`] steps each over the projected radius, normals reconstructed from
//! depth. Along a direction the horizon rises; a rise of the (biased) horizon sine from h to e
//! by a sample at distance d adds W(d)·(e² − h²): the cosine-weighted obscurance of that slice,
//! so the mean over directions estimates the same quantity as SSAO and the ray-traced ground
//! truth. Math: `glsl_gl4/hbao.frag` = `glsl_es2/hbao.frag`.

use super::tables::AoTables;
use super::{set_uniforms, AoParams, Storage, ViewUniforms};
use crate::passes::PassRecord;
use crate::profile::ProfileKind;
use crate::render::{DataTexels, Gpu, Program, Target, Uniform, FULLSCREEN_ATTRIBUTES};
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
        "intensity": a.intensity,
        "seed": a.seed,
        "radius_pixels": "R * height * P[1][1] / (2 * depth)",
        "step": "radius_pixels / (steps + 1), first sample at jitter.r * step + 1 pixel, \
                 snapped with floor(x + 0.5)",
        "normals": "reconstructed from depth (nearer of the two one-pixel differences per axis)",
        "occlusion": "per direction: each rise of the biased horizon sine ((sin - bias) / (1 - bias)) \
                      from h to e adds (1 - d²/R²)(e² - h²); samples at d >= R, off-screen or on \
                      background are skipped; mean over directions",
        "output": "clamp(1 - intensity * occlusion, 0, 1)",
    })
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
        let jitter = if storage.data_float {
            let (w, h, v) = tables.jitter_f32();
            gpu.create_data_texture(w, h, DataTexels::RgbaF32(&v))?
        } else {
            let (w, h, v) = tables.jitter_rgba8();
            gpu.create_data_texture(w, h, DataTexels::Rgba8(&v))?
        };
        let mut defines = storage.defines();
        defines.push(("DIRECTIONS", params.hbao_directions.to_string()));
        defines.push(("STEPS", params.hbao_steps.to_string()));
        let program = gpu.program_with_defines(
            "fullscreen.vert",
            "hbao.frag",
            &FULLSCREEN_ATTRIBUTES,
            &defines,
        )?;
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
        gpu.bind_target(&self.output)?;
        gpu.use_program(&self.program);
        gpu.bind_texture(0, depth)?;
        gpu.bind_texture(1, self.jitter)?;
        let a = &self.params;
        set_uniforms(
            gpu,
            &self.program,
            &[
                ("uDepth", Uniform::Int(0)),
                ("uJitter", Uniform::Int(1)),
                ("uSize", Uniform::Vec4(view.size)),
                ("uProjInfo", Uniform::Vec4(view.proj_info)),
                (
                    "uParams",
                    Uniform::Vec4([a.radius, a.bias, a.intensity, view.far]),
                ),
                ("uRadiusToScreen", Uniform::Float(view.radius_to_screen)),
            ],
        )?;
        gpu.draw_fullscreen()
    }

    pub fn record(&self) -> PassRecord {
        let a = &self.params;
        let fallback = (self.storage.profile == ProfileKind::Webgl1).then(|| {
            format!(
                "WebGL 1: constant loop bounds (DIRECTIONS = {}, STEPS = {} as #defines), \
                 texture2D at texel centres (NEAREST) instead of texelFetch, floor(x + 0.5) for \
                 round (gl4 uses the same); jitter in {}",
                a.hbao_directions,
                a.hbao_steps,
                self.storage.tables_description()
            )
        });
        let mut params = horizon_json(a);
        params["jitter"] = json!("4x4 texture read at gl_FragCoord mod 4");
        params["tables"] = self.tables.jitter_json();
        params["storage"] = self.storage.json();
        PassRecord {
            pass: "hbao",
            fallback,
            params,
        }
    }
}
