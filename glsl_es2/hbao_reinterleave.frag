#version 100
// HBAO+ reinterleave under WebGL 1: full-resolution pixel p reads slice 4 (p.y mod 4) + (p.x mod 4)
// at p / 4. Samplers cannot be indexed dynamically (GLSL ES 1.00 Appendix A), so the slice is
// chosen by an if-else chain over SLICES samplers; texture2D at the quarter-resolution texel
// centre, NEAREST. SLICES 16: one pass (16 texture units). SLICES 8, for tiers with 8 units: two
// passes, uFirstSlice 0 (slices 0-7) and 8 (slices 8-15), each discarding the other half's pixels.
#ifndef SLICES
#define SLICES 16
#endif
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uSlice0;
uniform sampler2D uSlice1;
uniform sampler2D uSlice2;
uniform sampler2D uSlice3;
uniform sampler2D uSlice4;
uniform sampler2D uSlice5;
uniform sampler2D uSlice6;
uniform sampler2D uSlice7;
#if SLICES > 8
uniform sampler2D uSlice8;
uniform sampler2D uSlice9;
uniform sampler2D uSlice10;
uniform sampler2D uSlice11;
uniform sampler2D uSlice12;
uniform sampler2D uSlice13;
uniform sampler2D uSlice14;
uniform sampler2D uSlice15;
#endif
uniform vec4 uQuarterSize;  // (qw, qh, 1/qw, 1/qh)
uniform float uFirstSlice;
// The output's size, unused here: declared for the WGSL port (wgsl/hbao_reinterleave.frag.wgsl),
// which needs the height to turn WebGPU's y-down position into the y-up pixel.
uniform vec4 uSize;

#include "interleave.glsl"

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float k = sliceOf(pix) - uFirstSlice;
#if SLICES > 8
    if (k < -0.5 || k > 16.0 - 0.5) discard;
#else
    if (k < -0.5 || k > 8.0 - 0.5) discard;
#endif
    vec2 uv = (sliceTexel(pix) + 0.5) * uQuarterSize.zw;
#ifdef THESIS_REINTERLEAVE_OFF_BY_TWO
    // The thesis' fault (src/thesis/faults.rs): slice 4 oy + ox + 2 read; past the last
    // slice the if-else chain below takes its last branch.
    k += 2.0;
#endif
    vec4 c;
    if (k < 0.5) c = texture2D(uSlice0, uv);
    else if (k < 1.5) c = texture2D(uSlice1, uv);
    else if (k < 2.5) c = texture2D(uSlice2, uv);
    else if (k < 3.5) c = texture2D(uSlice3, uv);
    else if (k < 4.5) c = texture2D(uSlice4, uv);
    else if (k < 5.5) c = texture2D(uSlice5, uv);
    else if (k < 6.5) c = texture2D(uSlice6, uv);
#if SLICES > 8
    else if (k < 7.5) c = texture2D(uSlice7, uv);
    else if (k < 8.5) c = texture2D(uSlice8, uv);
    else if (k < 9.5) c = texture2D(uSlice9, uv);
    else if (k < 10.5) c = texture2D(uSlice10, uv);
    else if (k < 11.5) c = texture2D(uSlice11, uv);
    else if (k < 12.5) c = texture2D(uSlice12, uv);
    else if (k < 13.5) c = texture2D(uSlice13, uv);
    else if (k < 14.5) c = texture2D(uSlice14, uv);
    else c = texture2D(uSlice15, uv);
#else
    else c = texture2D(uSlice7, uv);
#endif
    gl_FragColor = c;
}
