// HBAO+ deinterleave (interleave.wgsl): one draw fills 8 layers of the R32F array (MRT),
// slices uFirstSlice .. uFirstSlice + 7, textureLoad. Pixels past the image edge give depth 0
// (background).
// The output is one quarter-resolution layer: its height, for the y-up texel q, is
// ceil(uSize.y / 4) (src/passes/ao/hbao_plus.rs: height.div_ceil(4)); the GLSL's only size
// source is uSize (full resolution), and this pass binds no texture of the output's size.
// (8 R32F attachments: 32 bytes a sample, WebGPU's baseline maxColorAttachmentBytesPerSample.)

struct FragmentUniforms {
    uSize: vec4f,          // full resolution (w, h, 1/w, 1/h)
    uFirstSlice: f32,
}
@group(1) @binding(0) var<uniform> u: FragmentUniforms;
@group(1) @binding(1) var uDepth: texture_2d<f32>;  // R32F linear depth

struct Slices {
    @location(0) oSlice0: f32,
    @location(1) oSlice1: f32,
    @location(2) oSlice2: f32,
    @location(3) oSlice3: f32,
    @location(4) oSlice4: f32,
    @location(5) oSlice5: f32,
    @location(6) oSlice6: f32,
    @location(7) oSlice7: f32,
}

#include "texel.wgsl"
#include "interleave.wgsl"
#include "view.wgsl"

fn fetchSlice(q: vec2f, k: f32) -> f32 {
    let p = slicePixel(q, k);
    if (inside(p, u.uSize)) {
        return loadUp(uDepth, vec2i(p)).x;
    }
    return 0.0;
}

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> Slices {
    let q = yUpPixel(pos, ceil(u.uSize.y * 0.25));
    var o: Slices;
    o.oSlice0 = fetchSlice(q, u.uFirstSlice + 0.0);
    o.oSlice1 = fetchSlice(q, u.uFirstSlice + 1.0);
    o.oSlice2 = fetchSlice(q, u.uFirstSlice + 2.0);
    o.oSlice3 = fetchSlice(q, u.uFirstSlice + 3.0);
    o.oSlice4 = fetchSlice(q, u.uFirstSlice + 4.0);
    o.oSlice5 = fetchSlice(q, u.uFirstSlice + 5.0);
    o.oSlice6 = fetchSlice(q, u.uFirstSlice + 6.0);
    o.oSlice7 = fetchSlice(q, u.uFirstSlice + 7.0);
    return o;
}
