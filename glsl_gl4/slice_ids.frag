#version 450 core
// Test source for the HBAO+ interleave check: each pixel holds its own slice id
// (glsl_shared/interleave.glsl) in the linear-depth format (R32F).
// The output's size, unused here: declared for the WGSL port (wgsl/slice_ids.frag.wgsl), which
// needs the height to turn WebGPU's y-down position into the y-up pixel.
uniform vec4 uSize;
out vec4 oId;

#include "interleave.glsl"

void main() {
    oId = vec4(sliceOf(floor(gl_FragCoord.xy)));
}
