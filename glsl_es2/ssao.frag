#version 100
// SSAO, the math of glsl_gl4/ssao.frag under WebGL 1: constant loop bound SAMPLES, texture2D at
// texel centres (NEAREST) instead of texelFetch, tables in textures (16 fragment uniform vectors
// at tier min leave no room for a kernel array). Float tables where OES_texture_float is on,
// else RGBA8 with two bytes a value (DATA_RGBA8).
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
uniform vec4 uParams;    // (R, bias * R, intensity, far)

float unpackDepth(vec4 c) {
    return dot(c, vec4(1.0, 1.0 / 255.0, 1.0 / 65025.0, 1.0 / 16581375.0));
}

// Linear view depth of texel pix (integer coordinates), 0 = background.
float depthAt(vec2 pix) {
    vec4 t = texture2D(uDepth, (pix + 0.5) * uSize.zw);
#if PACKED_DEPTH
    return unpackDepth(t) * uParams.w;
#else
    return t.x;
#endif
}

// Two bytes a value (hi, lo), 16-bit fixed point on [-1, 1]; written to stay inside mediump.
vec2 decode2(vec4 t) {
    vec4 b = floor(t * 255.0 + 0.5);
    return (b.xz + b.yw * (1.0 / 256.0)) * (512.0 / 65535.0) - 1.0;
}

vec3 normalAt(vec2 pix) {
    vec4 g = texture2D(uNormals, (pix + 0.5) * uSize.zw);
#if PACKED_NORMALS
    vec3 n = g.xyz * 2.0 - 1.0;
#else
    vec3 n = g.xyz;
#endif
    float l2 = dot(n, n);
    return l2 > 0.0 ? n * inversesqrt(l2) : vec3(0.0, 0.0, 1.0);
}

vec3 kernelAt(float i) {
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

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        gl_FragColor = vec4(1.0);
        return;
    }
    float R = uParams.x;
    vec2 uv = (pix + 0.5) * uSize.zw;
    vec3 P = vec3((uv * uProjInfo.xy + uProjInfo.zw) * d, -d);
    vec3 N = normalAt(pix);
    vec2 rot = noiseAt(pix);
    vec3 T = vec3(rot, 0.0) - N * dot(vec3(rot, 0.0), N);
    if (dot(T, T) < 1e-4) {
        vec3 r2 = vec3(-rot.y, rot.x, 0.0);
        T = r2 - N * dot(r2, N);
    }
    T = normalize(T);
    vec3 B = cross(N, T);
    float cosv = max(dot(N, normalize(-P)), 0.05);
    float slope = 0.5 * uProjInfo.y * uSize.w * sqrt(1.0 - cosv * cosv) / cosv;
    float occ = 0.0;
    for (int i = 0; i < SAMPLES; i++) {
        vec3 k = kernelAt(float(i));
        vec3 S = P + (T * k.x + B * k.y + N * k.z) * R;
        float sz = -S.z;
        if (sz <= 0.0) continue;
        vec2 suv = (S.xy / sz - uProjInfo.zw) / uProjInfo.xy;
        vec2 sp = floor(suv * uSize.xy);
        if (sp.x < 0.0 || sp.y < 0.0 || sp.x >= uSize.x || sp.y >= uSize.y) continue;
        float sd = depthAt(sp);
        if (sd <= 0.0) continue;
        // Depth bias plus half a pixel of the depth change of a surface tilted like this one
        // (NEAREST reads the depth at the texel centre, not where the sample projects).
        if (sd < sz - uParams.y - slope * sd) {
            occ += smoothstep(0.0, 1.0, R / max(abs(d - sd), 1e-4));
        }
    }
    occ /= float(SAMPLES);
    float ao = clamp(1.0 - uParams.z * occ, 0.0, 1.0);
    gl_FragColor = vec4(ao, ao, ao, 1.0);
}
