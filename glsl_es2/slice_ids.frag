#version 100
// Test source for the HBAO+ interleave check: each pixel holds its own slice id
// (glsl_shared/interleave.glsl) in .x: as a float (PACKED_DEPTH 0) or as id / 255 (RGBA8).
// Defines: PACKED_DEPTH.
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant.
#ifndef PACKED_DEPTH
#define PACKED_DEPTH 1
#endif
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
// The output's size, unused here: declared for the WGSL port (wgsl/slice_ids.frag.wgsl), which
// needs the height to turn WebGPU's y-down position into the y-up pixel.
uniform vec4 uSize;

#include "interleave.glsl"

void main() {
    float k = sliceOf(floor(gl_FragCoord.xy));
#if PACKED_DEPTH
    gl_FragColor = vec4(k / 255.0, 0.0, 0.0, 1.0);
#else
    gl_FragColor = vec4(k, 0.0, 0.0, 1.0);
#endif
}
