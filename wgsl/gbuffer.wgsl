// Reading a texel g of the geometry pass's G-buffer (src/passes/geometry.rs): (view-space unit
// normal, linear depth; depth 0 = background). WebGPU renders into float targets in its core,
// so there is only glsl_shared/gbuffer.glsl's float layout here (webgl1's RGBA8 packing is not
// ported: no WebGPU tier needs it).
//
// Needs nothing from the entry file.

fn gbufferNormal(g: vec4f) -> vec3f {
    return g.xyz;
}

fn gbufferCovered(g: vec4f) -> bool {
    return g.w > 0.0;
}
