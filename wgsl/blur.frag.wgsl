// Cross-bilateral blur, one direction (blur.wgsl), textureLoad.
// Overrides: BLUR_RADIUS.
// Defaults when the pipeline sets no constants: the AoParams defaults.
// The pixel is made y up from uSize.y, the height of the output (texel.wgsl).

override BLUR_RADIUS: i32 = 4;

struct FragmentUniforms {
    uSize: vec4f,
    uDirection: vec2f,     // (1, 0) or (0, 1)
    uBlur: vec2f,          // (sharpness, far)
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uAo: texture_2d<f32>;
@group(1) @binding(2) var uDepth: texture_2d<f32>;  // R32F linear depth

#include "texel.wgsl"

fn depthAt(pix: vec2f) -> f32 {
    return loadUp(uDepth, vec2i(pix)).x;
}

fn aoAt(pix: vec2f) -> f32 {
    return loadUp(uAo, vec2i(pix)).x;
}

#include "blur.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let pix = yUpPixel(pos, u.uSize.y);
    return vec4f(bilateralBlur(pix, u.uDirection, u.uSize, u.uBlur.x));
}
