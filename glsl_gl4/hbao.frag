#version 450 core
// HBAO (glsl_shared/horizon.glsl) at full resolution, texelFetch: depth from R32F, the 4x4
// jitter from a float texture. Defines: DIRECTIONS, STEPS, FULL_RES_FIRST_STEP, FIRST_GRID_STEP.
// Defaults when compiled without the pass's #defines: the AoParams defaults.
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
uniform sampler2D uDepth;    // R32F linear depth, 0 = background
uniform sampler2D uJitter;   // 4 x 4 RGBA32F (cos, sin, r, 0)
uniform vec4 uSize;          // (w, h, 1/w, 1/h)
uniform vec4 uProjInfo;
uniform vec4 uParams;        // (R, bias, intensity, far)
uniform float uRadiusToScreen; // R in pixels at depth 1
out vec4 oAo;

float depthAt(vec2 pix) {
    return texelFetch(uDepth, ivec2(pix), 0).x;
}

float cellDepthAt(vec2 cell) {
    return depthAt(cell);
}

#include "horizon.glsl"

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        oAo = vec4(1.0);
        return;
    }
    vec3 jit = texelFetch(uJitter, ivec2(mod(pix, 4.0)), 0).xyz;
    Grid pixels = Grid(uSize, 1.0, vec2(0.0));
    oAo = vec4(horizonAo(pix, pix, d, jit, pixels, uSize, uProjInfo, uParams, uRadiusToScreen));
}
