// Cross-bilateral blur of the AO, one direction (src/passes/ao/blur.rs; run twice: x, then y).
// Weights exp2(-r² / (2 σ²) - ((d - d0) · sharpness)²), σ = BLUR_RADIUS / 2 (nvpro-samples
// gl_ssao); background and off-image taps are skipped.
//
// Before the #include, the entry file defines:
//   override BLUR_RADIUS: i32           taps each side (the loop bound; 0: no blur)
//   fn depthAt(pix: vec2f) -> f32       linear view depth at y-up pixel pix, 0 = background
//   fn aoAt(pix: vec2f) -> f32          the AO to blur there

#include "view.wgsl"

// The blurred AO at pixel pix along direction (1, 0) or (0, 1) of a size.xy image.
fn bilateralBlur(pix: vec2f, direction: vec2f, size: vec4f, sharpness: f32) -> f32 {
    var c = aoAt(pix);
    let dc = depthAt(pix);
    // GLSL: #if BLUR_RADIUS > 0 (sigma and falloff are computed only inside it: with
    // BLUR_RADIUS 0 the falloff would be 1 / 0).
    if (BLUR_RADIUS > 0) {
        if (dc > 0.0) {
            let sigma = f32(BLUR_RADIUS) * 0.5;
            let falloff = 1.0 / (2.0 * sigma * sigma);
            var total = c;
            var wsum: f32 = 1.0;
            for (var i: i32 = 1; i <= BLUR_RADIUS; i++) {
                let r = f32(i);
                for (var s: i32 = 0; s < 2; s++) {
                    let sp = pix + direction * select(-r, r, s == 0);
                    if (!inside(sp, size)) { continue; }
                    let sd = depthAt(sp);
                    if (sd <= 0.0) { continue; }
                    let dd = (sd - dc) * sharpness;
                    let w = exp2(-r * r * falloff - dd * dd);
                    total += aoAt(sp) * w;
                    wsum += w;
                }
            }
            c = total / wsum;
        }
    }
    return c;
}
