#version 450 core
// HBAO+ reinterleave (glsl_shared/interleave.glsl): full-resolution pixel p reads its slice's
// layer of the result array, texelFetch: all 16 slices in one pass, so uFirstSlice is 0 and
// uQuarterSize unused (glsl_es2's texture2D over groups of separate textures needs both).
uniform sampler2DArray uResults;
uniform vec4 uQuarterSize;
uniform float uFirstSlice;
// The output's size, unused here: declared for the WGSL port (wgsl/hbao_reinterleave.frag.wgsl),
// which needs the height to turn WebGPU's y-down position into the y-up pixel.
uniform vec4 uSize;
out vec4 oAo;

#include "interleave.glsl"

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    ivec3 texel = ivec3(ivec2(sliceTexel(pix)), int(sliceOf(pix)));
    oAo = vec4(texelFetch(uResults, texel, 0).x);
}
