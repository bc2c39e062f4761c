// Linearize depth (AO): the G-buffer's linear view depth (.w) into an R32F target, textureLoad.
// Depth 0 marks background. The pixel is made y up from uSize.y, the height of the output
// (texel.wgsl).

struct FragmentUniforms {
    uSize: vec4f,          // (w, h, 1/w, 1/h): glsl_es2's texture2D needs it; here the y flip
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uSource: texture_2d<f32>;  // the float G-buffer

#include "texel.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let pix = yUpPixel(pos, u.uSize.y);
    return vec4f(loadUp(uSource, vec2i(pix)).w);
}
