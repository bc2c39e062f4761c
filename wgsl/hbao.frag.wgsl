// HBAO (horizon.wgsl) at full resolution, textureLoad: depth from R32F, the 4x4 jitter from a
// float texture. Overrides: DIRECTIONS, STEPS, FULL_RES_FIRST_STEP, FIRST_GRID_STEP.
// Defaults when the pipeline sets no constants: the AoParams defaults.
// The pixel is made y up from uSize.y, the height of the output (texel.wgsl); the jitter is a
// CPU table, read by its rows as uploaded (texel.wgsl loadTable).

override DIRECTIONS: i32 = 8;
override STEPS: i32 = 4;
override FULL_RES_FIRST_STEP: i32 = 0;
override FIRST_GRID_STEP: i32 = 0;

struct FragmentUniforms {
    uSize: vec4f,          // (w, h, 1/w, 1/h)
    uProjInfo: vec4f,
    uParams: vec4f,        // (R, bias, intensity, far)
    uRadiusToScreen: f32,  // R in pixels at depth 1
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uDepth: texture_2d<f32>;   // R32F linear depth, 0 = background
@group(1) @binding(2) var uJitter: texture_2d<f32>;  // 4 x 4 RGBA32F (cos, sin, r, 0)

#include "texel.wgsl"

fn depthAt(pix: vec2f) -> f32 {
    return loadUp(uDepth, vec2i(pix)).x;
}

fn cellDepthAt(cell: vec2f) -> f32 {
    return depthAt(cell);
}

#include "horizon.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let pix = yUpPixel(pos, u.uSize.y);
    let d = depthAt(pix);
    if (d <= 0.0) {
        return vec4f(1.0);
    }
    // GLSL mod(pix, 4.0).
    let jit = loadTable(uJitter, vec2i(pix - 4.0 * floor(pix / 4.0))).xyz;
    let pixels = Grid(u.uSize, 1.0, vec2f(0.0));
    return vec4f(horizonAo(pix, pix, d, jit, pixels, u.uSize, u.uProjInfo, u.uParams,
                           u.uRadiusToScreen));
}
