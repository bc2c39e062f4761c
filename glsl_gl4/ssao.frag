#version 450 core
// SSAO (glsl_shared/ssao.glsl), texelFetch: depth from R32F, normals from the float G-buffer,
// kernel and noise from float textures.
// Defines: SAMPLES, PACKED_NORMALS (gl4's G-buffer is float: 0).
// Defaults when compiled without the pass's #defines: the AoParams defaults.
#ifndef SAMPLES
#define SAMPLES 16
#endif
#ifndef PACKED_NORMALS
#define PACKED_NORMALS 0
#endif
uniform sampler2D uDepth;    // R32F linear depth, 0 = background
uniform sampler2D uNormals;  // G-buffer: view normal .xyz
uniform sampler2D uKernel;   // SAMPLES x 1 RGBA32F (x, y, z, 0)
uniform sampler2D uNoise;    // 4 x 4 RGBA32F (cos, sin, 0, 0)
uniform vec4 uSize;          // (w, h, 1/w, 1/h)
uniform vec4 uProjInfo;      // view.xy = (uv * xy + zw) * depth
uniform vec4 uParams;        // (R, depth bias in pixels, intensity, far)
out vec4 oAo;

#include "gbuffer.glsl"
#include "view.glsl"

float depthAt(vec2 pix) {
    return texelFetch(uDepth, ivec2(pix), 0).x;
}

vec3 normalAt(vec2 pix) {
    return unitNormal(gbufferNormal(texelFetch(uNormals, ivec2(pix), 0)));
}

vec3 kernelAt(int i) {
    return texelFetch(uKernel, ivec2(i, 0), 0).xyz;
}

vec2 noiseAt(vec2 pix) {
    return texelFetch(uNoise, ivec2(mod(pix, 4.0)), 0).xy;
}

#include "ssao.glsl"

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        oAo = vec4(1.0);
        return;
    }
    oAo = vec4(ssao(pix, d, uSize, uProjInfo, uParams));
}
