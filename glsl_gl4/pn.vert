#version 450 core
// PN tessellation: pass world-space corners and (sanitized, unit) normals to the TCS.
in vec3 aPosition;
in vec3 aNormal;
out vec3 tcPosition;
out vec3 tcNormal;
// Patch number for capture: the capture draws de-indexed patches, so vertex 3p+k is corner k of
// patch p. (gl_PrimitiveID is not reliable in llvmpipe's tessellation stages.)
out float tcPatch;

void main() {
    tcPosition = aPosition;
    tcNormal = aNormal;
    tcPatch = float(gl_VertexID / 3);
}
