#version 450 core
// Composite: the shade pass's lighting (glsl_shared/lighting.glsl) times the blurred AO,
// texelFetch. Defines: PACKED_NORMALS (the G-buffer layout; gl4's is float: 0).
#ifndef PACKED_NORMALS
#define PACKED_NORMALS 0
#endif
uniform sampler2D uGBuffer;
uniform sampler2D uAo;
uniform vec4 uSize;         // (w, h, 1/w, 1/h): glsl_es2's texture2D needs it, texelFetch not
out vec4 oColor;

#include "gbuffer.glsl"
#include "lighting.glsl"

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 g = texelFetch(uGBuffer, p, 0);
    if (!gbufferCovered(g)) {
        oColor = vec4(kBackground, 1.0);
        return;
    }
    float ao = texelFetch(uAo, p, 0).x;
#ifdef THESIS_AO_SQUARED
    // The thesis' fault (src/thesis/faults.rs): its composite multiply-blended the AO and was
    // drawn twice, so the frame shows AO squared.
    ao *= ao;
#endif
    oColor = vec4(lit(gbufferNormal(g)) * ao, 1.0);
}
