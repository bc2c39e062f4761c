// HBAO's horizon march (src/passes/ao/hbao.rs; HBAO+ in src/passes/ao/hbao_plus.rs): DIRECTIONS
// image-space directions rotated by the jitter, STEPS samples each at stratified, jittered
// distances t^2 R; normals reconstructed from depth. Horizon integral of GTAO (Jimenez et al. 2016) with
// the falloff: each direction is one side of the slice through the view vector; each new
// lowest horizon angle theta adds W(d) (G(theta_prev) - G(theta)), weighted by the projected
// normal's length: the cosine-weighted obscurance.
//
// Before the #include, the entry file defines:
//   #define DIRECTIONS, STEPS       the loop bounds
//   #define FULL_RES_FIRST_STEP     1: the first step reads depthAt (HBAO+), 0: the grid (HBAO)
//   #define FIRST_GRID_STEP         the first step on the grid: FULL_RES_FIRST_STEP
//   float depthAt(vec2 pix);        linear view depth at full-resolution pixel pix, 0 = background
//   float cellDepthAt(vec2 cell);   linear view depth at a cell of the march grid (below)

#include "view.glsl"

// The grid the march steps over, cell c being pixel c * scale + offset: HBAO's cells are the
// full-resolution pixels (size = the image's, scale 1, offset 0); HBAO+'s the texels of one
// quarter-resolution slice (size = the slice's, scale 4, offset = the slice's place in its 4x4
// block).
struct Grid {
    vec4 size;
    float scale;
    vec2 offset;
};

vec2 cellPixel(vec2 cell, Grid grid) {
    return cell * grid.scale + grid.offset;
}

// The nearer of the two one-pixel differences along dir (a missing neighbour gives the other).
vec3 minDiff(vec3 P, vec2 pix, vec2 dir, vec4 size, vec4 proj) {
    vec2 pa = pix + dir;
    vec2 pb = pix - dir;
    float da = inside(pa, size) ? depthAt(pa) : 0.0;
    float db = inside(pb, size) ? depthAt(pb) : 0.0;
    if (da <= 0.0 && db <= 0.0) return vec3(0.0);
    vec3 va = viewPos(pa, da, size, proj) - P;
    vec3 vb = P - viewPos(pb, db, size, proj);
    if (da <= 0.0) return vb;
    if (db <= 0.0) return va;
    return dot(va, va) < dot(vb, vb) ? va : vb;
}

vec3 reconstructNormal(vec3 P, vec2 pix, vec4 size, vec4 proj) {
    vec3 dx = minDiff(P, pix, vec2(1.0, 0.0), size, proj);
    vec3 dy = minDiff(P, pix, vec2(0.0, 1.0), size, proj);
    return unitNormal(cross(dx, dy));
}

// A sample's offset snapped to the grid: rounded (floor(x + 0.5): GLSL ES 1.00 has no round),
// or, reproducing the thesis' fault (src/thesis/faults.rs), floored.
vec2 snapOffset(vec2 v) {
#ifdef THESIS_FLOOR_FOR_ROUND
    return floor(v);
#else
    return floor(v + 0.5);
#endif
}

// Cosine-weighted measure of the slice directions between the view vector (theta = 0) and
// theta on one side, for a normal at signed angle n in the slice (Jimenez et al. 2016, GTAO).
float horizonArc(float theta, float n) {
    return (-cos(2.0 * theta - n) + cos(n) + 2.0 * theta * sin(n)) * 0.25;
}

// One sample of a direction (at pixel sp, linear depth sd) against the horizon so far: the
// lowest horizon angle top from the view vector and G at it, the occlusion gathered and the
// squared distance of the last sample read, in the slice whose normal lies at signed angle n
// (projected length npLen). Skipped: background, at or past R, under the angle bias.
void addSample(vec2 sp, float sd, vec3 P, vec3 N, vec3 Vv, float n, float npLen, float R2,
               float bias, vec4 size, vec4 proj, inout float top, inout float gTop,
               inout float occDir, inout float vvPrev) {
    if (sd <= 0.0) return;
    vec3 V = viewPos(sp, sd, size, proj) - P;
    float vv = dot(V, V);
    if (vv >= R2 || vv <= 0.0) return;
    float vvLast = vvPrev;
    vvPrev = vv;
    float invLen = inversesqrt(vv);
    // Angle bias: only samples more than asin(bias) above the tangent plane occlude.
    float sinE = dot(N, V) * invLen;
    if (sinE <= bias) return;
    float theta = acos(clamp(dot(V, Vv) * invLen, -1.0, 1.0));
    // Snapping to a texel moves the sample off the slice; past the normal, place it in the
    // slice by its elevation above the tangent plane (exact for samples in the slice; never
    // below the angle that elevation has in the slice).
    if (theta >= n) {
        theta = max(theta, n + acos(clamp(sinE / max(npLen, 1e-4), -1.0, 1.0)));
    }
    if (theta < top) {
        float g = horizonArc(theta, n);
        // The falloff's mean over the two ends of the gap the ray lands in.
        occDir += (1.0 - 0.5 * (vvLast + vv) / R2) * (gTop - g);
        top = theta;
        gTop = g;
    }
}

// The AO of full-resolution pixel pix, at linear depth d > 0 and cell `cell` of the grid, with
// jitter jit = (cos, sin, start): clamp(1 - intensity * occlusion, 0, 1). params = (R, angle
// bias sine, intensity, far); radiusToScreen = R in pixels at depth 1.
float horizonAo(vec2 pix, vec2 cell, float d, vec3 jit, Grid grid, vec4 size, vec4 proj,
                vec4 params, float radiusToScreen) {
    vec3 P = viewPos(pix, d, size, proj);
    vec3 N = reconstructNormal(P, pix, size, proj);
    float R2 = params.x * params.x;
    float bias = params.y;
    // R in cells at this depth.
    float radiusCells = radiusToScreen / d * (1.0 / grid.scale);
    vec3 Vv = normalize(-P);
    float occ = 0.0;
    for (int i = 0; i < DIRECTIONS; i++) {
        float angle = 6.28318530718 / float(DIRECTIONS) * float(i);
        vec2 d0 = vec2(cos(angle), sin(angle));
        vec2 dir = vec2(d0.x * jit.x - d0.y * jit.y, d0.x * jit.y + d0.y * jit.x);
        // The slice through the view vector and this screen direction (GTAO): the normal's
        // projection into it (length npLen, signed angle n from the view vector).
        vec3 dirV = vec3(dir, 0.0);
        vec3 ortho = normalize(dirV - Vv * dot(dirV, Vv));
        vec3 axis = cross(ortho, Vv);
        vec3 np = N - axis * dot(N, axis);
        float npLen = length(np);
        float n = sign(dot(ortho, np)) * acos(clamp(dot(np, Vv) / max(npLen, 1e-4), -1.0, 1.0));
        // Horizon angle from the view vector: starts at the tangent plane.
        float top = n + 1.57079632679;
        float gTop = horizonArc(top, n);
        float occDir = 0.0;
        // Squared distance of the last sample read: a ray between the previous horizon and a
        // new one passes over that sample and stops by the new one, so its falloff lies
        // between the two (the new sample's alone under-counts: 71 % found instead of 80 %).
        float vvPrev = 0.0;
        // Sample j at t^2 R, t = (j + jitter) / STEPS: stratified, denser near the pixel,
        // where a crease's nearest occluders are (t R spacing found 72 % of hall's occlusion at
        // 16x8, t^2 R 80 %); at least one pixel out, so that the first sample leaves the pixel.
#if FULL_RES_FIRST_STEP
        // HBAO+: its first step from the full-resolution depth. A cell is grid.scale pixels,
        // and a first step of a whole cell steps over the crease beside the pixel (73.6 % of
        // hall's occlusion found at 16x8 that way, 77.2 % this way; README).
        {
            float t = jit.z / float(STEPS);
            float rayPx = max(t * t * radiusCells * grid.scale, 1.0);
            vec2 sp = pix + snapOffset(rayPx * dir);
            if (inside(sp, size)) {
#ifdef THESIS_LINEAR_PACKED_DEPTH
                float sd = depthAt(pix + rayPx * dir);
#else
                float sd = depthAt(sp);
#endif
                addSample(sp, sd, P, N, Vv, n, npLen, R2, bias, size, proj, top, gTop, occDir,
                          vvPrev);
            }
        }
#endif
        for (int j = FIRST_GRID_STEP; j < STEPS; j++) {
            // On the grid, sample j at least j + 1 - FIRST_GRID_STEP cells out, so that where
            // R spans few cells samples do not pile onto the same cells.
            float t = (float(j) + jit.z) / float(STEPS);
            float ray = max(t * t * radiusCells, float(j + 1 - FIRST_GRID_STEP));
            vec2 sc = cell + snapOffset(ray * dir);
            if (!inside(sc, grid.size)) continue;
            vec2 sp = cellPixel(sc, grid);
            if (!inside(sp, size)) continue;
#ifdef THESIS_LINEAR_PACKED_DEPTH
            // The thesis' fault (src/thesis/faults.rs): the packed depth read at the sample's
            // own position through a LINEAR sampler, which blends neighbouring texels' bytes.
            float sd = cellDepthAt(cell + ray * dir);
#else
            float sd = cellDepthAt(sc);
#endif
            addSample(sp, sd, P, N, Vv, n, npLen, R2, bias, size, proj, top, gTop, occDir,
                      vvPrev);
        }
        occ += npLen * occDir;
    }
    occ *= 2.0 / float(DIRECTIONS);
    return clamp(1.0 - params.z * occ, 0.0, 1.0);
}
