// HBAO+'s 4x4 interleave (src/passes/ao/hbao_plus.rs): pixel (x, y) belongs to slice
// k = 4 (y mod 4) + (x mod 4); texel q of slice k is pixel 4q + (k mod 4, k div 4). Every value
// is a small integer, exact in a float. Pixels and texels are y up (texel.wgsl), as in GLSL.
// GLSL's mod(a, b) is written out as a - b * floor(a / b) (WGSL's % truncates).
//
// Needs nothing from the entry file.

fn sliceOf(pix: vec2f) -> f32 {
    let off = pix - 4.0 * floor(pix / 4.0);
    return off.y * 4.0 + off.x;
}

// Slice k's place in its 4x4 block.
fn sliceOffset(k: f32) -> vec2f {
    return vec2f(k - 4.0 * floor(k / 4.0), floor(k * 0.25));
}

// The pixel that texel q of slice k holds.
fn slicePixel(q: vec2f, k: f32) -> vec2f {
    return q * 4.0 + sliceOffset(k);
}

// The slice texel that holds pixel pix.
fn sliceTexel(pix: vec2f) -> vec2f {
    return floor(pix * 0.25);
}

// The interleave check (slice_check.frag.wgsl): slice k writes k / 255 where its texel holds
// id k, 1 where it holds another.
fn sliceCheck(id: f32, k: f32) -> f32 {
    if (abs(id - k) < 0.25) {
        return k / 255.0;
    }
    return 1.0;
}
