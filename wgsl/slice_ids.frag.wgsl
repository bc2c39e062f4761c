// Test source for the HBAO+ interleave check: each pixel holds its own slice id
// (interleave.wgsl) in the linear-depth format (R32F).
//
// PORT ADDITION, not in glsl_gl4/slice_ids.frag (which has no uniforms): uSize (full
// resolution, (w, h, 1/w, 1/h)). The y-up pixel needs the output's height, h mod 4 decides
// each pixel's slice, and the pass binds nothing else that gives it. The webgpu pass must set it.

struct FragmentUniforms {
    uSize: vec4f,          // port addition: the output's (w, h, 1/w, 1/h), see above
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;

#include "texel.wgsl"
#include "interleave.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    return vec4f(sliceOf(yUpPixel(pos, u.uSize.y)));
}
