#version 450 core
// Geometry pass: G-buffer texel = (view-space unit normal, linear view depth).
// Depth 0 marks background (the target is cleared to 0).
in vec3 vViewPos;
in vec3 vViewNormal;
out vec4 oGBuffer;

vec3 safeNormalize(vec3 v) {
    float len2 = dot(v, v);
    return len2 > 0.0 ? v * inversesqrt(len2) : vec3(0.0, 0.0, 1.0);
}

void main() {
    oGBuffer = vec4(safeNormalize(vViewNormal), -vViewPos.z);
}
