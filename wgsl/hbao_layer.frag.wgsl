// HBAO+ ("cache-aware HBAO", nvpro-samples gl_ssao): HBAO (horizon.wgsl) on layer uLayer of
// the deinterleaved depth array, marching its quarter-resolution texels, with the layer's
// jitter as a per-draw constant; normals reconstructed from the full-resolution depth.
// textureLoad. Overrides: DIRECTIONS, STEPS, FULL_RES_FIRST_STEP, FIRST_GRID_STEP.
// Defaults when the pipeline sets no constants: the AoParams defaults.
// The output is one quarter-resolution layer: the texel q is made y up from uQuarterSize.y,
// its height (texel.wgsl).

override DIRECTIONS: i32 = 8;
override STEPS: i32 = 4;
override FULL_RES_FIRST_STEP: i32 = 1;
override FIRST_GRID_STEP: i32 = 1;

struct FragmentUniforms {
    uLayer: f32,           // this slice
    uSize: vec4f,          // full resolution (w, h, 1/w, 1/h)
    uQuarterSize: vec4f,   // (qw, qh, 1/qw, 1/qh)
    uProjInfo: vec4f,
    uParams: vec4f,        // (R, bias, intensity, far)
    uRadiusToScreen: f32,
    uJitter: vec4f,        // (cos, sin, r, 0) of this slice
    uOffset: vec2f,        // (k mod 4, k div 4)
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
// the 16 quarter-resolution R32F slices, one a layer
@group(1) @binding(1) var uSliceDepth: texture_2d_array<f32>;
@group(1) @binding(2) var uDepth: texture_2d<f32>;  // full-resolution R32F linear depth

#include "texel.wgsl"

fn depthAt(pix: vec2f) -> f32 {
    return loadUp(uDepth, vec2i(pix)).x;
}

fn cellDepthAt(q: vec2f) -> f32 {
    return loadUpLayer(uSliceDepth, vec2i(q), i32(u.uLayer)).x;
}

#include "horizon.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let q = yUpPixel(pos, u.uQuarterSize.y);
    let slice = Grid(u.uQuarterSize, 4.0, u.uOffset);
    let pix = cellPixel(q, slice);
    if (!inside(pix, u.uSize)) {
        return vec4f(1.0);
    }
    let d = cellDepthAt(q);
    if (d <= 0.0) {
        return vec4f(1.0);
    }
    return vec4f(horizonAo(pix, q, d, u.uJitter.xyz, slice, u.uSize, u.uProjInfo, u.uParams,
                           u.uRadiusToScreen));
}
