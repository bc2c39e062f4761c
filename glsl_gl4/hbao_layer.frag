#version 450 core
// HBAO+ ("cache-aware HBAO", nvpro-samples gl_ssao): HBAO (glsl_shared/horizon.glsl) on layer
// uLayer of the deinterleaved depth array, marching its quarter-resolution texels, with the
// layer's jitter as a per-draw constant; normals reconstructed from the full-resolution depth.
// texelFetch. Defines: DIRECTIONS, STEPS, FULL_RES_FIRST_STEP, FIRST_GRID_STEP.
// Defaults when compiled without the pass's #defines: the AoParams defaults.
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
uniform sampler2DArray uSliceDepth; // the 16 quarter-resolution R32F slices, one a layer
uniform sampler2D uDepth;           // full-resolution R32F linear depth
uniform float uLayer;               // this slice
uniform vec4 uSize;                 // full resolution (w, h, 1/w, 1/h)
uniform vec4 uQuarterSize;          // (qw, qh, 1/qw, 1/qh)
uniform vec4 uProjInfo;
uniform vec4 uParams;               // (R, bias, intensity, far)
uniform float uRadiusToScreen;
uniform vec4 uJitter;               // (cos, sin, r, 0) of this slice
uniform vec2 uOffset;               // (k mod 4, k div 4)
out vec4 oAo;

float depthAt(vec2 pix) {
    return texelFetch(uDepth, ivec2(pix), 0).x;
}

float cellDepthAt(vec2 q) {
    return texelFetch(uSliceDepth, ivec3(ivec2(q), int(uLayer)), 0).x;
}

#include "horizon.glsl"

void main() {
    vec2 q = floor(gl_FragCoord.xy);
    Grid slice = Grid(uQuarterSize, 4.0, uOffset);
    vec2 pix = cellPixel(q, slice);
    if (!inside(pix, uSize)) {
        oAo = vec4(1.0);
        return;
    }
    float d = cellDepthAt(q);
    if (d <= 0.0) {
        oAo = vec4(1.0);
        return;
    }
    oAo = vec4(horizonAo(pix, q, d, uJitter.xyz, slice, uSize, uProjInfo, uParams, uRadiusToScreen));
}
