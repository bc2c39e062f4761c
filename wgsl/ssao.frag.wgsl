// SSAO (ssao.wgsl), textureLoad: depth from R32F, normals from the float G-buffer, kernel and
// noise from float textures.
// Overrides: SAMPLES. WebGPU's G-buffer is float (gbuffer.wgsl).
// Defaults when the pipeline sets no constants: the AoParams defaults.
// The pixel is made y up from uSize.y, the height of the output (texel.wgsl); the kernel and
// the noise are CPU tables, read by their rows as uploaded (texel.wgsl loadTable).

override SAMPLES: i32 = 16;

struct FragmentUniforms {
    uSize: vec4f,          // (w, h, 1/w, 1/h)
    uProjInfo: vec4f,      // view.xy = (uv * xy + zw) * depth
    uParams: vec4f,        // (R, depth bias in pixels, intensity, far)
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uDepth: texture_2d<f32>;    // R32F linear depth, 0 = background
@group(1) @binding(2) var uNormals: texture_2d<f32>;  // G-buffer: view normal .xyz
@group(1) @binding(3) var uKernel: texture_2d<f32>;   // SAMPLES x 1 RGBA32F (x, y, z, 0)
@group(1) @binding(4) var uNoise: texture_2d<f32>;    // 4 x 4 RGBA32F (cos, sin, 0, 0)

#include "texel.wgsl"
#include "gbuffer.wgsl"
#include "view.wgsl"

fn depthAt(pix: vec2f) -> f32 {
    return loadUp(uDepth, vec2i(pix)).x;
}

fn normalAt(pix: vec2f) -> vec3f {
    return unitNormal(gbufferNormal(loadUp(uNormals, vec2i(pix))));
}

fn kernelAt(i: i32) -> vec3f {
    return loadTable(uKernel, vec2i(i, 0)).xyz;
}

fn noiseAt(pix: vec2f) -> vec2f {
    // GLSL mod(pix, 4.0).
    return loadTable(uNoise, vec2i(pix - 4.0 * floor(pix / 4.0))).xy;
}

#include "ssao.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let pix = yUpPixel(pos, u.uSize.y);
    let d = depthAt(pix);
    if (d <= 0.0) {
        return vec4f(1.0);
    }
    return vec4f(ssao(pix, d, u.uSize, u.uProjInfo, u.uParams));
}
