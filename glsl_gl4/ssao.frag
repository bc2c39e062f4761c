#version 450 core
// SSAO (same math as glsl_es2/ssao.frag): SAMPLES kernel points in the normal-oriented
// hemisphere (cosine-weighted directions, lengths sqrt(u) R: the fraction of occluded samples
// estimates the obscurance with W(d) = 1 - d²/R²), rotated about the normal by 4x4 noise; a
// sample counts when the depth buffer is in front of it by more than the bias (plus half a
// pixel's depth change of the centre's surface: the slope term), weighted by the
// range check smoothstep(0, 1, R / |depth - sample depth|). Output clamp(1 - intensity·occ).
// Defines: SAMPLES.
// Defaults when compiled without the pass's #defines: the AoParams defaults.
#ifndef SAMPLES
#define SAMPLES 16
#endif
uniform sampler2D uDepth;    // R32F linear depth, 0 = background
uniform sampler2D uNormals;  // G-buffer: view normal .xyz
uniform sampler2D uKernel;   // SAMPLES x 1 RGBA32F (x, y, z, 0)
uniform sampler2D uNoise;    // 4 x 4 RGBA32F (cos, sin, 0, 0)
uniform vec4 uSize;          // (w, h, 1/w, 1/h)
uniform vec4 uProjInfo;      // view.xy = (uv * xy + zw) * depth
uniform vec4 uParams;        // (R, bias * R, intensity, far)
out vec4 oAo;

float depthAt(vec2 pix) {
    return texelFetch(uDepth, ivec2(pix), 0).x;
}

vec3 normalAt(vec2 pix) {
    vec3 n = texelFetch(uNormals, ivec2(pix), 0).xyz;
    float l2 = dot(n, n);
    return l2 > 0.0 ? n * inversesqrt(l2) : vec3(0.0, 0.0, 1.0);
}

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        oAo = vec4(1.0);
        return;
    }
    float R = uParams.x;
    vec2 uv = (pix + 0.5) * uSize.zw;
    vec3 P = vec3((uv * uProjInfo.xy + uProjInfo.zw) * d, -d);
    vec3 N = normalAt(pix);
    vec2 rot = texelFetch(uNoise, ivec2(mod(pix, 4.0)), 0).xy;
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
        vec3 k = texelFetch(uKernel, ivec2(i, 0), 0).xyz;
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
    oAo = vec4(clamp(1.0 - uParams.z * occ, 0.0, 1.0));
}
