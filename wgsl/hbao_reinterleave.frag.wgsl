// HBAO+ reinterleave (interleave.wgsl): full-resolution pixel p reads its slice's layer of the
// result array, textureLoad: all 16 slices in one pass, so uFirstSlice is 0 and uQuarterSize
// unused (glsl_es2's texture2D over groups of separate textures needs both).
//
// PORT ADDITION, not in glsl_gl4/hbao_reinterleave.frag: uSize (full resolution, (w, h, 1/w,
// 1/h), as the deinterleave's), the last member. The y-up pixel needs the output's height, and
// nothing the GLSL declares gives it: uQuarterSize.y and the array's height are ceil(h / 4),
// which fixes h only to within 3 rows, and h mod 4 decides each pixel's slice. The webgpu pass
// must set it (gl4's pass does not).

struct FragmentUniforms {
    uQuarterSize: vec4f,
    uFirstSlice: f32,
    uSize: vec4f,          // port addition: full resolution (w, h, 1/w, 1/h), see above
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uResults: texture_2d_array<f32>;

#include "texel.wgsl"
#include "interleave.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let pix = yUpPixel(pos, u.uSize.y);
    let texel = vec2i(sliceTexel(pix));
    return vec4f(loadUpLayer(uResults, texel, i32(sliceOf(pix))).x);
}
