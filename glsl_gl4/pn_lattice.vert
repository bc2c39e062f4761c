#version 450 core
// PN triangles in the vertex shader, for webgl2 (WebGL 2 has no tessellation stages; gl4 uses
// pn.tesc + pn.tese): one instance per patch, one vertex per lattice point of L midpoint splits
// (aLattice, the lattice's triangles in src/tess/cpu.rs Lattice order), the patch's corners and
// sanitized normals fetched from a float texture by gl_InstanceID. The math is
// glsl_shared/pn.glsl (src/pn/mod.rs steps 1-10), done per vertex as glsl_es2/pn_lattice.vert
// does: the control points are rebuilt by every vertex of the patch. src/passes/tess_instanced.rs draws it.
in vec3 aLattice;            // (u, v, w) = (i, j, k) / 2^L exactly, u weighting corner 0
uniform sampler2D uCorners;  // RGBA32F, 6 texels a patch (p0 p1 p2 n0 n1 n2 in .xyz), row by row
uniform int uCornersWidth;   // texels a row
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform mat3 uNormalMatrix;
out vec3 vViewPos;
out vec3 vViewNormal;
// Captured by transform feedback for the agreement check (unused when rendering).
out vec3 tfPosition;
out vec3 tfNormal;

bool anyNan(vec3 x) { return any(isnan(x)); }

#include "pn.glsl"

vec3 corner(int k) {
    int i = gl_InstanceID * 6 + k;
    return texelFetch(uCorners, ivec2(i % uCornersWidth, i / uCornersWidth), 0).xyz;
}

void main() {
    vec3 p0 = corner(0);
    PnControl c = pnControl(p0, corner(1), corner(2), corner(3), corner(4), corner(5));
    vec3 position = pnPosition(c, p0, aLattice.x, aLattice.y, aLattice.z);
    vec3 normal = pnNormal(c, aLattice.x, aLattice.y, aLattice.z);
    tfPosition = position;
    tfNormal = normal;
    vec4 viewPos = uModelView * vec4(position, 1.0);
    vViewPos = viewPos.xyz;
    vViewNormal = uNormalMatrix * normal;
    gl_Position = uProjection * viewPos;
}
