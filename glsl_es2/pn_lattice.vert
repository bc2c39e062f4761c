#version 100
// PN triangles in the vertex shader (WebGL 1 has no tessellation stages): every vertex is one
// point of the barycentric lattice of L midpoint splits of one patch, and evaluates the original
// PN patch there from the patch's three corners and normals. Drawn instanced per triangle with
// ANGLE_instanced_arrays (aLattice per vertex, the corners per instance) or, without it, with the
// corners replicated into every vertex. src/passes/tess_vs.rs draws it.
//
// The math is src/pn/mod.rs steps 1-10, transcribed as glsl_gl4/pn.tesc + pn.tese (same
// constants, guards and summation order), done per vertex: the control points are rebuilt by
// every vertex of the patch (no TCS to share them in).
//
// Outputs the varyings of geometry.vert, so geometry.frag writes the G-buffer. With PN_CAPTURE
// defined it instead writes the world position and normal of lattice point aLattice.w of patch
// aPatch to one pixel of a float target (the agreement check; WebGL 1 has no transform feedback).
precision highp float;

attribute vec4 aLattice; // (u, v, w) = (i, j, k) / 2^L exactly; w: the lattice point's id
attribute vec3 aP0;      // world corners of the patch
attribute vec3 aP1;
attribute vec3 aP2;
attribute vec3 aN0;      // their sanitized unit normals (src/tess sanitize_vertex_normals)
attribute vec3 aN1;
attribute vec3 aN2;
#ifdef PN_CAPTURE
attribute float aPatch;      // patch number
uniform float uLatticePoints; // lattice points per patch
uniform float uCaptureWidth;  // capture target width, a power of two (exact division)
uniform vec2 uCaptureScale;   // 2 / target size
#endif

uniform mat4 uModelView;
uniform mat4 uProjection;
uniform mat3 uNormalMatrix;

varying vec3 vViewPos;
varying vec3 vViewNormal;

const float ONE_THIRD = 1.0 / 3.0;
const float ONE_SIXTH = 1.0 / 6.0;
const float NORM_MAX = 8.507059e37;         // 2^126
// NORM_MIN = 2^-126 cannot be written: ANGLE turns float literals below about 1e-37 into 0.0
// (measured), which would let zero vectors through. `m >= 2^-126` is tested as
// `m * 2^126 >= 1.0` instead (exact: a product with a power of two).
const float EDGE_REL_EPS = 1.0 / 4194304.0; // 2^-22
const float EDGE_MIN_LEN2 = 1e-36;
const vec3 FALLBACK_NORMAL = vec3(0.0, 0.0, 1.0);

float maxAbs(vec3 v) { return max(max(abs(v.x), abs(v.y)), abs(v.z)); }

// GLSL ES 1.00 has no isnan and leaves NaN undefined; the CPU side uploads only finite corners
// and unit normals, so no NaN reaches here. The test is kept for parity with pn.tesc.
bool anyNan(vec3 x) { return !(x.x == x.x) || !(x.y == x.y) || !(x.z == x.z); }

// Step 1: zero-safe normalize with a pre-scale, so neither huge nor tiny vectors over/underflow.
vec3 safeNormalize(vec3 x, vec3 fallback) {
    float m = maxAbs(x);
    if (!(m * NORM_MAX >= 1.0 && m <= NORM_MAX) || anyNan(x)) return fallback;
    vec3 y = x * (1.0 / m);
    return y * (1.0 / sqrt(dot(y, y)));
}

// Step 5.
vec3 edgeControlPoint(vec3 qi, vec3 qj, vec3 ni) {
    float w = dot(qj - qi, ni);
    return ((qi * 2.0 + qj) - ni * w) * ONE_THIRD;
}

// Step 7 (the skip test uses only the edge's own endpoints, so both patches of an edge agree).
vec3 edgeNormal(vec3 pi, vec3 pj, vec3 d, vec3 ni, vec3 nj) {
    vec3 s = ni + nj;
    float len2 = dot(d, d);
    float r = EDGE_REL_EPS * max(maxAbs(pi), maxAbs(pj));
    bool skip = !(len2 > max(EDGE_MIN_LEN2, r * r));
    vec3 h = skip ? s : s - d * ((2.0 * dot(d, s)) / len2);
    return safeNormalize(h, s * 0.5);
}

void main() {
    // Step 2: local coordinates, origin = corner 0.
    vec3 q0 = vec3(0.0);
    vec3 q1 = aP1 - aP0;
    vec3 q2 = aP2 - aP0;
    // Step 3: face normal.
    float m = max(maxAbs(q1), maxAbs(q2));
    vec3 f = FALLBACK_NORMAL;
    if (m * NORM_MAX >= 1.0 && m <= NORM_MAX) {
        float s = 1.0 / m;
        f = safeNormalize(cross(q1 * s, q2 * s), FALLBACK_NORMAL);
    }
    // Step 4: corner normals.
    vec3 n0 = safeNormalize(aN0, f);
    vec3 n1 = safeNormalize(aN1, f);
    vec3 n2 = safeNormalize(aN2, f);
    // Steps 5-6: cubic control points.
    vec3 b210 = edgeControlPoint(q0, q1, n0);
    vec3 b120 = edgeControlPoint(q1, q0, n1);
    vec3 b021 = edgeControlPoint(q1, q2, n1);
    vec3 b012 = edgeControlPoint(q2, q1, n2);
    vec3 b102 = edgeControlPoint(q2, q0, n2);
    vec3 b201 = edgeControlPoint(q0, q2, n0);
    vec3 e = (((((b210 + b120) + b021) + b012) + b102) + b201) * ONE_SIXTH;
    vec3 vc = ((q0 + q1) + q2) * ONE_THIRD;
    vec3 b111 = e + (e - vc) * 0.5;
    // Step 7: quadratic normal coefficients.
    vec3 n110 = edgeNormal(aP0, aP1, q1 - q0, n0, n1);
    vec3 n011 = edgeNormal(aP1, aP2, q2 - q1, n1, n2);
    vec3 n101 = edgeNormal(aP2, aP0, q0 - q2, n2, n0);

    // Step 8: the basis at this lattice point.
    float u = aLattice.x, v = aLattice.y, w = aLattice.z;
    float uu = u * u, vv = v * v, ww = w * w;
    // Step 9: position, summed left to right in control-point order, origin added last.
    vec3 local = q0 * (uu * u);
    local = local + q1 * (vv * v);
    local = local + q2 * (ww * w);
    local = local + b210 * ((3.0 * uu) * v);
    local = local + b120 * ((3.0 * u) * vv);
    local = local + b021 * ((3.0 * vv) * w);
    local = local + b012 * ((3.0 * v) * ww);
    local = local + b102 * ((3.0 * u) * ww);
    local = local + b201 * ((3.0 * uu) * w);
    local = local + b111 * (((6.0 * u) * v) * w);
    vec3 position = aP0 + local;
    // Step 10: quadratic normal, else the linear one, else the face normal.
    vec3 nq = ((((n0 * uu + n1 * vv) + n2 * ww) + n110 * (u * v)) + n011 * (v * w)) + n101 * (w * u);
    vec3 linear = safeNormalize((n0 * u + n1 * v) + n2 * w, f);
    vec3 normal = safeNormalize(nq, linear);

#ifdef PN_CAPTURE
    // One pixel per (patch, lattice point): x = slot mod width, y = slot / width (exact: the
    // width is a power of two and slots stay below 2^24).
    float slot = aPatch * uLatticePoints + aLattice.w;
    float row = floor(slot / uCaptureWidth);
    float col = slot - row * uCaptureWidth;
    vViewPos = position;
    vViewNormal = normal;
    gl_PointSize = 1.0;
    gl_Position = vec4((vec2(col, row) + 0.5) * uCaptureScale - 1.0, 0.0, 1.0);
#else
    vec4 viewPos = uModelView * vec4(position, 1.0);
    vViewPos = viewPos.xyz;
    vViewNormal = uNormalMatrix * normal;
    gl_Position = uProjection * viewPos;
#endif
}
