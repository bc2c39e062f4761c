// SSAO (src/passes/ao/ssao.rs): SAMPLES kernel points in the normal-oriented hemisphere
// (cosine-weighted directions, lengths sqrt(u) R: the fraction of occluded samples estimates
// the obscurance with W(d) = 1 - d²/R²), rotated about the normal by 4x4 noise. A sample is
// occluded when the depth buffer is in front of it by more than the depth bias, weighted by the
// range check: 1 while the stored surface lies within 1.5 R in depth of the centre, falling
// linearly to 0 at 2.5 R. A surface much farther in front is not what blocks a ray of length R
// from the centre (counting it draws halos round nearer objects: the smoothstep(R / Δ) check
// before this one counted an object 4 R away at 0.16); the ramp reaches past R because a
// blocker within R of the centre, seen at a grazing angle, can lie well in front of the sample
// along the view ray. 2.5 R: where the walls of `hall` read unbiased against the on-screen
// truth (README: 2.25 R under-occludes them by 0.02, 3 R over-occludes by 0.04).
// The depth bias is measured in pixels of the footprint at the sample's depth (the depth a
// surface facing the viewer changes over that many pixels), plus half a pixel's depth change of
// a surface tilted like the centre's: NEAREST reads the depth at the texel centre, not where the
// sample projects.
//
// Before the #include, the entry file defines:
//   override SAMPLES: i32               the kernel size (the loop bound)
//   fn depthAt(pix: vec2f) -> f32       linear view depth at y-up pixel pix, 0 = background
//   fn normalAt(pix: vec2f) -> vec3f    the G-buffer's unit view-space normal there
//   fn kernelAt(i: i32) -> vec3f        kernel point i: along the tangent, the bitangent, the normal
//   fn noiseAt(pix: vec2f) -> vec2f     the rotation (cos, sin) of pixel pix (4x4 tiled)

#include "view.wgsl"

// The AO of pixel pix at linear depth d > 0: clamp(1 - intensity * occluded fraction, 0, 1).
// params = (R, depth bias in pixels, intensity, far).
fn ssao(pix: vec2f, d: f32, size: vec4f, proj: vec4f, params: vec4f) -> f32 {
    let R = params.x;
    let P = viewPos(pix, d, size, proj);
    let N = normalAt(pix);
    let rot = noiseAt(pix);
    var T = vec3f(rot, 0.0) - N * dot(vec3f(rot, 0.0), N);
    if (dot(T, T) < 1e-4) {
        let r2 = vec3f(-rot.y, rot.x, 0.0);
        T = r2 - N * dot(r2, N);
    }
    T = normalize(T);
    let B = cross(N, T);
    let cosv = max(dot(N, normalize(-P)), 0.05);
    // Depth change per unit depth over the bias and the slope term (one pixel spans
    // proj.y / h view units at depth 1).
    let footprint = proj.y * size.w;
    let margin = footprint * (params.y + 0.5 * sqrt(1.0 - cosv * cosv) / cosv);
    var occ: f32 = 0.0;
    for (var i: i32 = 0; i < SAMPLES; i++) {
        let k = kernelAt(i);
        let S = P + (T * k.x + B * k.y + N * k.z) * R;
        let sz = -S.z;
        if (sz <= 0.0) { continue; }
        let suv = (S.xy / sz - proj.zw) / proj.xy;
        let sp = floor(suv * size.xy);
        if (!inside(sp, size)) { continue; }
        let sd = depthAt(sp);
        if (sd <= 0.0) { continue; }
        if (sd < sz - margin * sd) {
            occ += clamp(2.5 - abs(d - sd) / R, 0.0, 1.0);
        }
    }
    occ /= f32(SAMPLES);
    return clamp(1.0 - params.z * occ, 0.0, 1.0);
}
