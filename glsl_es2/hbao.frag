#version 100
// HBAO, the math of glsl_gl4/hbao.frag under WebGL 1: constant loop bounds DIRECTIONS x STEPS,
// texture2D at texel centres (NEAREST), floor(x + 0.5) for round (GLSL ES 1.00 has none; gl4
// uses the same), jitter in a 4x4 texture (float, or RGBA8 8x4 with two bytes a value).
// Defines: DIRECTIONS, STEPS, PACKED_DEPTH, DATA_RGBA8.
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

// Cosine-weighted measure of the slice directions between the view vector (theta = 0) and
// theta on one side, for a normal at signed angle n in the slice (Jimenez et al. 2016, GTAO).
float horizonArc(float theta, float n) {
    return (-cos(2.0 * theta - n) + cos(n) + 2.0 * theta * sin(n)) * 0.25;
}

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float d = depthAt(pix);
    if (d <= 0.0) {
        gl_FragColor = vec4(1.0);
        return;
    }
    vec3 P = viewPos(pix, d);
    vec3 N = reconstructNormal(P, pix);
    vec3 jit = jitterAt(pix);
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
    float ao = clamp(1.0 - uParams.z * occ, 0.0, 1.0);
    gl_FragColor = vec4(ao, ao, ao, 1.0);
}
