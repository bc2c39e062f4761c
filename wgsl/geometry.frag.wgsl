// Geometry pass: G-buffer texel = (view-space unit normal, linear view depth); depth 0 marks
// background (the target is cleared to 0). WebGPU always has float targets, so the pass asks
// for layout 0 only; uOutput and uFar are declared as glsl_es2/geometry.frag declares them (its
// RGBA8 layouts 1 and 2) so that the pass sets the same uniforms under every profile.

struct FragmentUniforms {
    uOutput: i32,
    uFar: f32,
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;

#include "view.wgsl"

@fragment
fn fs_main(@location(0) vViewPos: vec3f, @location(1) vViewNormal: vec3f) -> @location(0) vec4f {
    // Unused, as in gl4; read so that the binding is statically used (a pipeline with
    // layout "auto" would otherwise leave it out of the bind group layout).
    _ = u.uOutput;
    return vec4f(unitNormal(vViewNormal), -vViewPos.z);
}
