#version 100
// HBAO+ per-slice AO (glsl_shared/horizon.glsl) under WebGL 1: one of 16 separate
// quarter-resolution depth textures instead of an array layer (uLayer: which, for the
// record), texture2D at texel centres (NEAREST); the slice's jitter and offset as per-draw
// uniforms. Defines: DIRECTIONS, STEPS, FULL_RES_FIRST_STEP, FIRST_GRID_STEP, PACKED_DEPTH.
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant and the AoParams defaults.
#ifndef DIRECTIONS
#define DIRECTIONS 8
#endif
#ifndef STEPS
#define STEPS 4
#endif
#ifndef FULL_RES_FIRST_STEP
#define FULL_RES_FIRST_STEP 1
#endif
#ifndef FIRST_GRID_STEP
#define FIRST_GRID_STEP 1
#endif
#ifndef PACKED_DEPTH
#define PACKED_DEPTH 1
#endif
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uSliceDepth;  // this slice, quarter resolution
uniform sampler2D uDepth;       // full resolution (normal reconstruction)
uniform float uLayer;           // this slice (its texture is bound; gl4 selects the layer)
uniform vec4 uSize;             // full resolution (w, h, 1/w, 1/h)
uniform vec4 uQuarterSize;      // (qw, qh, 1/qw, 1/qh)
uniform vec4 uProjInfo;
uniform vec4 uParams;           // (R, bias, intensity, far)
uniform float uRadiusToScreen;
uniform vec4 uJitter;           // (cos, sin, r, 0) of this slice
uniform vec2 uOffset;           // (k mod 4, k div 4)

#include "depth.glsl"

float depthAt(vec2 pix) {
    return storedDepth(texture2D(uDepth, (pix + 0.5) * uSize.zw), uParams.w);
}

float cellDepthAt(vec2 q) {
    return storedDepth(texture2D(uSliceDepth, (q + 0.5) * uQuarterSize.zw), uParams.w);
}

#include "horizon.glsl"

void main() {
    vec2 q = floor(gl_FragCoord.xy);
    Grid slice = Grid(uQuarterSize, 4.0, uOffset);
    vec2 pix = cellPixel(q, slice);
    if (!inside(pix, uSize)) {
        gl_FragColor = vec4(1.0);
        return;
    }
    float d = cellDepthAt(q);
    if (d <= 0.0) {
        gl_FragColor = vec4(1.0);
        return;
    }
    float ao = horizonAo(pix, q, d, uJitter.xyz, slice, uSize, uProjInfo, uParams, uRadiusToScreen);
    gl_FragColor = vec4(ao, ao, ao, 1.0);
}
