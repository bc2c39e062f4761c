// HBAO's horizon march (src/passes/ao/hbao.rs; HBAO+ in src/passes/ao/hbao_plus.rs): DIRECTIONS
// image-space directions rotated by the jitter, STEPS samples each at stratified, jittered
// distances t^2 R; normals reconstructed from depth. Horizon integral of GTAO (Jimenez et al. 2016) with
// the falloff: each direction is one side of the slice through the view vector; each new
// lowest horizon angle theta adds W(d) (G(theta_prev) - G(theta)), weighted by the projected
// normal's length: the cosine-weighted obscurance.
//
// Before the #include, the entry file defines:
//   override DIRECTIONS: i32, STEPS: i32   the loop bounds
//   override FULL_RES_FIRST_STEP: i32      1: the first step reads depthAt (HBAO+), 0: the grid (HBAO)
//   override FIRST_GRID_STEP: i32          the first step on the grid: FULL_RES_FIRST_STEP
//   fn depthAt(pix: vec2f) -> f32          linear view depth at full-resolution y-up pixel pix,
//                                          0 = background
//   fn cellDepthAt(cell: vec2f) -> f32     linear view depth at a cell of the march grid (below)
//
// The thesis' faults (src/thesis/faults.rs) are glsl_shared/horizon.glsl's only: they are of
// its GL code, and webgpu reproduces none.

#include "view.wgsl"

// The grid the march steps over, cell c being pixel c * scale + offset: HBAO's cells are the
// full-resolution pixels (size = the image's, scale 1, offset 0); HBAO+'s the texels of one
// quarter-resolution slice (size = the slice's, scale 4, offset = the slice's place in its 4x4
// block).
struct Grid {
    size: vec4f,
    scale: f32,
    offset: vec2f,
}

fn cellPixel(cell: vec2f, grid: Grid) -> vec2f {
    return cell * grid.scale + grid.offset;
}

// The nearer of the two one-pixel differences along dir (a missing neighbour gives the other).
fn minDiff(P: vec3f, pix: vec2f, dir: vec2f, size: vec4f, proj: vec4f) -> vec3f {
    let pa = pix + dir;
    let pb = pix - dir;
    var da: f32 = 0.0;
    if (inside(pa, size)) { da = depthAt(pa); }
    var db: f32 = 0.0;
    if (inside(pb, size)) { db = depthAt(pb); }
    if (da <= 0.0 && db <= 0.0) { return vec3f(0.0); }
    let va = viewPos(pa, da, size, proj) - P;
    let vb = P - viewPos(pb, db, size, proj);
    if (da <= 0.0) { return vb; }
    if (db <= 0.0) { return va; }
    return select(vb, va, dot(va, va) < dot(vb, vb));
}

fn reconstructNormal(P: vec3f, pix: vec2f, size: vec4f, proj: vec4f) -> vec3f {
    let dx = minDiff(P, pix, vec2f(1.0, 0.0), size, proj);
    let dy = minDiff(P, pix, vec2f(0.0, 1.0), size, proj);
    return unitNormal(cross(dx, dy));
}

// A sample's offset snapped to the grid: rounded (floor(x + 0.5), as the GLSL writes it: GLSL
// ES 1.00 has no round).
fn snapOffset(v: vec2f) -> vec2f {
    return floor(v + 0.5);
}

// Cosine-weighted measure of the slice directions between the view vector (theta = 0) and
// theta on one side, for a normal at signed angle n in the slice (Jimenez et al. 2016, GTAO).
fn horizonArc(theta: f32, n: f32) -> f32 {
    return (-cos(2.0 * theta - n) + cos(n) + 2.0 * theta * sin(n)) * 0.25;
}

// One sample of a direction (at pixel sp, linear depth sd) against the horizon so far: the
// lowest horizon angle top from the view vector and G at it, the occlusion gathered and the
// squared distance of the last sample read, in the slice whose normal lies at signed angle n
// (projected length npLen). Skipped: background, at or past R, under the angle bias.
// (GLSL's inout parameters are pointers to the caller's function variables.)
fn addSample(sp: vec2f, sd: f32, P: vec3f, N: vec3f, Vv: vec3f, n: f32, npLen: f32, R2: f32,
             bias: f32, size: vec4f, proj: vec4f, top: ptr<function, f32>,
             gTop: ptr<function, f32>, occDir: ptr<function, f32>,
             vvPrev: ptr<function, f32>) {
    if (sd <= 0.0) { return; }
    let V = viewPos(sp, sd, size, proj) - P;
    let vv = dot(V, V);
    if (vv >= R2 || vv <= 0.0) { return; }
    let vvLast = *vvPrev;
    *vvPrev = vv;
    let invLen = inverseSqrt(vv);
    // Angle bias: only samples more than asin(bias) above the tangent plane occlude.
    let sinE = dot(N, V) * invLen;
    if (sinE <= bias) { return; }
    var theta = acos(clamp(dot(V, Vv) * invLen, -1.0, 1.0));
    // Snapping to a texel moves the sample off the slice; past the normal, place it in the
    // slice by its elevation above the tangent plane (exact for samples in the slice; never
    // below the angle that elevation has in the slice).
    if (theta >= n) {
        theta = max(theta, n + acos(clamp(sinE / max(npLen, 1e-4), -1.0, 1.0)));
    }
    if (theta < *top) {
        let g = horizonArc(theta, n);
        // The falloff's mean over the two ends of the gap the ray lands in.
        *occDir += (1.0 - 0.5 * (vvLast + vv) / R2) * (*gTop - g);
        *top = theta;
        *gTop = g;
    }
}

// The AO of full-resolution pixel pix, at linear depth d > 0 and cell `cell` of the grid, with
// jitter jit = (cos, sin, start): clamp(1 - intensity * occlusion, 0, 1). params = (R, angle
// bias sine, intensity, far); radiusToScreen = R in pixels at depth 1.
fn horizonAo(pix: vec2f, cell: vec2f, d: f32, jit: vec3f, grid: Grid, size: vec4f, proj: vec4f,
             params: vec4f, radiusToScreen: f32) -> f32 {
    let P = viewPos(pix, d, size, proj);
    let N = reconstructNormal(P, pix, size, proj);
    let R2 = params.x * params.x;
    let bias = params.y;
    // R in cells at this depth.
    let radiusCells = radiusToScreen / d * (1.0 / grid.scale);
    let Vv = normalize(-P);
    var occ: f32 = 0.0;
    for (var i: i32 = 0; i < DIRECTIONS; i++) {
        let angle = 6.28318530718 / f32(DIRECTIONS) * f32(i);
        let d0 = vec2f(cos(angle), sin(angle));
        let dir = vec2f(d0.x * jit.x - d0.y * jit.y, d0.x * jit.y + d0.y * jit.x);
        // The slice through the view vector and this screen direction (GTAO): the normal's
        // projection into it (length npLen, signed angle n from the view vector).
        let dirV = vec3f(dir, 0.0);
        let ortho = normalize(dirV - Vv * dot(dirV, Vv));
        let axis = cross(ortho, Vv);
        let np = N - axis * dot(N, axis);
        let npLen = length(np);
        let n = sign(dot(ortho, np)) * acos(clamp(dot(np, Vv) / max(npLen, 1e-4), -1.0, 1.0));
        // Horizon angle from the view vector: starts at the tangent plane.
        var top = n + 1.57079632679;
        var gTop = horizonArc(top, n);
        var occDir: f32 = 0.0;
        // Squared distance of the last sample read: a ray between the previous horizon and a
        // new one passes over that sample and stops by the new one, so its falloff lies
        // between the two (the new sample's alone under-counts: 71 % found instead of 80 %).
        var vvPrev: f32 = 0.0;
        // Sample j at t^2 R, t = (j + jitter) / STEPS: stratified, denser near the pixel,
        // where a crease's nearest occluders are (t R spacing found 72 % of hall's occlusion at
        // 16x8, t^2 R 80 %); at least one pixel out, so that the first sample leaves the pixel.
        if (FULL_RES_FIRST_STEP != 0) {
            // HBAO+: its first step from the full-resolution depth. A cell is grid.scale pixels,
            // and a first step of a whole cell steps over the crease beside the pixel (73.6 % of
            // hall's occlusion found at 16x8 that way, 77.2 % this way; README).
            let t = jit.z / f32(STEPS);
            let rayPx = max(t * t * radiusCells * grid.scale, 1.0);
            let sp = pix + snapOffset(rayPx * dir);
            if (inside(sp, size)) {
                addSample(sp, depthAt(sp), P, N, Vv, n, npLen, R2, bias, size, proj, &top, &gTop, &occDir,
                          &vvPrev);
            }
        }
        for (var j: i32 = FIRST_GRID_STEP; j < STEPS; j++) {
            // On the grid, sample j at least j + 1 - FIRST_GRID_STEP cells out, so that where
            // R spans few cells samples do not pile onto the same cells.
            let t = (f32(j) + jit.z) / f32(STEPS);
            let ray = max(t * t * radiusCells, f32(j + 1 - FIRST_GRID_STEP));
            let sc = cell + snapOffset(ray * dir);
            if (!inside(sc, grid.size)) { continue; }
            let sp = cellPixel(sc, grid);
            if (!inside(sp, size)) { continue; }
            addSample(sp, cellDepthAt(sc), P, N, Vv, n, npLen, R2, bias, size, proj, &top, &gTop, &occDir,
                      &vvPrev);
        }
        occ += npLen * occDir;
    }
    occ *= 2.0 / f32(DIRECTIONS);
    return clamp(1.0 - params.z * occ, 0.0, 1.0);
}
