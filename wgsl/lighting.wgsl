// The lighting of the shade pass and of the AO composite (src/passes/shade.rs,
// src/passes/ao/composite.rs record these constants): a headlight-style directional light in
// view space on one albedo, a quarter of it ambient.
//
// Needs nothing from the entry file.

const kLightDir = vec3f(0.3, 0.5, 0.8);
const kAlbedo = vec3f(0.80, 0.78, 0.74);
const kBackground = vec3f(0.08, 0.09, 0.11);

// The colour of a surface with view-space normal n (any length but zero).
fn lit(n: vec3f) -> vec3f {
    let diffuse = max(dot(normalize(n), normalize(kLightDir)), 0.0);
    return kAlbedo * (0.25 + 0.75 * diffuse);
}
