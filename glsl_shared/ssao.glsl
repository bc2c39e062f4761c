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
//   #define SAMPLES                 the kernel size (a constant loop bound)
//   float depthAt(vec2 pix);        linear view depth at pixel pix, 0 = background
//   vec3 normalAt(vec2 pix);        the G-buffer's unit view-space normal there
//   vec3 kernelAt(int i);           kernel point i: along the tangent, the bitangent, the normal
//   vec2 noiseAt(vec2 pix);         the rotation (cos, sin) of pixel pix (4x4 tiled)

#include "view.glsl"

// The AO of pixel pix at linear depth d > 0: clamp(1 - intensity * occluded fraction, 0, 1).
// params = (R, depth bias in pixels, intensity, far).
float ssao(vec2 pix, float d, vec4 size, vec4 proj, vec4 params) {
    float R = params.x;
    vec3 P = viewPos(pix, d, size, proj);
    vec3 N = normalAt(pix);
    vec2 rot = noiseAt(pix);
    vec3 T = vec3(rot, 0.0) - N * dot(vec3(rot, 0.0), N);
    if (dot(T, T) < 1e-4) {
        vec3 r2 = vec3(-rot.y, rot.x, 0.0);
        T = r2 - N * dot(r2, N);
    }
    T = normalize(T);
    vec3 B = cross(N, T);
    float cosv = max(dot(N, normalize(-P)), 0.05);
    // Depth change per unit depth over the bias and the slope term (one pixel spans
    // proj.y / h view units at depth 1).
    float footprint = proj.y * size.w;
    float margin = footprint * (params.y + 0.5 * sqrt(1.0 - cosv * cosv) / cosv);
    float occ = 0.0;
    for (int i = 0; i < SAMPLES; i++) {
        vec3 k = kernelAt(i);
        vec3 S = P + (T * k.x + B * k.y + N * k.z) * R;
        float sz = -S.z;
        if (sz <= 0.0) continue;
        vec2 suv = (S.xy / sz - proj.zw) / proj.xy;
        vec2 sp = floor(suv * size.xy);
        if (!inside(sp, size)) continue;
        float sd = depthAt(sp);
        if (sd <= 0.0) continue;
        if (sd < sz - margin * sd) {
            occ += clamp(2.5 - abs(d - sd) / R, 0.0, 1.0);
        }
    }
    occ /= float(SAMPLES);
    return clamp(1.0 - params.z * occ, 0.0, 1.0);
}
