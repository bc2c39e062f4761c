// HBAO+ interleave check (interleave.wgsl), in place of the per-slice AO: slice uLayer writes
// uLayer / 255 where its deinterleaved texel holds its id, 1.0 where not.
// The output is one quarter-resolution layer: the texel is made y up from uQuarterSize.y, its
// height (texel.wgsl).

struct FragmentUniforms {
    uLayer: f32,
    uQuarterSize: vec4f,   // (qw, qh, 1/qw, 1/qh): glsl_es2's texture2D needs it; here the y flip
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uSliceDepth: texture_2d_array<f32>;

#include "texel.wgsl"
#include "interleave.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let q = vec2i(yUpPixel(pos, u.uQuarterSize.y));
    let id = loadUpLayer(uSliceDepth, q, i32(u.uLayer)).x;
    return vec4f(sliceCheck(id, u.uLayer));
}
