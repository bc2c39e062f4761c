// Plain shading from the G-buffer (lighting.wgsl), textureLoad.
// WebGPU's G-buffer is float (gbuffer.wgsl).
// The pixel is made y up from uSize.y, the height of the output (texel.wgsl).

struct FragmentUniforms {
    uSize: vec4f,          // (w, h, 1/w, 1/h): glsl_es2's texture2D needs it; here the y flip
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uGBuffer: texture_2d<f32>;

#include "texel.wgsl"
#include "gbuffer.wgsl"
#include "lighting.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let pix = yUpPixel(pos, u.uSize.y);
    let g = loadUp(uGBuffer, vec2i(pix));
    if (!gbufferCovered(g)) {
        return vec4f(kBackground, 1.0);
    }
    return vec4f(lit(gbufferNormal(g)), 1.0);
}
