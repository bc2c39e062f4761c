//! The native backend's webgpu side: WGSL programs on the OpenGL 4.5 context and WebGPU's
//! limits. Each stage is validated and translated by naga ([`crate::webgpu::program`]); a pass's
//! uniforms land in the stage's uniform buffer (one bind group a stage: @group(0) vertex,
//! @group(1) fragment, each a GL uniform-buffer binding), uploaded before a draw when changed,
//! as a WebGPU port writes its uniform buffers with `queue.writeBuffer` and binds its groups.
//! Images come back and data textures go up with their rows reversed (module doc of
//! [`crate::webgpu::program`]: a WGSL pass stores row 0 at the top).

use std::collections::HashMap;

use anyhow::{anyhow, bail, Result};
use glow::HasContext;

use super::native::NativeGpu;
use super::{shaders, ColorFormat, Program, ShaderSource, Uniform};
use crate::render::Gpu;
use crate::webgpu::program::{translate, Bindings, StageGlsl};
use crate::webgpu::tier::{WebgpuTier, LIMIT};

/// A linked WGSL program: its bindings and one GL buffer per uniform buffer.
struct WgslProgram {
    bindings: Bindings,
    buffers: Vec<glow::NativeBuffer>,
}

/// What the backend keeps for webgpu.
pub struct WebgpuState {
    pub tier: WebgpuTier,
    programs: HashMap<glow::NativeProgram, WgslProgram>,
    current: Option<glow::NativeProgram>,
}

impl WebgpuState {
    pub fn new(tier: WebgpuTier) -> WebgpuState {
        WebgpuState {
            tier,
            programs: HashMap::new(),
            current: None,
        }
    }
}

/// A refusal past one of the tier's limits.
pub fn refusal(tier: &WebgpuTier, message: &str) -> anyhow::Error {
    anyhow!("webgpu: {message} (tier `{}`) [rule: {LIMIT}]", tier.name)
}

/// Bytes a sample of `format` costs in a render pass (WebGPU's "render target pixel byte
/// cost"; every format here is 4-byte aligned).
fn bytes_per_sample(format: ColorFormat) -> u32 {
    match format {
        ColorFormat::Rgba8 | ColorFormat::R32F => 4,
        ColorFormat::RgbaF32 => 16,
    }
}

/// Refuse colour attachments past maxColorAttachments or maxColorAttachmentBytesPerSample.
pub fn check_attachments(tier: &WebgpuTier, formats: &[ColorFormat]) -> Result<()> {
    if formats.len() as u32 > tier.max_color_attachments {
        return Err(refusal(
            tier,
            &format!(
                "{} colour attachments in one render pass: maxColorAttachments is {}",
                formats.len(),
                tier.max_color_attachments
            ),
        ));
    }
    let bytes: u32 = formats.iter().map(|&f| bytes_per_sample(f)).sum();
    if bytes > tier.max_color_attachment_bytes_per_sample {
        return Err(refusal(
            tier,
            &format!(
                "colour attachments {formats:?} cost {bytes} bytes a sample: \
                 maxColorAttachmentBytesPerSample is {}",
                tier.max_color_attachment_bytes_per_sample
            ),
        ));
    }
    Ok(())
}

/// Refuse a texture past maxTextureDimension2D or maxTextureArrayLayers.
pub fn check_texture(tier: &WebgpuTier, width: u32, height: u32, layers: u32) -> Result<()> {
    let max = tier.max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(refusal(
            tier,
            &format!("a {width}x{height} texture is outside 1..=maxTextureDimension2D {max}"),
        ));
    }
    if layers > tier.max_texture_array_layers {
        return Err(refusal(
            tier,
            &format!(
                "a texture array of {layers} layers: maxTextureArrayLayers is {}",
                tier.max_texture_array_layers
            ),
        ));
    }
    Ok(())
}

/// Refuse a compute dispatch past the tier's workgroup and storage-buffer limits: a workgroup
/// of `workgroup_size` invocations (along x), `workgroups` of them along x, and storage buffers
/// of `storage_bytes` each bound to the stage.
pub fn check_compute(
    tier: &WebgpuTier,
    workgroup_size: u32,
    workgroups: u64,
    storage_bytes: &[u64],
) -> Result<()> {
    if workgroup_size > tier.max_compute_workgroup_size_x
        || workgroup_size > tier.max_compute_invocations_per_workgroup
    {
        return Err(refusal(
            tier,
            &format!(
                "@workgroup_size({workgroup_size}): maxComputeWorkgroupSizeX is {}, \
                 maxComputeInvocationsPerWorkgroup {}",
                tier.max_compute_workgroup_size_x, tier.max_compute_invocations_per_workgroup
            ),
        ));
    }
    let most = tier.max_compute_workgroups_per_dimension;
    if workgroups == 0 || workgroups > u64::from(most) {
        return Err(refusal(
            tier,
            &format!(
                "a dispatch of {workgroups} workgroups is outside \
                 1..=maxComputeWorkgroupsPerDimension {most}"
            ),
        ));
    }
    if storage_bytes.len() > tier.max_storage_buffers_per_shader_stage as usize {
        return Err(refusal(
            tier,
            &format!(
                "{} storage buffers in the compute stage: maxStorageBuffersPerShaderStage is {}",
                storage_bytes.len(),
                tier.max_storage_buffers_per_shader_stage
            ),
        ));
    }
    for (binding, &bytes) in storage_bytes.iter().enumerate() {
        if bytes > u64::from(tier.max_storage_buffer_binding_size) {
            return Err(refusal(
                tier,
                &format!(
                    "the storage buffer at @binding({binding}) holds {bytes} bytes: \
                     maxStorageBufferBindingSize is {}",
                    tier.max_storage_buffer_binding_size
                ),
            ));
        }
    }
    Ok(())
}

/// Refuse a stage past the tier's binding limits.
fn check_stage(tier: &WebgpuTier, stage: &StageGlsl) -> Result<()> {
    let label = &stage.source.label;
    if let Some(g) = stage.groups.iter().find(|&&g| g >= tier.max_bind_groups) {
        return Err(refusal(
            tier,
            &format!(
                "{label}: @group({g}): maxBindGroups is {}",
                tier.max_bind_groups
            ),
        ));
    }
    if stage.textures.len() as u32 > tier.max_sampled_textures_per_shader_stage {
        return Err(refusal(
            tier,
            &format!(
                "{label}: {} textures: maxSampledTexturesPerShaderStage is {}",
                stage.textures.len(),
                tier.max_sampled_textures_per_shader_stage
            ),
        ));
    }
    if stage.uniform_buffers.len() as u32 > tier.max_uniform_buffers_per_shader_stage {
        return Err(refusal(
            tier,
            &format!(
                "{label}: {} uniform buffers: maxUniformBuffersPerShaderStage is {}",
                stage.uniform_buffers.len(),
                tier.max_uniform_buffers_per_shader_stage
            ),
        ));
    }
    for b in &stage.uniform_buffers {
        if b.size > tier.max_uniform_buffer_binding_size {
            return Err(refusal(
                tier,
                &format!(
                    "{label}: uniform buffer `{}` of {} bytes: maxUniformBufferBindingSize is {}",
                    b.wgsl_name, b.size, tier.max_uniform_buffer_binding_size
                ),
            ));
        }
    }
    Ok(())
}

impl NativeGpu {
    /// Link WGSL entry files `vertex` and `fragment` (names as the passes give them, e.g.
    /// `fullscreen.vert`) with the pass's `constants` as pipeline constants: each stage gets those
    /// its module declares, and one neither declares is an error (WebGPU refuses a constant that
    /// names no override).
    pub(super) fn link_wgsl_files(
        &mut self,
        vertex: &str,
        fragment: &str,
        attributes: &[&str],
        constants: &[(&str, String)],
    ) -> Result<Program> {
        let vs = shaders::load(self.profile(), vertex, &[])?;
        let fs = shaders::load(self.profile(), fragment, &[])?;
        self.link_wgsl(&vs, &fs, attributes, constants)
    }

    /// [`NativeGpu::link_wgsl_files`] of expanded WGSL sources.
    pub(super) fn link_wgsl(
        &mut self,
        vertex: &ShaderSource,
        fragment: &ShaderSource,
        attributes: &[&str],
        constants: &[(&str, String)],
    ) -> Result<Program> {
        let tier = self.webgpu_tier().expect("a webgpu backend").clone();
        let vs = translate(vertex, naga::ShaderStage::Vertex, "vs_main", constants)?;
        let fs = translate(fragment, naga::ShaderStage::Fragment, "fs_main", constants)?;
        for (name, value) in constants {
            if !vs.constants.iter().chain(&fs.constants).any(|c| c == name) {
                bail!(
                    "{} + {}: the pass sets the constant {name} = {value}, and neither stage \
                     declares `override {name}` [rule: WebGPU § 10.1.2, a pipeline constant \
                     must name an override of the stage's module]",
                    vertex.label,
                    fragment.label
                );
            }
        }
        check_stage(&tier, &vs)?;
        check_stage(&tier, &fs)?;
        let bindings = Bindings::of(&[&vs, &fs])?;
        let program = self.link(
            &[
                (glow::VERTEX_SHADER, &vs.source),
                (glow::FRAGMENT_SHADER, &fs.source),
            ],
            attributes,
            &[],
        )?;
        let gl = self.gl();
        let mut buffers = Vec::new();
        for data in &bindings.data {
            unsafe {
                let buffer = gl
                    .create_buffer()
                    .map_err(|e| anyhow!("glGenBuffers: {e}"))?;
                gl.bind_buffer(glow::UNIFORM_BUFFER, Some(buffer));
                gl.buffer_data_size(glow::UNIFORM_BUFFER, data.len() as i32, glow::DYNAMIC_DRAW);
                buffers.push(buffer);
            }
        }
        let state = self.webgpu_state().expect("a webgpu backend");
        state
            .programs
            .insert(program.raw, WgslProgram { bindings, buffers });
        Ok(program)
    }

    /// `use_program`'s webgpu bookkeeping: the program whose buffers the next draw binds.
    pub(super) fn wgsl_use(&mut self, program: &Program) {
        if let Some(state) = self.webgpu_state() {
            state.current = Some(program.raw);
        }
    }

    /// A pass's `set_uniform` on a WGSL program.
    pub(super) fn wgsl_set_uniform(
        &mut self,
        program: &Program,
        name: &str,
        value: Uniform,
    ) -> Result<()> {
        let state = self.webgpu_state().expect("a webgpu backend");
        let Some(p) = state.programs.get_mut(&program.raw) else {
            bail!("uniform `{name}`: not a program of this backend");
        };
        let sampler = p.bindings.set(name, value)?.map(str::to_string);
        if let (Some(sampler), Uniform::Int(unit)) = (sampler, value) {
            let gl = self.gl();
            unsafe {
                let loc = gl.get_uniform_location(program.raw, &sampler);
                gl.uniform_1_i32(loc.as_ref(), unit);
            }
        }
        Ok(())
    }

    /// Before a draw: upload the current WGSL program's changed uniform buffers and bind its
    /// groups.
    pub(super) fn wgsl_flush(&mut self) {
        let gl = self.gl_arc();
        let Some(state) = self.webgpu_state() else {
            return;
        };
        let Some(p) = state.current.and_then(|c| state.programs.get_mut(&c)) else {
            return;
        };
        for (i, buffer) in p.buffers.iter().enumerate() {
            let group = p.bindings.buffers[i].group;
            unsafe {
                gl.bind_buffer(glow::UNIFORM_BUFFER, Some(*buffer));
                if p.bindings.dirty[i] {
                    gl.buffer_sub_data_u8_slice(glow::UNIFORM_BUFFER, 0, &p.bindings.data[i]);
                    p.bindings.dirty[i] = false;
                }
                gl.bind_buffer_base(glow::UNIFORM_BUFFER, group, Some(*buffer));
            }
        }
    }

    /// `delete_program`'s webgpu part: the program's uniform buffers.
    pub(super) fn wgsl_delete(&mut self, program: &Program) {
        let gl = self.gl_arc();
        let Some(state) = self.webgpu_state() else {
            return;
        };
        if state.current == Some(program.raw) {
            state.current = None;
        }
        if let Some(p) = state.programs.remove(&program.raw) {
            for b in p.buffers {
                unsafe { gl.delete_buffer(b) };
            }
        }
    }
}

/// `rows` rows of `row_bytes` bytes each in the other order (top-down ↔ bottom-up).
pub fn flip_rows<T: Copy>(data: &mut [T], row_len: usize) {
    if row_len == 0 {
        return;
    }
    let rows = data.len() / row_len;
    for r in 0..rows / 2 {
        let (top, bottom) = data.split_at_mut((rows - 1 - r) * row_len);
        top[r * row_len..(r + 1) * row_len].swap_with_slice(&mut bottom[..row_len]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_flip_in_place() {
        let mut v = [1, 2, 3, 4, 5, 6];
        flip_rows(&mut v, 2);
        assert_eq!(v, [5, 6, 3, 4, 1, 2]);
        let mut w = [1, 2, 3, 4];
        flip_rows(&mut w, 2);
        assert_eq!(w, [3, 4, 1, 2]);
    }

    #[test]
    fn attachments_past_the_bytes_per_sample_limit_are_refused_with_the_rule() {
        let tier = WebgpuTier::default_tier();
        assert!(check_attachments(&tier, &[ColorFormat::R32F; 8]).is_ok());
        let e = check_attachments(&tier, &[ColorFormat::RgbaF32; 3]).unwrap_err();
        let text = format!("{e}");
        assert!(
            text.contains("maxColorAttachmentBytesPerSample is 32"),
            "{text}"
        );
        assert!(text.contains("webgpu-limit"), "{text}");
        let e = check_texture(&tier, 8193, 16, 1).unwrap_err();
        assert!(format!("{e}").contains("maxTextureDimension2D 8192"), "{e}");
    }

    #[test]
    fn a_dispatch_past_the_workgroup_or_storage_limits_is_refused_with_the_rule() {
        let tier = WebgpuTier::default_tier();
        assert!(check_compute(&tier, 64, 65535, &[1 << 27; 3]).is_ok());
        for (size, groups, bytes, named) in [
            (512, 1, 4, "maxComputeWorkgroupSizeX is 256"),
            (64, 65536, 4, "maxComputeWorkgroupsPerDimension 65535"),
            (64, 0, 4, "a dispatch of 0 workgroups"),
            (
                64,
                1,
                (1 << 27) + 4,
                "maxStorageBufferBindingSize is 134217728",
            ),
        ] {
            let e = check_compute(&tier, size, groups, &[4, bytes]).unwrap_err();
            let text = format!("{e}");
            assert!(
                text.contains(named) && text.contains("webgpu-limit"),
                "{text}"
            );
        }
        let e = check_compute(&tier, 64, 1, &[4; 9]).unwrap_err();
        assert!(format!("{e}").contains("maxStorageBuffersPerShaderStage is 8"));
    }
}
