//! The plain shading pass: a directional light from the G-buffer's normals, into an RGBA8
//! target. The final image of scenes without AO.

use super::ao::size_vec4;
use super::geometry::{GBufferLayout, GeometryPass};
use super::{PassId, PassRecord};
use crate::render::{ColorFormat, Gpu, Program, Target, Uniform, FULLSCREEN_ATTRIBUTES};
use anyhow::{bail, Result};
use serde_json::json;

pub struct ShadePass {
    program: Program,
    /// The G-buffer layout the program reads: RGBA8 normals, or float.
    packed_normals: bool,
    pub output: Target,
}

impl ShadePass {
    /// The program reads the G-buffer layout [`GeometryPass::new`] picks from the same
    /// capability query (float targets or not).
    pub fn new(gpu: &mut dyn Gpu, width: u32, height: u32) -> Result<ShadePass> {
        let packed_normals = !gpu.float_targets();
        // The WGSL pass has one G-buffer layout (float: wgsl/gbuffer.wgsl), nothing to choose.
        let defines = if gpu.shader_variants() {
            vec![("PACKED_NORMALS", u8::from(packed_normals).to_string())]
        } else {
            vec![]
        };
        let program = gpu.program_with_defines(
            "fullscreen.vert",
            "shade.frag",
            &FULLSCREEN_ATTRIBUTES,
            &defines,
        )?;
        let output = gpu.create_target(width, height, &[ColorFormat::Rgba8], false)?;
        Ok(ShadePass {
            program,
            packed_normals,
            output,
        })
    }

    pub fn record(&self) -> PassRecord {
        PassRecord {
            pass: PassId::Shade,
            fallbacks: vec![],
            params: json!({
                "light_dir_view": [0.3, 0.5, 0.8],
                "albedo": [0.80, 0.78, 0.74],
                "ambient": 0.25,
                "diffuse": 0.75,
                "background": [0.08, 0.09, 0.11],
            }),
        }
    }

    pub fn draw(&self, gpu: &mut dyn Gpu, geometry: &GeometryPass) -> Result<()> {
        if (geometry.layout == GBufferLayout::Rgba8Packed) != self.packed_normals {
            bail!(
                "shade: the G-buffer layout ({:?}) is not the one this profile's capabilities \
                 gave the shade program (packed normals: {})",
                geometry.layout,
                self.packed_normals
            );
        }
        gpu.bind_target(&self.output)?;
        gpu.use_program(&self.program);
        gpu.bind_texture(0, geometry.gbuffer.colors[0].0)?;
        let p = &self.program;
        gpu.set_uniform(p, "uGBuffer", Uniform::Int(0))?;
        let size = size_vec4(self.output.width, self.output.height);
        gpu.set_uniform(p, "uSize", Uniform::Vec4(size))?;
        gpu.draw_fullscreen()
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        gpu.delete_target(self.output);
        gpu.delete_program(self.program);
    }
}
