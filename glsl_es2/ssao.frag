#version 100
// SSAO (glsl_shared/ssao.glsl) under WebGL 1: texture2D at texel centres (NEAREST) instead of
// texelFetch, tables in textures (16 fragment uniform vectors at tier min leave no room for a
// kernel array): float where OES_texture_float is on, else RGBA8 with two bytes a value
// (DATA_RGBA8); depth float or RGBA8-packed (PACKED_DEPTH), normals float or RGBA8
// (PACKED_NORMALS).
// Defines: SAMPLES, PACKED_DEPTH, PACKED_NORMALS, DATA_RGBA8.
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant and the AoParams defaults.
#ifndef SAMPLES
#define SAMPLES 16
#endif
#ifndef PACKED_DEPTH
#define PACKED_DEPTH 1
#endif
#ifndef PACKED_NORMALS
#define PACKED_NORMALS 1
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
uniform sampler2D uNormals;
uniform sampler2D uKernel;
uniform sampler2D uNoise;
uniform vec4 uSize;      // (w, h, 1/w, 1/h)
uniform vec4 uProjInfo;  // view.xy = (uv * xy + zw) * depth
uniform vec4 uParams;    // (R, depth bias in pixels, intensity, far)

#include "depth.glsl"
#include "gbuffer.glsl"
#include "view.glsl"

float depthAt(vec2 pix) {
    return storedDepth(texture2D(uDepth, (pix + 0.5) * uSize.zw), uParams.w);
}

vec3 normalAt(vec2 pix) {
    return unitNormal(gbufferNormal(texture2D(uNormals, (pix + 0.5) * uSize.zw)));
}

vec3 kernelAt(int index) {
    float i = float(index);
#if DATA_RGBA8
    float w = 2.0 * float(SAMPLES);
    vec2 xy = decode2(texture2D(uKernel, vec2((2.0 * i + 0.5) / w, 0.5)));
    vec2 z = decode2(texture2D(uKernel, vec2((2.0 * i + 1.5) / w, 0.5)));
    return vec3(xy, z.x);
#else
    return texture2D(uKernel, vec2((i + 0.5) / float(SAMPLES), 0.5)).xyz;
#endif
}

vec2 noiseAt(vec2 pix) {
    vec2 c = mod(pix, 4.0);
#if DATA_RGBA8
    return decode2(texture2D(uNoise, (c + 0.5) * 0.25));
#else
    return texture2D(uNoise, (c + 0.5) * 0.25).xy;
#endif
}

#include "ssao.glsl"

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        gl_FragColor = vec4(1.0);
        return;
    }
    float ao = ssao(pix, d, uSize, uProjInfo, uParams);
    gl_FragColor = vec4(ao, ao, ao, 1.0);
}
