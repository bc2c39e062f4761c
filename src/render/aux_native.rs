//! The native backend's side of the resources the AO passes added to [`super::Gpu`]: texture
//! arrays and framebuffers on their layers (`glFramebufferTextureLayer`, in OpenGL 4.5 and
//! OpenGL ES 3.0 alike), small data textures. On webgl2 the limits are the tier's too.

use super::native::NativeGpu;
use super::recorded_gl::RecordedGl;
use super::{ColorFormat, DataTexels, Gpu, LayerTarget, TextureArray};
use anyhow::{anyhow, bail, Result};
use glow::HasContext;

pub(super) fn get_u32(gpu: &NativeGpu, pname: u32) -> u32 {
    unsafe { gpu.gl().get_parameter_i32(pname) }.max(0) as u32
}

pub(super) fn internal_format(format: ColorFormat) -> u32 {
    match format {
        ColorFormat::Rgba8 => glow::RGBA8,
        ColorFormat::RgbaF32 => glow::RGBA32F,
        ColorFormat::R32F => glow::R32F,
    }
}

pub(super) fn nearest_clamped(gl: &RecordedGl, target: u32) {
    for (p, v) in [
        (glow::TEXTURE_MIN_FILTER, glow::NEAREST),
        (glow::TEXTURE_MAG_FILTER, glow::NEAREST),
        (glow::TEXTURE_WRAP_S, glow::CLAMP_TO_EDGE),
        (glow::TEXTURE_WRAP_T, glow::CLAMP_TO_EDGE),
    ] {
        unsafe { gl.tex_parameter_i32(target, p, v as i32) };
    }
}

pub(super) fn create_texture_array(
    gpu: &mut NativeGpu,
    width: u32,
    height: u32,
    layers: u32,
    format: ColorFormat,
) -> Result<TextureArray> {
    let max = gpu.max_texture_size();
    let max_layers = gpu.max_array_texture_layers();
    if width == 0 || height == 0 || width > max || height > max {
        return Err(gpu.beyond_limit(format!(
            "a {width}x{height} texture array is outside 1..=GL_MAX_TEXTURE_SIZE {max}"
        )));
    }
    if layers == 0 || layers > max_layers {
        return Err(gpu.beyond_limit(format!(
            "{layers} layers is outside 1..=GL_MAX_ARRAY_TEXTURE_LAYERS {max_layers}"
        )));
    }
    if let Some(tier) = gpu.webgpu_tier() {
        super::webgpu_native::check_texture(tier, width, height, layers)?;
    }
    let gl = gpu.recorded_gl();
    unsafe {
        let texture = gl
            .create_texture()
            .map_err(|e| anyhow!("glGenTextures: {e}"))?;
        gl.bind_texture(glow::TEXTURE_2D_ARRAY, Some(texture));
        gl.tex_storage_3d(
            glow::TEXTURE_2D_ARRAY,
            1,
            internal_format(format),
            width as i32,
            height as i32,
            layers as i32,
        );
        nearest_clamped(gl, glow::TEXTURE_2D_ARRAY);
        gl.bind_texture(glow::TEXTURE_2D_ARRAY, None);
        Ok(TextureArray {
            texture,
            width,
            height,
            layers,
            format,
        })
    }
}

pub(super) fn create_layer_target(
    gpu: &mut NativeGpu,
    array: &TextureArray,
    first_layer: u32,
    count: u32,
) -> Result<LayerTarget> {
    gpu.check_attachments(count as usize)?;
    gpu.check_renderable(array.format, "a texture array's layer target")?;
    if let Some(tier) = gpu.webgpu_tier() {
        super::webgpu_native::check_attachments(tier, &vec![array.format; count as usize])?;
    }
    if first_layer + count > array.layers {
        bail!(
            "{}: layers {first_layer}..{} are outside the {}-layer array",
            gpu.profile(),
            first_layer + count,
            array.layers
        );
    }
    let gl = gpu.recorded_gl();
    unsafe {
        let framebuffer = gl
            .create_framebuffer()
            .map_err(|e| anyhow!("glGenFramebuffers: {e}"))?;
        gl.bind_framebuffer(glow::FRAMEBUFFER, Some(framebuffer));
        let mut draw_buffers = Vec::new();
        for i in 0..count {
            let attachment = glow::COLOR_ATTACHMENT0 + i;
            gl.framebuffer_texture_layer(
                glow::FRAMEBUFFER,
                attachment,
                Some(array.texture),
                0,
                (first_layer + i) as i32,
            );
            draw_buffers.push(attachment);
        }
        gl.draw_buffers(&draw_buffers);
        let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
        if status != glow::FRAMEBUFFER_COMPLETE {
            bail!("layer framebuffer incomplete (status 0x{status:04X})");
        }
        Ok(LayerTarget {
            framebuffer,
            first_layer,
            count,
            width: array.width,
            height: array.height,
        })
    }
}

pub(super) fn bind_layer_target(gpu: &mut NativeGpu, target: &LayerTarget) -> Result<()> {
    let gl = gpu.recorded_gl();
    unsafe {
        gl.bind_framebuffer(glow::FRAMEBUFFER, Some(target.framebuffer));
        gl.viewport(0, 0, target.width as i32, target.height as i32);
    }
    Ok(())
}

pub(super) fn bind_texture_array(
    gpu: &mut NativeGpu,
    unit: u32,
    array: &TextureArray,
) -> Result<()> {
    let gl = gpu.recorded_gl();
    unsafe {
        gl.active_texture(glow::TEXTURE0 + unit);
        gl.bind_texture(glow::TEXTURE_2D_ARRAY, Some(array.texture));
    }
    Ok(())
}

pub(super) fn create_data_texture(
    gpu: &mut NativeGpu,
    width: u32,
    height: u32,
    texels: DataTexels<'_>,
) -> Result<glow::NativeTexture> {
    // On webgpu too the rows go up as given: a data table is addressed by its rows as uploaded
    // (wgsl/texel.wgsl, loadTable), not as an image.
    let (bytes, float) = texels.bytes(gpu.profile().name(), width, height)?;
    let (internal, ty) = if float {
        (glow::RGBA32F, glow::FLOAT)
    } else {
        (glow::RGBA8, glow::UNSIGNED_BYTE)
    };
    let gl = gpu.recorded_gl();
    unsafe {
        let texture = gl
            .create_texture()
            .map_err(|e| anyhow!("glGenTextures: {e}"))?;
        gl.active_texture(glow::TEXTURE0);
        gl.bind_texture(glow::TEXTURE_2D, Some(texture));
        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 4);
        gl.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            internal as i32,
            width as i32,
            height as i32,
            0,
            glow::RGBA,
            ty,
            Some(&bytes),
        );
        nearest_clamped(gl, glow::TEXTURE_2D);
        Ok(texture)
    }
}
