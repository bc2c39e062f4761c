#version 450 core
// HBAO (same math as glsl_es2/hbao.frag): DIRECTIONS image-space directions rotated by the
// 4x4 jitter, STEPS steps each, starting within the first step; normals reconstructed from
// depth. Horizon integral of GTAO (Jimenez et al. 2016) with the falloff: each direction is one
// side of the slice through the view vector; each new lowest horizon angle theta adds
// W(d) (G(theta_prev) - G(theta)), weighted by the projected normal's length: the
// cosine-weighted obscurance. Output clamp(1 - intensity · occlusion). See src/passes/ao/hbao.rs.
// Defines: DIRECTIONS, STEPS.
// Defaults when compiled without the pass's #defines: the AoParams defaults.
#ifndef DIRECTIONS
#define DIRECTIONS 8
#endif
#ifndef STEPS
#define STEPS 4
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

vec3 viewPos(vec2 pix, float d) {
    vec2 uv = (pix + 0.5) * uSize.zw;
    return vec3((uv * uProjInfo.xy + uProjInfo.zw) * d, -d);
}

bool inside(vec2 p) {
    return p.x >= 0.0 && p.y >= 0.0 && p.x < uSize.x && p.y < uSize.y;
}

vec3 minDiff(vec3 P, vec2 pix, vec2 dir) {
    vec2 pa = pix + dir;
    vec2 pb = pix - dir;
    float da = inside(pa) ? depthAt(pa) : 0.0;
    float db = inside(pb) ? depthAt(pb) : 0.0;
    if (da <= 0.0 && db <= 0.0) return vec3(0.0);
    vec3 va = viewPos(pa, da) - P;
    vec3 vb = P - viewPos(pb, db);
    if (da <= 0.0) return vb;
    if (db <= 0.0) return va;
    return dot(va, va) < dot(vb, vb) ? va : vb;
}

vec3 reconstructNormal(vec3 P, vec2 pix) {
    vec3 n = cross(minDiff(P, pix, vec2(1.0, 0.0)), minDiff(P, pix, vec2(0.0, 1.0)));
    float l2 = dot(n, n);
    return l2 > 0.0 ? n * inversesqrt(l2) : vec3(0.0, 0.0, 1.0);
}

// Cosine-weighted measure of the slice directions between the view vector (theta = 0) and
// theta on one side, for a normal at signed angle n in the slice (Jimenez et al. 2016, GTAO).
float horizonArc(float theta, float n) {
    return (-cos(2.0 * theta - n) + cos(n) + 2.0 * theta * sin(n)) * 0.25;
}

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        oAo = vec4(1.0);
        return;
    }
    vec3 P = viewPos(pix, d);
    vec3 N = reconstructNormal(P, pix);
    vec3 jit = texelFetch(uJitter, ivec2(mod(pix, 4.0)), 0).xyz;
    float R2 = uParams.x * uParams.x;
    float bias = uParams.y;
    float stepPx = uRadiusToScreen / d / (float(STEPS) + 1.0);
    vec3 Vv = normalize(-P);
    float occ = 0.0;
    for (int i = 0; i < DIRECTIONS; i++) {
        float angle = 6.28318530718 / float(DIRECTIONS) * float(i);
        vec2 d0 = vec2(cos(angle), sin(angle));
        vec2 dir = vec2(d0.x * jit.x - d0.y * jit.y, d0.x * jit.y + d0.y * jit.x);
        // The slice through the view vector and this screen direction (GTAO): the normal's
        // projection into it (length npLen, signed angle n from the view vector).
        vec3 dirV = vec3(dir, 0.0);
        vec3 ortho = normalize(dirV - Vv * dot(dirV, Vv));
        vec3 axis = cross(ortho, Vv);
        vec3 np = N - axis * dot(N, axis);
        float npLen = length(np);
        float n = sign(dot(ortho, np)) * acos(clamp(dot(np, Vv) / max(npLen, 1e-4), -1.0, 1.0));
        // Horizon angle from the view vector: starts at the tangent plane.
        float top = n + 1.57079632679;
        float gTop = horizonArc(top, n);
        float occDir = 0.0;
        float ray = jit.z * stepPx + 1.0;
        for (int j = 0; j < STEPS; j++) {
            vec2 sp = pix + floor(ray * dir + 0.5);
            ray += stepPx;
            if (!inside(sp)) continue;
            float sd = depthAt(sp);
            if (sd <= 0.0) continue;
            vec3 V = viewPos(sp, sd) - P;
            float vv = dot(V, V);
            if (vv >= R2 || vv <= 0.0) continue;
            float invLen = inversesqrt(vv);
            // Angle bias: only samples more than asin(bias) above the tangent plane occlude.
            float sinE = dot(N, V) * invLen;
            if (sinE <= bias) continue;
            float theta = acos(clamp(dot(V, Vv) * invLen, -1.0, 1.0));
            // Snapping to a texel moves the sample off the slice; past the normal, place it in
            // the slice by its elevation above the tangent plane (exact for samples in the
            // slice; never below the angle that elevation has in the slice).
            if (theta >= n) {
                theta = max(theta, n + acos(clamp(sinE / max(npLen, 1e-4), -1.0, 1.0)));
            }
            if (theta < top) {
                float g = horizonArc(theta, n);
                occDir += (1.0 - vv / R2) * (gTop - g);
                top = theta;
                gTop = g;
            }
        }
        occ += npLen * occDir;
    }
    occ *= 2.0 / float(DIRECTIONS);
    oAo = vec4(clamp(1.0 - uParams.z * occ, 0.0, 1.0));
}
