// Reading a texel g of the geometry pass's G-buffer (src/passes/geometry.rs): the float layout
// (view-space normal, linear depth; depth 0 = background) or the RGBA8 one (n * 0.5 + 0.5,
// alpha 1 where covered; the depth is packed in a second target). WebGPU's G-buffer is always
// float (float-renderable targets): PACKED_NORMALS is 0 there; the RGBA8 branch is kept only so
// that the library matches glsl_shared/gbuffer.glsl.
//
// Before the #include, the entry file defines:
//   override PACKED_NORMALS: i32    1: the RGBA8 layout; 0: the float one (WebGPU: 0)

#include "packing.wgsl"

// The normal as stored (unit within the storage's precision).
fn gbufferNormal(g: vec4f) -> vec3f {
    if (PACKED_NORMALS != 0) {
        return unpackNormal(g);
    }
    return g.xyz;
}

fn gbufferCovered(g: vec4f) -> bool {
    if (PACKED_NORMALS != 0) {
        return g.w > 0.5;
    }
    return g.w > 0.0;
}
