// PN triangles as a compute pass: what a WebGPU port does without tessellation stages. One
// invocation per (patch, lattice point) evaluates the original PN patch there with src/pn/mod.rs
// steps 1-10, its guards, constants and summation order (as glsl_shared/pn.glsl transcribes them
// for gl4 and webgl1), and writes the world position and unit normal into a storage buffer that
// a draw would read as its vertex buffer. src/webgpu/pn.rs runs it.
//
// Buffers are flat f32 arrays (a vec3 in a storage array would be padded to 16 bytes):
//   corners: 18 floats a patch, p0 p1 p2 n0 n1 n2 (world corners, sanitized unit normals);
//   lattice: 3 floats a point, the barycentrics (u, v, w), u weighting corner 0;
//   points:  6 floats a (patch, point), slot patch * points + point: position, normal.
// (`patch` is a reserved word in WGSL: the code calls a patch `tri`.)

@group(0) @binding(0) var<storage, read> corners: array<f32>;
@group(0) @binding(1) var<storage, read> lattice: array<f32>;
@group(0) @binding(2) var<storage, read_write> points: array<f32>;

const ONE_THIRD: f32 = 1.0 / 3.0;
const ONE_SIXTH: f32 = 1.0 / 6.0;
const NORM_MAX: f32 = 8.507059e37;         // 2^126
const EDGE_REL_EPS: f32 = 1.0 / 4194304.0; // 2^-22
const EDGE_MIN_LEN2: f32 = 1e-36;
const FALLBACK_NORMAL: vec3f = vec3f(0.0, 0.0, 1.0);

// WGSL has no isnan, and an implementation may assume x != x is false: test the bits.
fn isNan(x: f32) -> bool { return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u; }
fn anyNan(x: vec3f) -> bool { return isNan(x.x) || isNan(x.y) || isNan(x.z); }

fn maxAbs(v: vec3f) -> f32 { return max(max(abs(v.x), abs(v.y)), abs(v.z)); }

// Whether a maxAbs m is a normal float no larger than 2^126 (neither zero nor tiny nor huge).
fn normalRange(m: f32) -> bool { return m * NORM_MAX >= 1.0 && m <= NORM_MAX; }

// Step 1: zero-safe normalize with a pre-scale, so neither huge nor tiny vectors over/underflow.
fn safeNormalize(x: vec3f, fallback: vec3f) -> vec3f {
    let m = maxAbs(x);
    if (!normalRange(m) || anyNan(x)) { return fallback; }
    let y = x * (1.0 / m);
    return y * (1.0 / sqrt(dot(y, y)));
}

// Step 5.
fn edgeControlPoint(qi: vec3f, qj: vec3f, ni: vec3f) -> vec3f {
    let w = dot(qj - qi, ni);
    return ((qi * 2.0 + qj) - ni * w) * ONE_THIRD;
}

// Step 7: the reflected edge normal, its reflection skipped on edges too short to have a
// direction (the test uses only the edge's own endpoints, so both patches of an edge agree).
fn edgeNormal(pi: vec3f, pj: vec3f, d: vec3f, ni: vec3f, nj: vec3f) -> vec3f {
    let s = ni + nj;
    let len2 = dot(d, d);
    let r = EDGE_REL_EPS * max(maxAbs(pi), maxAbs(pj));
    let skip = !(len2 > max(EDGE_MIN_LEN2, r * r));
    var h = s;
    if (!skip) { h = s - d * ((2.0 * dot(d, s)) / len2); }
    return safeNormalize(h, s * 0.5);
}

fn corner(tri: u32, k: u32) -> vec3f {
    let i = tri * 18u + 3u * k;
    return vec3f(corners[i], corners[i + 1u], corners[i + 2u]);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let per_patch = arrayLength(&lattice) / 3u;
    let tri = id.x / per_patch;
    let point = id.x - tri * per_patch;
    if (tri >= arrayLength(&corners) / 18u) { return; }
    let p0 = corner(tri, 0u);
    let p1 = corner(tri, 1u);
    let p2 = corner(tri, 2u);
    // Step 2: local coordinates, origin = corner 0.
    let q0 = vec3f(0.0);
    let q1 = p1 - p0;
    let q2 = p2 - p0;
    // Step 3: face normal.
    let m = max(maxAbs(q1), maxAbs(q2));
    var f = FALLBACK_NORMAL;
    if (normalRange(m)) {
        let s = 1.0 / m;
        f = safeNormalize(cross(q1 * s, q2 * s), FALLBACK_NORMAL);
    }
    // Step 4: corner normals.
    let n200 = safeNormalize(corner(tri, 3u), f);
    let n020 = safeNormalize(corner(tri, 4u), f);
    let n002 = safeNormalize(corner(tri, 5u), f);
    // Steps 5-6: cubic control points.
    let b210 = edgeControlPoint(q0, q1, n200);
    let b120 = edgeControlPoint(q1, q0, n020);
    let b021 = edgeControlPoint(q1, q2, n020);
    let b012 = edgeControlPoint(q2, q1, n002);
    let b102 = edgeControlPoint(q2, q0, n002);
    let b201 = edgeControlPoint(q0, q2, n200);
    let e = (((((b210 + b120) + b021) + b012) + b102) + b201) * ONE_SIXTH;
    let vc = ((q0 + q1) + q2) * ONE_THIRD;
    let b111 = e + (e - vc) * 0.5;
    // Step 7: quadratic normal coefficients.
    let n110 = edgeNormal(p0, p1, q1 - q0, n200, n020);
    let n011 = edgeNormal(p1, p2, q2 - q1, n020, n002);
    let n101 = edgeNormal(p2, p0, q0 - q2, n002, n200);
    // Steps 8-9: the position at (u, v, w), summed left to right in control-point order, the
    // origin (world corner 0) added last.
    let u = lattice[3u * point];
    let v = lattice[3u * point + 1u];
    let w = lattice[3u * point + 2u];
    let uu = u * u;
    let vv = v * v;
    let ww = w * w;
    var local = q0 * (uu * u);
    local = local + q1 * (vv * v);
    local = local + q2 * (ww * w);
    local = local + b210 * ((3.0 * uu) * v);
    local = local + b120 * ((3.0 * u) * vv);
    local = local + b021 * ((3.0 * vv) * w);
    local = local + b012 * ((3.0 * v) * ww);
    local = local + b102 * ((3.0 * u) * ww);
    local = local + b201 * ((3.0 * uu) * w);
    local = local + b111 * (((6.0 * u) * v) * w);
    let position = p0 + local;
    // Step 10: the quadratic normal, else the linear one, else the face normal.
    let nq = ((((n200 * uu + n020 * vv) + n002 * ww) + n110 * (u * v)) + n011 * (v * w))
             + n101 * (w * u);
    let linear = safeNormalize((n200 * u + n020 * v) + n002 * w, f);
    let normal = safeNormalize(nq, linear);
    let o = 6u * id.x;
    points[o] = position.x;
    points[o + 1u] = position.y;
    points[o + 2u] = position.z;
    points[o + 3u] = normal.x;
    points[o + 4u] = normal.y;
    points[o + 5u] = normal.z;
}
