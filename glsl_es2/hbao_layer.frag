#version 100
// HBAO+ per-slice AO, the math of glsl_gl4/hbao_layer.frag under WebGL 1: one of 16 separate
// quarter-resolution depth textures instead of an array layer, texture2D at texel centres
// (NEAREST), the slice's jitter and offset as per-draw uniforms.
// Defines: DIRECTIONS, STEPS, PACKED_DEPTH.
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant and the AoParams defaults.
#ifndef DIRECTIONS
#define DIRECTIONS 8
#endif
#ifndef STEPS
#define STEPS 4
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
uniform vec4 uSize;             // full resolution (w, h, 1/w, 1/h)
uniform vec4 uQuarterSize;      // (qw, qh, 1/qw, 1/qh)
uniform vec4 uProjInfo;
uniform vec4 uParams;           // (R, bias, intensity, far)
uniform float uRadiusToScreen;
uniform vec4 uJitter;           // (cos, sin, r, 0) of this slice
uniform vec2 uOffset;           // (k mod 4, k div 4)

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

float sliceDepthAt(vec2 q) {
    vec4 t = texture2D(uSliceDepth, (q + 0.5) * uQuarterSize.zw);
#if PACKED_DEPTH
    return unpackDepth(t) * uParams.w;
#else
    return t.x;
#endif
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
    vec2 q = floor(gl_FragCoord.xy);
    vec2 pix = q * 4.0 + uOffset;
    if (!inside(pix)) {
        gl_FragColor = vec4(1.0);
        return;
    }
    float d = sliceDepthAt(q);
    if (d <= 0.0) {
        gl_FragColor = vec4(1.0);
        return;
    }
    vec3 P = viewPos(pix, d);
    vec3 N = reconstructNormal(P, pix);
    vec3 jit = uJitter.xyz;
    float R2 = uParams.x * uParams.x;
    float bias = uParams.y;
    float stepQ = uRadiusToScreen / d * 0.25 / (float(STEPS) + 1.0);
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
        float ray = jit.z * stepQ + 1.0;
        for (int j = 0; j < STEPS; j++) {
            vec2 sq = q + floor(ray * dir + 0.5);
            ray += stepQ;
            if (sq.x < 0.0 || sq.y < 0.0 || sq.x >= uQuarterSize.x || sq.y >= uQuarterSize.y) continue;
            vec2 sp = sq * 4.0 + uOffset;
            if (!inside(sp)) continue;
            float sd = sliceDepthAt(sq);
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
    float ao = clamp(1.0 - uParams.z * occ, 0.0, 1.0);
    gl_FragColor = vec4(ao, ao, ao, 1.0);
}
