#version 100
// HBAO (glsl_shared/horizon.glsl) under WebGL 1: texture2D at texel centres (NEAREST) instead
// of texelFetch; depth float or RGBA8-packed (PACKED_DEPTH); the jitter in a 4x4 texture,
// float or RGBA8 8x4 with two bytes a value (DATA_RGBA8).
// Defines: DIRECTIONS, STEPS, FULL_RES_FIRST_STEP, FIRST_GRID_STEP, PACKED_DEPTH, DATA_RGBA8.
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant and the AoParams defaults.
#ifndef DIRECTIONS
#define DIRECTIONS 8
#endif
#ifndef STEPS
#define STEPS 4
#endif
#ifndef FULL_RES_FIRST_STEP
#define FULL_RES_FIRST_STEP 0
#endif
#ifndef FIRST_GRID_STEP
#define FIRST_GRID_STEP 0
#endif
#ifndef PACKED_DEPTH
#define PACKED_DEPTH 1
#endif
#ifndef DATA_RGBA8
#define DATA_RGBA8 1
#endif
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uDepth;
uniform sampler2D uJitter;
uniform vec4 uSize;
uniform vec4 uProjInfo;
uniform vec4 uParams;        // (R, bias, intensity, far)
uniform float uRadiusToScreen;

#include "depth.glsl"

float depthAt(vec2 pix) {
    return storedDepth(texture2D(uDepth, (pix + 0.5) * uSize.zw), uParams.w);
}

float cellDepthAt(vec2 cell) {
    return depthAt(cell);
}

vec3 jitterAt(vec2 pix) {
    vec2 c = mod(pix, 4.0);
#if DATA_RGBA8
    vec2 cs = decode2(texture2D(uJitter, vec2((2.0 * c.x + 0.5) / 8.0, (c.y + 0.5) / 4.0)));
    vec2 r = decode2(texture2D(uJitter, vec2((2.0 * c.x + 1.5) / 8.0, (c.y + 0.5) / 4.0)));
    return vec3(cs, (r.x + 1.0) * 0.5);
#else
    return texture2D(uJitter, (c + 0.5) * 0.25).xyz;
#endif
}

#include "horizon.glsl"

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        gl_FragColor = vec4(1.0);
        return;
    }
    Grid pixels = Grid(uSize, 1.0, vec2(0.0));
    float ao = horizonAo(pix, pix, d, jitterAt(pix), pixels, uSize, uProjInfo, uParams, uRadiusToScreen);
    gl_FragColor = vec4(ao, ao, ao, 1.0);
}
