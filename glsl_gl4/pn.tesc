#version 450 core
// PN triangles (Vlachos et al. 2001), control stage: one invocation per patch builds the guarded
// control points of src/pn/mod.rs, steps 1-7, in the same order, and sets the levels.
// Keep in step with src/pn/mod.rs: same constants, same guards, same summation order.
layout(vertices = 3) out;

in vec3 tcPosition[];
in vec3 tcNormal[];
in float tcPatch[];

uniform float uLevel;

patch out vec3 pOrigin;     // world corner 0: control points are relative to it
patch out vec3 pFace;       // unit face normal (fallback of the fallback)
patch out vec3 pB[10];      // b300 b030 b003 b210 b120 b021 b012 b102 b201 b111 (local)
patch out vec3 pN[6];       // n200 n020 n002 n110 n011 n101
patch out float pPatch;     // the patch number, for capture (see pn.vert)

const float ONE_THIRD = 1.0 / 3.0;
const float ONE_SIXTH = 1.0 / 6.0;
const float NORM_MIN = 1.17549435e-38;    // 2^-126
const float NORM_MAX = 8.507059e37;       // 2^126
const float EDGE_REL_EPS = 1.0 / 4194304.0; // 2^-22
const float EDGE_MIN_LEN2 = 1e-36;
const vec3 FALLBACK_NORMAL = vec3(0.0, 0.0, 1.0);

float maxAbs(vec3 v) { return max(max(abs(v.x), abs(v.y)), abs(v.z)); }

// Step 1: zero-safe normalize with a pre-scale, so neither huge nor tiny vectors over/underflow.
vec3 safeNormalize(vec3 x, vec3 fallback) {
    float m = maxAbs(x);
    if (!(m >= NORM_MIN && m <= NORM_MAX) || any(isnan(x))) return fallback;
    vec3 y = x * (1.0 / m);
    return y * (1.0 / sqrt(dot(y, y)));
}

// Step 5.
vec3 edgeControlPoint(vec3 qi, vec3 qj, vec3 ni) {
    float w = dot(qj - qi, ni);
    return ((qi * 2.0 + qj) - ni * w) * ONE_THIRD;
}

// Step 7: the reflected edge normal, its reflection skipped on edges too short to have a
// direction (the test uses only the edge's own endpoints, so both patches of an edge agree).
vec3 edgeNormal(vec3 pi, vec3 pj, vec3 d, vec3 ni, vec3 nj) {
    vec3 s = ni + nj;
    float len2 = dot(d, d);
    float r = EDGE_REL_EPS * max(maxAbs(pi), maxAbs(pj));
    bool skip = !(len2 > max(EDGE_MIN_LEN2, r * r));
    vec3 h = skip ? s : s - d * ((2.0 * dot(d, s)) / len2);
    return safeNormalize(h, s * 0.5);
}

void main() {
    if (gl_InvocationID == 0) {
        gl_TessLevelOuter[0] = uLevel;
        gl_TessLevelOuter[1] = uLevel;
        gl_TessLevelOuter[2] = uLevel;
        gl_TessLevelInner[0] = uLevel;

        vec3 p0 = tcPosition[0], p1 = tcPosition[1], p2 = tcPosition[2];
        // Step 2: local coordinates.
        vec3 q0 = vec3(0.0);
        vec3 q1 = p1 - p0;
        vec3 q2 = p2 - p0;
        // Step 3: face normal.
        float m = max(maxAbs(q1), maxAbs(q2));
        vec3 f = FALLBACK_NORMAL;
        if (m >= NORM_MIN && m <= NORM_MAX) {
            float s = 1.0 / m;
            f = safeNormalize(cross(q1 * s, q2 * s), FALLBACK_NORMAL);
        }
        // Step 4: corner normals.
        vec3 n0 = safeNormalize(tcNormal[0], f);
        vec3 n1 = safeNormalize(tcNormal[1], f);
        vec3 n2 = safeNormalize(tcNormal[2], f);
        // Steps 5-6.
        vec3 b210 = edgeControlPoint(q0, q1, n0);
        vec3 b120 = edgeControlPoint(q1, q0, n1);
        vec3 b021 = edgeControlPoint(q1, q2, n1);
        vec3 b012 = edgeControlPoint(q2, q1, n2);
        vec3 b102 = edgeControlPoint(q2, q0, n2);
        vec3 b201 = edgeControlPoint(q0, q2, n0);
        vec3 e = (((((b210 + b120) + b021) + b012) + b102) + b201) * ONE_SIXTH;
        vec3 v = ((q0 + q1) + q2) * ONE_THIRD;
        vec3 b111 = e + (e - v) * 0.5;

        pPatch = tcPatch[0];
        pOrigin = p0;
        pFace = f;
        pB[0] = q0; pB[1] = q1; pB[2] = q2;
        pB[3] = b210; pB[4] = b120; pB[5] = b021; pB[6] = b012; pB[7] = b102; pB[8] = b201;
        pB[9] = b111;
        pN[0] = n0; pN[1] = n1; pN[2] = n2;
        pN[3] = edgeNormal(p0, p1, q1 - q0, n0, n1);
        pN[4] = edgeNormal(p1, p2, q2 - q1, n1, n2);
        pN[5] = edgeNormal(p2, p0, q0 - q2, n2, n0);
    }
}
