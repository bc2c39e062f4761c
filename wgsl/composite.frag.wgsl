// Composite: the shade pass's lighting (lighting.wgsl) times the blurred AO, textureLoad.
// WebGPU's G-buffer is float (gbuffer.wgsl); the thesis' doubled composite is gl4's and
// webgl1's fault only.
// The pixel is made y up from uSize.y, the height of the output (texel.wgsl).

struct FragmentUniforms {
    uSize: vec4f,          // (w, h, 1/w, 1/h): glsl_es2's texture2D needs it; here the y flip
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uGBuffer: texture_2d<f32>;
@group(1) @binding(2) var uAo: texture_2d<f32>;

#include "texel.wgsl"
#include "gbuffer.wgsl"
#include "lighting.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let p = vec2i(yUpPixel(pos, u.uSize.y));
    let g = loadUp(uGBuffer, p);
    if (!gbufferCovered(g)) {
        return vec4f(kBackground, 1.0);
    }
    let ao = loadUp(uAo, p).x;
    return vec4f(lit(gbufferNormal(g)) * ao, 1.0);
}
