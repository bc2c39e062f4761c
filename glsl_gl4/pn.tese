#version 450 core
// PN triangles, evaluation stage: src/pn/mod.rs steps 8-10 at gl_TessCoord = (u, v, w), u
// weighting corner 0. The spacing below is replaced by the renderer when another is asked for.
layout(triangles, equal_spacing, ccw) in;

patch in vec3 pOrigin;
patch in vec3 pFace;
patch in vec3 pB[10];
patch in vec3 pN[6];
patch in float pPatch;

uniform mat4 uModelView;
uniform mat4 uProjection;
uniform mat3 uNormalMatrix;

out vec3 vViewPos;
out vec3 vViewNormal;
// Captured by transform feedback for the agreement check (unused when rendering).
out vec3 tfTessCoord;
out vec3 tfPosition;
out vec3 tfNormal;
out float tfPatch;

const float NORM_MIN = 1.17549435e-38;
const float NORM_MAX = 8.507059e37;

float maxAbs(vec3 v) { return max(max(abs(v.x), abs(v.y)), abs(v.z)); }

vec3 safeNormalize(vec3 x, vec3 fallback) {
    float m = maxAbs(x);
    if (!(m >= NORM_MIN && m <= NORM_MAX) || any(isnan(x))) return fallback;
    vec3 y = x * (1.0 / m);
    return y * (1.0 / sqrt(dot(y, y)));
}

void main() {
    float u = gl_TessCoord.x, v = gl_TessCoord.y, w = gl_TessCoord.z;
    float uu = u * u, vv = v * v, ww = w * w;
    // Step 8: the cubic basis, in control-point order.
    float c[10] = float[10](uu * u, vv * v, ww * w, (3.0 * uu) * v, (3.0 * u) * vv,
                            (3.0 * vv) * w, (3.0 * v) * ww, (3.0 * u) * ww, (3.0 * uu) * w,
                            ((6.0 * u) * v) * w);
    // Step 9: position, summed left to right, origin added last.
    vec3 local = pB[0] * c[0];
    for (int i = 1; i < 10; i++) local = local + pB[i] * c[i];
    vec3 position = pOrigin + local;
    // Step 10: quadratic normal, else the linear one, else the face normal.
    vec3 nq = ((((pN[0] * uu + pN[1] * vv) + pN[2] * ww) + pN[3] * (u * v)) + pN[4] * (v * w))
              + pN[5] * (w * u);
    vec3 linear = safeNormalize((pN[0] * u + pN[1] * v) + pN[2] * w, pFace);
    vec3 normal = safeNormalize(nq, linear);

    tfTessCoord = gl_TessCoord;
    tfPosition = position;
    tfNormal = normal;
    tfPatch = pPatch;

    vec4 viewPos = uModelView * vec4(position, 1.0);
    vViewPos = viewPos.xyz;
    vViewNormal = uNormalMatrix * normal;
    gl_Position = uProjection * viewPos;
}
