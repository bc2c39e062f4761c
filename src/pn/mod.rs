//! Curved PN triangles (Vlachos, Peters, Boyd, Mitchell 2001), guarded as DESIGN.md §3 asks.
//!
//! This module is the single definition of the PN surface in portloss. The CPU tessellator
//! ([`crate::tess`]) evaluates it; the GL 4.5 TCS/TES must implement **the same steps in the same
//! order, in f32**, so that the two paths agree to rounding. Everything below is written so that
//! it can be transcribed into GLSL line by line (no SIMD, no fused ops, explicit parentheses).
//!
//! # Conventions
//!
//! **Corners.** A patch has corners 0, 1, 2 = the triangle's indices in order
//! (`indices[3t]`, `indices[3t+1]`, `indices[3t+2]`) = TCS output vertices 0, 1, 2. They wind
//! counter-clockwise seen from the side the normals point to.
//!
//! **Barycentrics.** `eval(u, v, w)` with `u + v + w = 1`: `u` weights corner 0, `v` corner 1,
//! `w` corner 2. In the TES this is `u = gl_TessCoord.x`, `v = gl_TessCoord.y`,
//! `w = gl_TessCoord.z` (the usual `x·P0 + y·P1 + z·P2` reading; the GL primitive generator
//! only produces the coordinates, the TES picks this convention). Use
//! `layout(triangles, equal_spacing, ccw)` so that emitted triangles keep the input winding.
//! Edge naming: edge 0 joins corners 0→1 (`w = 0`, GL's `gl_TessLevelOuter[2]`), edge 1 joins
//! 1→2 (`u = 0`, `gl_TessLevelOuter[0]`), edge 2 joins 2→0 (`v = 0`, `gl_TessLevelOuter[1]`).
//!
//! **Control points.** `b_ijk` is the cubic Bézier coefficient of `u^i v^j w^k` (times the
//! multinomial `3!/(i!j!k!)`); so `b300` is corner 0, `b030` corner 1, `b003` corner 2, `b210` is
//! on edge 0 next to corner 0, and so on. The normal patch is Vlachos' quadratic
//! `n(u,v,w) = n200 u² + n020 v² + n002 w² + n110 uv + n011 vw + n101 wu` (no factor 2 on the
//! mixed terms, as in the paper and in McDonald's GDC 2011 shaders).
//!
//! Relation to the thesis (Chapter 3): its `P1, P2, P3` are our corners 0, 1, 2, and its
//! expansion weights `P1` by `w`, `P2` by `u`, `P3` by `v`; i.e. the thesis' `(w, u, v)` is our
//! `(u, v, w)`. Two typos in the thesis' expansion are corrected here: the `b120` term is
//! `3·w·u²` (thesis: "3ωu²") in its naming, and the `b102` term is `3·w·v²` (thesis: `3wu²`).
//!
//! # The guarded formulas, step by step (f32)
//!
//! Constants: [`ONE_THIRD`] `= 1.0/3.0` (f32 0.33333334), [`ONE_SIXTH`] `= 1.0/6.0`,
//! [`FALLBACK_NORMAL`] `= (0, 0, 1)`, [`EDGE_REL_EPS`] `= 2^-22`, [`EDGE_MIN_LEN2`] `= 1e-36`.
//! Division by 3 or 6 is always *multiplication* by these constants.
//!
//! 1. `safe_normalize(x, fb)` ([`safe_normalize`]): `m = max(|x.x|, |x.y|, |x.z|)`; if
//!    `m >= 2^-126 && m <= 2^126` ([`NORM_MIN`], [`NORM_MAX`]): `y = x * (1.0 / m)`, return
//!    `y * (1.0 / sqrt(dot(y, y)))`; else (zero, denormal, huge, NaN or infinite) return `fb`.
//!    Pre-scaling by `m` keeps `dot` from overflowing (normals ×1e20) or underflowing (1e-20
//!    vectors); the range is where `1/m` is a normal f32 (GLSL defines division only there, and
//!    GPUs flush denormals to zero, so a denormal vector is zero on both paths).
//! 2. Origin: `O = P0` (world corner 0). Local corners `q0 = P0 - O = 0`, `q1 = P1 - O`,
//!    `q2 = P2 - O`. All control points are local; `O` is added back as the **last** operation
//!    of the position evaluation. (Corner 0 is therefore reproduced exactly; at a world offset of
//!    1e6 the local differences of a unit patch are exact and the only error is the final
//!    rounding of `O + local`. It also makes barycentrics whose f32 sum is not exactly 1 — as
//!    `gl_TessCoord`s may be — cost `ε·(patch size)` rather than `ε·|world position|`.)
//! 3. Face normal ([`face_normal_local`]): `m = max(maxabs(q1), maxabs(q2))`; if `m` is in
//!    `[NORM_MIN, NORM_MAX]`:
//!    `f = safe_normalize(cross(q1 * (1/m), q2 * (1/m)), FALLBACK_NORMAL)`, else
//!    `FALLBACK_NORMAL`. A fully degenerate face (collinear or coincident corners) gets
//!    `FALLBACK_NORMAL` = +Z.
//! 4. Corner normals: `N_i = safe_normalize(n_i, f)` — a zero or non-finite input normal becomes
//!    the face normal. (The mesh tessellator first replaces bad vertex normals per *vertex*, see
//!    [`crate::tess::sanitize_vertex_normals`], so that neighbouring patches agree; feed the GL
//!    path those same normals.)
//! 5. Edge control points ([`edge_control_point`]):
//!    `ctrl(qi, qj, Ni) = ((qi * 2.0 + qj) - Ni * dot(qj - qi, Ni)) * ONE_THIRD`;
//!    `b210 = ctrl(q0,q1,N0)`, `b120 = ctrl(q1,q0,N1)`, `b021 = ctrl(q1,q2,N1)`,
//!    `b012 = ctrl(q2,q1,N2)`, `b102 = ctrl(q2,q0,N2)`, `b201 = ctrl(q0,q2,N0)`.
//!    No division: a zero-length edge simply gives `b = qi`.
//! 6. Centre: `E = (b210 + b120 + b021 + b012 + b102 + b201) * ONE_SIXTH` (summed left to right),
//!    `V = (q0 + q1 + q2) * ONE_THIRD`, `b111 = E + (E - V) * 0.5`.
//! 7. Edge normal coefficients ([`edge_normal_coeff`]), for edge (i, j) with `d = qj - qi`,
//!    `s = Ni + Nj`:
//!    - `skip = !(dot(d,d) > max(EDGE_MIN_LEN2, (EDGE_REL_EPS * m)²))` with
//!      `m = max(maxabs(Pi), maxabs(Pj))` over the **world** positions ([`skip_reflection`]);
//!    - `h = skip ? s : s - d * ((2.0 * dot(d, s)) / dot(d, d))`;
//!    - `n_ij = safe_normalize(h, s * 0.5)` (the plain average when `h` is zero — which only
//!      happens when `s` is, i.e. opposite normals, so `n_ij` is then zero and drops out).
//!
//!    `n110` = edge (0,1), `n011` = edge (1,2), `n101` = edge (2,0); `n200 = N0`, `n020 = N1`,
//!    `n002 = N2`. The skip test uses only the edge's own two endpoints and is symmetric in
//!    i ↔ j, so both patches sharing an edge take the same decision (see "Deviation" below).
//! 8. Basis ([`PnBasis::new`]): `uu = u*u`, `vv = v*v`, `ww = w*w`;
//!    cubic `[uu*u, vv*v, ww*w, (3*uu)*v, (3*u)*vv, (3*vv)*w, (3*v)*ww, (3*u)*ww, (3*uu)*w,
//!    ((6*u)*v)*w]` for `[b300, b030, b003, b210, b120, b021, b012, b102, b201, b111]`;
//!    quadratic `[uu, vv, ww, u*v, v*w, w*u]` for `[n200, n020, n002, n110, n011, n101]`.
//! 9. Position: `local = b300*B0 + b030*B1 + ... + b111*B9` summed left to right in that order
//!    (the `b300` term is `+0` since `q0 = 0` and may be dropped), then `P = O + local`.
//! 10. Normal: `nq = n200*Q0 + ... + n101*Q5` (left to right);
//!     `N = safe_normalize(nq, safe_normalize(N0*u + N1*v + N2*w, f))` — the quadratic normal,
//!     else the linearly interpolated one, else the face normal. Never NaN, always unit length.
//!
//! # Deviation from the brief's "relative to the patch's squared size"
//!
//! The reflection term of `n_ij` is skipped when the edge is too short to have a meaningful
//! direction. Measuring "too short" against the *patch's* size would make the normal along a
//! shared edge depend on the third corner of each adjacent triangle, so the two patches sharing an
//! edge could take different decisions (a shading seam on the GPU, and a mismatch between the CPU
//! edge points and the interior points next to them). The test therefore uses only the edge:
//! the squared length against the squared size of its endpoints' coordinates (`2^-22` ≈ the f32
//! resolution of those coordinates: an edge of ≲ 2–4 ulps is rounding noise) plus an absolute
//! floor `1e-36` (below it `dot(d,d)` is at or under the f32 normal range, where flush-to-zero on
//! a GPU turns it into 0 and `0/0 = NaN`). It is still relative (scale-invariant for any patch not
//! near the floor) and symmetric in the two endpoints. Positions never depend on it.
//!
//! # Watertightness
//!
//! The PN edge curve (positions: `b300, b210, b120, b030` of that edge; normals: `N_i, N_j,
//! n_ij`) depends only on the edge's two endpoints, but evaluating it *through two patches* does
//! not give bit-identical f32 results: the patches have different origins (`O = P0` of each
//! triangle), the edge has a different slot (edge 0, 1 or 2) and direction in each, so the sums
//! round differently. The CPU tessellator therefore evaluates every shared edge point once with
//! [`PnEdge`], built from the two endpoints in canonical order (lower mesh index first, origin at
//! that endpoint, parameter `t` measured from it), and shares the vertex. A TES that must be
//! watertight can do the same (pass each corner's mesh index to the TES and evaluate points with
//! one zero barycentric through the `PnEdge` formulas); a TES that does not will show rounding-
//! level cracks, which is the usual GPU behaviour.

use glam::{DVec3, Vec3};

/// 1/3 in f32 (0.33333334). Divisions by 3 are multiplications by this constant.
pub const ONE_THIRD: f32 = 1.0 / 3.0;
/// 1/6 in f32. Used for the centre `E` of the six edge control points.
pub const ONE_SIXTH: f32 = 1.0 / 6.0;
/// The normal used when nothing defines one: a zero/non-finite input normal on a degenerate face.
pub const FALLBACK_NORMAL: Vec3 = Vec3::Z;
/// Relative epsilon of the edge-length test (step 7): an edge shorter than `EDGE_REL_EPS` times
/// the largest absolute coordinate of its endpoints (≈ 2–4 f32 ulps of those coordinates) skips
/// the reflection term of its normal coefficient.
pub const EDGE_REL_EPS: f32 = 1.0 / 4_194_304.0; // 2^-22
/// Absolute floor of the squared edge length for the reflection term (flush-to-zero guard).
pub const EDGE_MIN_LEN2: f32 = 1e-36;

/// Control-point slots in [`PnPatch::b`].
pub const B300: usize = 0;
pub const B030: usize = 1;
pub const B003: usize = 2;
pub const B210: usize = 3;
pub const B120: usize = 4;
pub const B021: usize = 5;
pub const B012: usize = 6;
pub const B102: usize = 7;
pub const B201: usize = 8;
pub const B111: usize = 9;
/// Normal-coefficient slots in [`PnPatch::n`].
pub const N200: usize = 0;
pub const N020: usize = 1;
pub const N002: usize = 2;
pub const N110: usize = 3;
pub const N011: usize = 4;
pub const N101: usize = 5;

/// Largest absolute component, `max(|x|, |y|, |z|)` (NaN-propagation as `f32::max`: a NaN
/// component is ignored unless all are NaN; callers check finiteness of the result).
#[inline]
pub fn max_abs(v: Vec3) -> f32 {
    v.x.abs().max(v.y.abs()).max(v.z.abs())
}

/// Smallest largest-component a vector may have to be normalized: `2^-126` (the smallest normal
/// f32). Below, the vector counts as zero (GPUs flush such denormals to zero anyway).
pub const NORM_MIN: f32 = f32::MIN_POSITIVE;
/// Largest largest-component a vector may have to be normalized: `2^126` (`1/m` stays normal).
pub const NORM_MAX: f32 = 8.507_059e37; // 2^126

/// Step 1 without the fallback: `Some(unit)` when the largest component `m` is in
/// `[NORM_MIN, NORM_MAX]` (NaN fails the test) and no component is NaN.
#[inline]
pub fn try_normalize(x: Vec3) -> Option<Vec3> {
    let m = max_abs(x);
    if (NORM_MIN..=NORM_MAX).contains(&m) && !x.is_nan() {
        let y = x * (1.0 / m);
        Some(y * (1.0 / y.dot(y).sqrt()))
    } else {
        None
    }
}

/// Zero-safe normalize (step 1): pre-scales by the largest component so that neither overflow
/// nor underflow can hit `dot(y, y)`; returns `fallback` for a zero, denormal, huge or
/// non-finite vector.
#[inline]
pub fn safe_normalize(x: Vec3, fallback: Vec3) -> Vec3 {
    try_normalize(x).unwrap_or(fallback)
}

/// Unit face normal of a triangle given in local coordinates `q0 = 0, q1, q2` (step 3);
/// [`FALLBACK_NORMAL`] for a degenerate (zero-area) face.
#[inline]
pub fn face_normal_local(q1: Vec3, q2: Vec3) -> Vec3 {
    let m = max_abs(q1).max(max_abs(q2));
    if (NORM_MIN..=NORM_MAX).contains(&m) {
        let s = 1.0 / m;
        safe_normalize((q1 * s).cross(q2 * s), FALLBACK_NORMAL)
    } else {
        FALLBACK_NORMAL
    }
}

/// Unit face normal of a world-space triangle, computed as the patch does (relative to `p0`).
pub fn face_normal(p0: Vec3, p1: Vec3, p2: Vec3) -> Vec3 {
    face_normal_local(p1 - p0, p2 - p0)
}

/// Edge control point next to corner i on edge (i, j) (step 5), local coordinates:
/// `((qi * 2 + qj) - Ni * dot(qj - qi, Ni)) * ONE_THIRD`.
#[inline]
pub fn edge_control_point(qi: Vec3, qj: Vec3, ni: Vec3) -> Vec3 {
    let w = (qj - qi).dot(ni);
    ((qi * 2.0 + qj) - ni * w) * ONE_THIRD
}

/// Whether edge (i, j) skips the reflection term of its normal coefficient (step 7).
/// `pi`, `pj` are the **world** positions; `len2 = dot(d, d)` of the edge vector used.
/// Symmetric in the endpoints; `true` also for NaN input.
#[inline]
pub fn skip_reflection(pi: Vec3, pj: Vec3, len2: f32) -> bool {
    let r = EDGE_REL_EPS * max_abs(pi).max(max_abs(pj));
    let thresh = EDGE_MIN_LEN2.max(r * r);
    !(len2 > thresh)
}

/// Normal coefficient of edge (i, j) (step 7): `d = qj - qi` (any origin), unit `ni`, `nj`.
/// With `skip` the reflection is left out and the result is `normalize(ni + nj)`; a zero
/// result direction gives the plain average `(ni + nj) * 0.5`.
#[inline]
pub fn edge_normal_coeff(d: Vec3, ni: Vec3, nj: Vec3, skip: bool) -> Vec3 {
    let s = ni + nj;
    let h = if skip {
        s
    } else {
        let v = (2.0 * d.dot(s)) / d.dot(d);
        s - d * v
    };
    safe_normalize(h, s * 0.5)
}

/// The basis weights at one domain point (step 8). Precomputing these per lattice point lets the
/// tessellator skip the products; the values are exactly what [`PnPatch::eval`] computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PnBasis {
    /// Cubic weights in slot order [`B300`]..[`B111`] (multinomial factors included).
    pub cubic: [f32; 10],
    /// Quadratic normal weights in slot order [`N200`]..[`N101`].
    pub quad: [f32; 6],
    /// Linear weights `(u, v, w)` (fallback normal).
    pub lin: [f32; 3],
}

impl PnBasis {
    /// Basis at `(u, v, w)`; `u` weights corner 0, `v` corner 1, `w` corner 2.
    #[inline]
    pub fn new(u: f32, v: f32, w: f32) -> PnBasis {
        let uu = u * u;
        let vv = v * v;
        let ww = w * w;
        PnBasis {
            cubic: [
                uu * u,
                vv * v,
                ww * w,
                (3.0 * uu) * v,
                (3.0 * u) * vv,
                (3.0 * vv) * w,
                (3.0 * v) * ww,
                (3.0 * u) * ww,
                (3.0 * uu) * w,
                ((6.0 * u) * v) * w,
            ],
            quad: [uu, vv, ww, u * v, v * w, w * u],
            lin: [u, v, w],
        }
    }
}

/// One PN patch: origin, local cubic control points, quadratic normal coefficients — exactly the
/// values a TCS following the module documentation computes (steps 2–7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PnPatch {
    /// World position of corner 0; added back last.
    pub origin: Vec3,
    /// Cubic control points relative to `origin`, slots [`B300`]..[`B111`] (`b[B300]` = 0).
    pub b: [Vec3; 10],
    /// Normal coefficients, slots [`N200`]..[`N101`]; `n[N200..=N002]` are the guarded unit
    /// corner normals.
    pub n: [Vec3; 6],
    /// Unit face normal (or [`FALLBACK_NORMAL`] for a degenerate face); last normal fallback.
    pub face_normal: Vec3,
}

impl PnPatch {
    /// Builds the patch from the three corners (world positions) and their normals (any length,
    /// may be zero or non-finite: guarded as in steps 3–4).
    pub fn new(p: [Vec3; 3], n: [Vec3; 3]) -> PnPatch {
        let origin = p[0];
        let q0 = Vec3::ZERO;
        let q1 = p[1] - origin;
        let q2 = p[2] - origin;
        let f = face_normal_local(q1, q2);
        let n0 = safe_normalize(n[0], f);
        let n1 = safe_normalize(n[1], f);
        let n2 = safe_normalize(n[2], f);

        let b210 = edge_control_point(q0, q1, n0);
        let b120 = edge_control_point(q1, q0, n1);
        let b021 = edge_control_point(q1, q2, n1);
        let b012 = edge_control_point(q2, q1, n2);
        let b102 = edge_control_point(q2, q0, n2);
        let b201 = edge_control_point(q0, q2, n0);
        let e = (b210 + b120 + b021 + b012 + b102 + b201) * ONE_SIXTH;
        let vc = (q0 + q1 + q2) * ONE_THIRD;
        let b111 = e + (e - vc) * 0.5;

        let d01 = q1 - q0;
        let d12 = q2 - q1;
        let d20 = q0 - q2;
        let n110 = edge_normal_coeff(d01, n0, n1, skip_reflection(p[0], p[1], d01.dot(d01)));
        let n011 = edge_normal_coeff(d12, n1, n2, skip_reflection(p[1], p[2], d12.dot(d12)));
        let n101 = edge_normal_coeff(d20, n2, n0, skip_reflection(p[2], p[0], d20.dot(d20)));

        PnPatch {
            origin,
            b: [q0, q1, q2, b210, b120, b021, b012, b102, b201, b111],
            n: [n0, n1, n2, n110, n011, n101],
            face_normal: f,
        }
    }

    /// Control points in world space (`origin + b[k]`), for comparison with a TES that reports
    /// world-space control points. Evaluation itself must use the local ones.
    pub fn control_points_world(&self) -> [Vec3; 10] {
        self.b.map(|b| self.origin + b)
    }

    /// Position relative to [`origin`](Self::origin) and unit normal at a precomputed basis.
    #[inline]
    pub fn eval_local_basis(&self, k: &PnBasis) -> (Vec3, Vec3) {
        let b = &self.b;
        let c = &k.cubic;
        let p = b[0] * c[0]
            + b[1] * c[1]
            + b[2] * c[2]
            + b[3] * c[3]
            + b[4] * c[4]
            + b[5] * c[5]
            + b[6] * c[6]
            + b[7] * c[7]
            + b[8] * c[8]
            + b[9] * c[9];
        let n = &self.n;
        let q = &k.quad;
        let nq =
            n[0] * q[0] + n[1] * q[1] + n[2] * q[2] + n[3] * q[3] + n[4] * q[4] + n[5] * q[5];
        (p, self.normal_from(nq, &k.lin))
    }

    /// Steps 10's fallback chain, evaluated lazily (same result as evaluating it eagerly).
    #[inline]
    fn normal_from(&self, nq: Vec3, lin: &[f32; 3]) -> Vec3 {
        try_normalize(nq).unwrap_or_else(|| {
            let nl = self.n[0] * lin[0] + self.n[1] * lin[1] + self.n[2] * lin[2];
            safe_normalize(nl, self.face_normal)
        })
    }

    /// World position and unit normal at a precomputed basis (`origin + local`, added last).
    #[inline]
    pub fn eval_basis(&self, k: &PnBasis) -> (Vec3, Vec3) {
        let (p, n) = self.eval_local_basis(k);
        (self.origin + p, n)
    }

    /// Position relative to [`origin`](Self::origin) and unit normal at `(u, v, w)`.
    pub fn eval_local(&self, u: f32, v: f32, w: f32) -> (Vec3, Vec3) {
        self.eval_local_basis(&PnBasis::new(u, v, w))
    }

    /// World position and unit normal at `(u, v, w)`: `u` weights corner 0 (`gl_TessCoord.x`),
    /// `v` corner 1 (`.y`), `w` corner 2 (`.z`). The coordinates are used as given (the TES
    /// gets all three from the primitive generator); pass `w = 1 - u - v` otherwise.
    pub fn eval(&self, u: f32, v: f32, w: f32) -> (Vec3, Vec3) {
        self.eval_basis(&PnBasis::new(u, v, w))
    }
}

/// The PN edge curve of one mesh edge, built from its two endpoints only: position
/// `c(t) = A + (qB t³ + bA·3(1-t)²t + bB·3(1-t)t²)` with `qB = B - A`, `bA = ctrl(0, qB, NA)`,
/// `bB = ctrl(qB, 0, NB)`, normal `safe_normalize(NA (1-t)² + NB t² + nAB (1-t)t,
/// safe_normalize(NA (1-t) + NB t, NA))`. Mathematically identical to any adjacent patch
/// restricted to that edge (same control points and coefficients, same skip decision); used by
/// the tessellator so that a shared edge point is computed once, in one canonical way: `A` is the
/// endpoint with the lower mesh index, `t` runs from `A`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PnEdge {
    /// World position of endpoint A (origin of the local coordinates).
    pub origin: Vec3,
    /// `B - A`.
    pub qb: Vec3,
    /// Control point next to A, local.
    pub ba: Vec3,
    /// Control point next to B, local.
    pub bb: Vec3,
    /// Guarded unit normals of A and B.
    pub na: Vec3,
    pub nb: Vec3,
    /// Edge normal coefficient.
    pub nab: Vec3,
}

/// Precomputed weights of [`PnEdge`] at one parameter `t` (with `a = 1 - t`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeBasis {
    /// `[t³, (3a²)t, (3a)t²]` for `[qB, bA, bB]`.
    pub cubic: [f32; 3],
    /// `[a², t², a t]` for `[NA, NB, nAB]`.
    pub quad: [f32; 3],
    /// `[a, t]`.
    pub lin: [f32; 2],
}

impl EdgeBasis {
    /// Weights at `t` from A, `a = 1 - t` passed explicitly (lattice points use exact `k/n`).
    #[inline]
    pub fn new(a: f32, t: f32) -> EdgeBasis {
        let aa = a * a;
        let tt = t * t;
        EdgeBasis {
            cubic: [tt * t, (3.0 * aa) * t, (3.0 * a) * tt],
            quad: [aa, tt, a * t],
            lin: [a, t],
        }
    }
}

impl PnEdge {
    /// Edge from A to B. Normals are guarded with [`safe_normalize`] and [`FALLBACK_NORMAL`]
    /// (no face is known here; the tessellator passes already sanitized vertex normals, for which
    /// this equals the patch's guard bit for bit).
    pub fn new(pa: Vec3, na: Vec3, pb: Vec3, nb: Vec3) -> PnEdge {
        let na = safe_normalize(na, FALLBACK_NORMAL);
        let nb = safe_normalize(nb, FALLBACK_NORMAL);
        let qa = Vec3::ZERO;
        let qb = pb - pa;
        PnEdge {
            origin: pa,
            qb,
            ba: edge_control_point(qa, qb, na),
            bb: edge_control_point(qb, qa, nb),
            na,
            nb,
            nab: edge_normal_coeff(qb, na, nb, skip_reflection(pa, pb, qb.dot(qb))),
        }
    }

    /// World position and unit normal at precomputed weights.
    #[inline]
    pub fn eval_basis(&self, k: &EdgeBasis) -> (Vec3, Vec3) {
        let c = &k.cubic;
        let p = self.qb * c[0] + self.ba * c[1] + self.bb * c[2];
        let q = &k.quad;
        let nq = self.na * q[0] + self.nb * q[1] + self.nab * q[2];
        let n = try_normalize(nq)
            .unwrap_or_else(|| safe_normalize(self.na * k.lin[0] + self.nb * k.lin[1], self.na));
        (self.origin + p, n)
    }

    /// World position and unit normal at parameter `t` from A (`a = 1 - t`).
    pub fn eval(&self, t: f32) -> (Vec3, Vec3) {
        self.eval_basis(&EdgeBasis::new(1.0 - t, t))
    }
}

/// Reference evaluation in f64 of the same surface (same conventions and guards, f64
/// throughout): the "exact PN surface" for error bounds in tests and ground truth. Inputs are
/// the f32 corners and normals as given. Also evaluated relative to corner 0: barycentrics that
/// do not sum to exactly 1 (f32 `gl_TessCoord`s, `0.1 + 0.2 + 0.7`) then shift the point by
/// `(u+v+w-1)·(patch size)` instead of `(u+v+w-1)·|world position|` — at a world offset of 1e6
/// the latter alone is ~0.1.
pub fn eval_reference_f64(p: [Vec3; 3], n: [Vec3; 3], u: f64, v: f64, w: f64) -> (DVec3, DVec3) {
    fn norm(x: DVec3, fb: DVec3) -> DVec3 {
        let l = x.length();
        if l > 0.0 && l.is_finite() {
            x / l
        } else {
            fb
        }
    }
    let world = p;
    let o = p[0].as_dvec3();
    let p = p.map(|x| x.as_dvec3() - o);
    let f = norm((p[1] - p[0]).cross(p[2] - p[0]), FALLBACK_NORMAL.as_dvec3());
    let n = n.map(|x| norm(x.as_dvec3(), f));
    let ctrl = |i: usize, j: usize| (2.0 * p[i] + p[j] - (p[j] - p[i]).dot(n[i]) * n[i]) / 3.0;
    let b210 = ctrl(0, 1);
    let b120 = ctrl(1, 0);
    let b021 = ctrl(1, 2);
    let b012 = ctrl(2, 1);
    let b102 = ctrl(2, 0);
    let b201 = ctrl(0, 2);
    let e = (b210 + b120 + b021 + b012 + b102 + b201) / 6.0;
    let vc = (p[0] + p[1] + p[2]) / 3.0;
    let b111 = e + (e - vc) / 2.0;
    let coeff = |i: usize, j: usize| {
        let d = p[j] - p[i];
        let s = n[i] + n[j];
        let skip = skip_reflection(world[i], world[j], d.dot(d) as f32);
        let h = if skip {
            s
        } else {
            s - d * (2.0 * d.dot(s) / d.dot(d))
        };
        norm(h, s * 0.5)
    };
    let (n110, n011, n101) = (coeff(0, 1), coeff(1, 2), coeff(2, 0));
    let pos = p[0] * (u * u * u)
        + p[1] * (v * v * v)
        + p[2] * (w * w * w)
        + b210 * (3.0 * u * u * v)
        + b120 * (3.0 * u * v * v)
        + b021 * (3.0 * v * v * w)
        + b012 * (3.0 * v * w * w)
        + b102 * (3.0 * u * w * w)
        + b201 * (3.0 * u * u * w)
        + b111 * (6.0 * u * v * w);
    let nq = n[0] * (u * u)
        + n[1] * (v * v)
        + n[2] * (w * w)
        + n110 * (u * v)
        + n011 * (v * w)
        + n101 * (w * u);
    let nl = n[0] * u + n[1] * v + n[2] * w;
    (o + pos, norm(nq, norm(nl, f)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_patch() -> ([Vec3; 3], [Vec3; 3]) {
        (
            [Vec3::ZERO, Vec3::X, Vec3::Y],
            [
                Vec3::new(-0.3, -0.3, 1.0),
                Vec3::new(0.5, -0.2, 1.0),
                Vec3::new(-0.1, 0.6, 1.0),
            ],
        )
    }

    #[test]
    fn safe_normalize_cases() {
        assert_eq!(safe_normalize(Vec3::ZERO, Vec3::Y), Vec3::Y);
        assert_eq!(safe_normalize(Vec3::splat(f32::NAN), Vec3::Y), Vec3::Y);
        assert_eq!(safe_normalize(Vec3::new(f32::INFINITY, 0.0, 0.0), Vec3::Y), Vec3::Y);
        let big = safe_normalize(Vec3::new(1e30, 1e30, 0.0), Vec3::Y);
        assert!((big.length() - 1.0).abs() < 1e-6);
        let tiny = safe_normalize(Vec3::new(1e-37, 0.0, 1e-38), Vec3::Y);
        assert!((tiny - Vec3::new(1.0, 0.0, 0.1)).length() < 1e-2);
        // Denormal and beyond 2^126: count as unusable.
        assert_eq!(safe_normalize(Vec3::new(1e-40, 0.0, 0.0), Vec3::Y), Vec3::Y);
        assert_eq!(safe_normalize(Vec3::new(1e38, 0.0, 0.0), Vec3::Y), Vec3::Y);
        assert_eq!(NORM_MAX, 2f32.powi(126));
    }

    #[test]
    fn flat_normals_give_flat_patch() {
        let (p, _) = unit_patch();
        let patch = PnPatch::new(p, [Vec3::Z; 3]);
        for (u, v) in [(0.2, 0.3), (0.5, 0.5), (0.1, 0.8)] {
            let (q, n) = patch.eval(u, v, 1.0 - u - v);
            assert!(q.z.abs() < 1e-7, "{q}");
            assert!((n - Vec3::Z).length() < 1e-6);
            // Linear precision: a flat patch reproduces the linear parameterization.
            let lin = p[0] * u + p[1] * v + p[2] * (1.0 - u - v);
            assert!((q - lin).length() < 1e-6, "{q} {lin}");
        }
    }

    #[test]
    fn matches_f64_reference() {
        let (p, n) = unit_patch();
        let patch = PnPatch::new(p, n);
        for (u, v) in [(0.2, 0.3), (1.0 / 3.0, 1.0 / 3.0), (0.7, 0.1), (0.0, 0.5)] {
            let w = 1.0 - u - v;
            let (q, m) = patch.eval(u as f32, v as f32, w as f32);
            let (qr, mr) = eval_reference_f64(p, n, u, v, w);
            assert!((q.as_dvec3() - qr).length() < 1e-6);
            assert!((m.as_dvec3() - mr).length() < 1e-6);
        }
    }

    #[test]
    fn edge_curve_matches_patch_edges() {
        let (p, n) = unit_patch();
        let patch = PnPatch::new(p, n);
        for (i, j) in [(0usize, 1usize), (1, 2), (2, 0), (1, 0)] {
            let e = PnEdge::new(p[i], n[i], p[j], n[j]);
            for t in [0.25f32, 0.5, 0.75] {
                let mut bary = [0.0f32; 3];
                bary[i] = 1.0 - t;
                bary[j] = t;
                let (a, an) = patch.eval(bary[0], bary[1], bary[2]);
                let (b, bn) = e.eval(t);
                assert!((a - b).length() < 1e-6, "{i}{j} {t}: {a} {b}");
                assert!((an - bn).length() < 1e-6);
            }
        }
    }
}
