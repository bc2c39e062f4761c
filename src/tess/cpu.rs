//! The CPU tessellator: topology (edge table) once per mesh, lattice tables once per level,
//! then a flat, allocation-free evaluation loop, optionally split across threads.
//!
//! Cost model: per output vertex one PN evaluation from precomputed weights (corner vertices are
//! copied, edge vertices use the 4-term edge curve, interior vertices the 10-term patch); per
//! output triangle three index look-ups in a small per-patch table. The mesh's edges are found
//! with a counting sort by lower vertex index (linear time, no hashing). Threads get contiguous
//! ranges of edges and patches and write disjoint slices of the output, so the result does not
//! depend on the thread count.

use std::ops::Range;

use glam::Vec3;

use super::{TessCounts, TessError, TessMesh, TessMode, TessOptions, MAX_LEVEL};
use crate::pn::lanes::{Fx, V3};
use crate::pn::{safe_normalize, EdgeBasis, EdgeL, PatchL, PnBasis, FALLBACK_NORMAL};
use crate::scene::Mesh;

/// Edges evaluated side by side in SIMD lanes (8: two SSE registers, so two latency-bound
/// chains overlap; measured ~15% faster than 4 at level 1).
pub const EDGE_LANES: usize = 8;
/// Patches evaluated side by side in SIMD lanes (4: a patch holds 48 lane values; 8 spill
/// registers and measured ~15% slower at level 3).
pub const PATCH_LANES: usize = 4;
/// [`EDGE_LANES`] and [`PATCH_LANES`] where the CPU has AVX (detected at run time; one AVX
/// register holds 8 lanes). The lane width does not change any result.
pub const AVX_EDGE_LANES: usize = 8;
pub const AVX_PATCH_LANES: usize = 8;

/// Threads are only used for this many output vertices each (the output does not depend on it).
pub const MIN_VERTICES_PER_THREAD: usize = 16_384;

/// Lattice tables of one level: which local lattice point is a corner, an edge point or an
/// interior point, the basis weights of the edge and interior points, and the sub-triangles.
///
/// Local point ids number the lattice points `(i, j)` (`k = n - i - j`) row by row: `i` from 0 to
/// `n`, then `j` from 0 to `n - i`.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub level: u32,
    /// Segments per edge, `2^level`.
    pub n: u32,
    /// Number of lattice points, `(n+1)(n+2)/2`.
    pub points: usize,
    /// Local ids of corners 0, 1, 2: `(n, 0)`, `(0, n)`, `(0, 0)`.
    pub corner_ids: [u32; 3],
    /// For patch edge `e` (0: corner 0→1, 1: 1→2, 2: 2→0), the local ids of its points at steps
    /// `s = 1..n-1` from its first corner.
    pub edge_ids: [Vec<u32>; 3],
    /// Edge-curve weights at `t = s/n`, `s = 1..n-1`.
    pub edge_basis: Vec<EdgeBasis>,
    /// Interior points (`i, j, k ≥ 1`), `i` ascending then `j` ascending: their `(i, j)`.
    pub interior: Vec<(u32, u32)>,
    /// Local ids of the interior points, same order.
    pub interior_ids: Vec<u32>,
    /// PN basis at the interior points, same order (`u = i/n, v = j/n, w = k/n`, exact).
    pub interior_basis: Vec<PnBasis>,
    /// For every corner slot `3·t + c` of the sub-triangles, the class of its lattice point:
    /// 0–2 patch corner 0–2, 3–5 a point of patch edge 0–2, 6 an interior point; and its
    /// offset in that class (edge: step `s − 1`; interior: position in
    /// [`interior_ids`](Self::interior_ids); corner: 0). The output index of a slot is then
    /// `base[class] ± offset` with the patch's seven bases (see `Ctx::patch_bases`).
    pub slot_class: Vec<u32>,
    pub slot_offset: Vec<u32>,
    /// The `n²` sub-triangles as local ids, counter-clockwise like the patch, in the order
    /// given at [`Lattice::new`]. (`u16`: at most 33 153 points at level 8, and a `u16` index
    /// keeps the table compact.)
    pub triangles: Vec<[u16; 3]>,
}

impl Lattice {
    /// Tables for `level` (≤ [`MAX_LEVEL`]). Sub-triangles: for each row `i = 1..=n`, the
    /// "up" triangles `(i,j), (i-1,j+1), (i-1,j)` for `j = 0..=n-i`, then (for `i ≥ 2`) the
    /// "down" triangles `(i-1,j+1), (i-2,j+1), (i-1,j)`.
    pub fn new(level: u32) -> Lattice {
        assert!(level <= MAX_LEVEL);
        let n = 1u32 << level;
        let w = (n + 1) as usize;
        let mut id = vec![u32::MAX; w * w];
        let mut points = 0u32;
        for i in 0..=n {
            for j in 0..=n - i {
                id[i as usize * w + j as usize] = points;
                points += 1;
            }
        }
        let pid = |i: u32, j: u32| id[i as usize * w + j as usize];
        let steps = 1..n;
        let edge_ids: [Vec<u32>; 3] = [
            steps.clone().map(|s| pid(n - s, s)).collect(),
            steps.clone().map(|s| pid(0, n - s)).collect(),
            steps.clone().map(|s| pid(s, 0)).collect(),
        ];
        let nf = n as f32;
        let edge_basis = steps
            .map(|s| EdgeBasis::new((n - s) as f32 / nf, s as f32 / nf))
            .collect();
        let mut interior = Vec::new();
        for i in 1..n {
            for j in 1..n - i {
                interior.push((i, j));
            }
        }
        let interior_ids: Vec<u32> = interior.iter().map(|&(i, j)| pid(i, j)).collect();
        let interior_basis = interior
            .iter()
            .map(|&(i, j)| PnBasis::new(i as f32 / nf, j as f32 / nf, (n - i - j) as f32 / nf))
            .collect();
        let mut triangles = Vec::with_capacity((n * n) as usize);
        for i in 1..=n {
            for j in 0..=n - i {
                triangles.push([pid(i, j), pid(i - 1, j + 1), pid(i - 1, j)].map(|x| x as u16));
            }
            if i >= 2 {
                for j in 0..=n - i {
                    triangles.push(
                        [pid(i - 1, j + 1), pid(i - 2, j + 1), pid(i - 1, j)].map(|x| x as u16),
                    );
                }
            }
        }
        debug_assert_eq!(triangles.len(), (n * n) as usize);
        let corner_ids = [pid(n, 0), pid(0, n), pid(0, 0)];
        let mut point_class = vec![(u32::MAX, 0u32); points as usize];
        for (c, &id) in corner_ids.iter().enumerate() {
            point_class[id as usize] = (c as u32, 0);
        }
        for (e, ids) in edge_ids.iter().enumerate() {
            for (s, &id) in ids.iter().enumerate() {
                point_class[id as usize] = (3 + e as u32, s as u32);
            }
        }
        for (k, &id) in interior_ids.iter().enumerate() {
            point_class[id as usize] = (6, k as u32);
        }
        debug_assert!(point_class.iter().all(|c| c.0 != u32::MAX));
        let (slot_class, slot_offset) = triangles
            .iter()
            .flatten()
            .map(|&id| point_class[id as usize])
            .unzip();
        Lattice {
            level,
            n,
            points: points as usize,
            corner_ids,
            edge_ids,
            edge_basis,
            interior,
            interior_ids,
            interior_basis,
            slot_class,
            slot_offset,
            triangles,
        }
    }

    /// Interior points per patch, `(n-1)(n-2)/2`.
    pub fn interior_count(&self) -> usize {
        self.interior_ids.len()
    }
}

/// A mesh prepared for tessellation at any level: validated, normals sanitized
/// ([`super::sanitize_vertex_normals`]), undirected edges numbered. Build once, run at several
/// levels (the webgl1 profile re-tessellates when the level changes).
#[derive(Debug, Clone)]
pub struct Tessellator<'a> {
    positions: &'a [Vec3],
    indices: &'a [u32],
    normals: Vec<Vec3>,
    /// Step 4 of the pn docs applied once per vertex: `safe_normalize(normals[i])`, the unit
    /// normal every patch and edge uses for that vertex (and the corner vertex's output normal).
    unit: Vec<Vec3>,
    /// Undirected edges `[lo, hi]`, `lo <= hi`, by `lo`, then first occurrence.
    edges: Vec<[u32; 2]>,
    /// Edge id of half-edge `3t + e` (from corner `e` to corner `(e+1) % 3` of triangle `t`).
    edge_of_halfedge: Vec<u32>,
}

impl<'a> Tessellator<'a> {
    /// Prepares `mesh`. Errors: a partial triangle, an index out of range, a non-finite position.
    pub fn new(mesh: &'a Mesh) -> Result<Self, TessError> {
        Self::from_parts(&mesh.positions, &mesh.normals, &mesh.indices)
    }

    /// As [`new`](Self::new), the edges found by `search` (the same edges, in the same order,
    /// either way).
    pub fn with_edge_search(mesh: &'a Mesh, search: EdgeSearch) -> Result<Self, TessError> {
        let mut t = Self::new(mesh)?;
        if search == EdgeSearch::LinearScan {
            (t.edges, t.edge_of_halfedge) = build_edges_by_scan(&mesh.indices);
        }
        Ok(t)
    }

    /// As [`new`](Self::new), from the three arrays (`normals` may be shorter than
    /// `positions`: missing normals count as zero and get the face-based fallback).
    pub fn from_parts(
        positions: &'a [Vec3],
        normals: &[Vec3],
        indices: &'a [u32],
    ) -> Result<Self, TessError> {
        if !indices.len().is_multiple_of(3) {
            return Err(TessError::PartialTriangle(indices.len()));
        }
        let nv = positions.len();
        if let Some((k, &index)) = indices.iter().enumerate().find(|(_, &i)| i as usize >= nv) {
            return Err(TessError::IndexOutOfRange {
                triangle: k / 3,
                index,
                vertices: nv,
            });
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(TessError::NonFinitePosition(i));
        }
        let normals = super::sanitize_normals_slices(positions, normals, indices);
        let unit = normals
            .iter()
            .map(|&n| safe_normalize(n, FALLBACK_NORMAL))
            .collect();
        let (edges, edge_of_halfedge) = build_edges(nv, indices);
        Ok(Tessellator {
            positions,
            indices,
            normals,
            unit,
            edges,
            edge_of_halfedge,
        })
    }

    /// The sanitized unit normals the patches are built from (upload these on the GL path).
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// The undirected edges `[lo, hi]` in output order.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Output sizes of a one-shot tessellation at `level`, or [`TessError::TooLarge`].
    pub fn counts(&self, level: u32) -> Result<TessCounts, TessError> {
        if level > MAX_LEVEL {
            return Err(TessError::LevelTooHigh(level));
        }
        let n = 1u64 << level;
        let nv = self.positions.len() as u64;
        let ne = self.edges.len() as u64;
        let nt = self.triangle_count() as u64;
        let per_edge = n - 1;
        let per_patch = if n >= 2 { (n - 1) * (n - 2) / 2 } else { 0 };
        let vertices = nv + ne * per_edge + nt * per_patch;
        let triangles = nt * n * n;
        if vertices > u32::MAX as u64 || triangles * 3 > i32::MAX as u64 {
            return Err(TessError::TooLarge {
                level,
                vertices,
                triangles,
            });
        }
        Ok(TessCounts {
            input_vertices: nv as usize,
            input_triangles: nt as usize,
            edges: ne as usize,
            corner_vertices: nv as usize,
            edge_vertices: (ne * per_edge) as usize,
            interior_vertices: (nt * per_patch) as usize,
            vertices: vertices as usize,
            triangles: triangles as usize,
        })
    }

    /// One-shot tessellation at `level` into `out`, reusing its allocations (a buffer that
    /// already has the right length is not touched before being overwritten).
    /// `threads`: 1 = this thread only, 0 = all cores; the output is the same for any value.
    pub fn run_into(
        &self,
        level: u32,
        threads: usize,
        out: &mut TessMesh,
    ) -> Result<(), TessError> {
        self.run_into_with(level, threads, out, true)
    }

    /// [`run_into`](Self::run_into); `simd = false` runs the portable code paths even where the
    /// CPU has AVX/AVX2 (for tests: both must give the same output bit for bit).
    fn run_into_with(
        &self,
        level: u32,
        threads: usize,
        out: &mut TessMesh,
        simd: bool,
    ) -> Result<(), TessError> {
        let counts = self.counts(level)?;
        out.level = level;
        out.mode = TessMode::OneShot;
        out.counts = counts;
        out.positions.resize(counts.vertices, Vec3::ZERO);
        out.normals.resize(counts.vertices, Vec3::ZERO);
        out.indices.resize(counts.triangles * 3, 0);
        let nv = self.positions.len();

        if level == 0 {
            out.positions.copy_from_slice(self.positions);
            out.normals.copy_from_slice(&self.unit);
            out.indices.copy_from_slice(self.indices);
            return Ok(());
        }

        let lat = Lattice::new(level);
        let per_edge = lat.n as usize - 1;
        let per_patch = lat.interior_count();
        let tris_per_patch = lat.triangles.len();
        let ne = self.edges.len();
        let nt = self.triangle_count();

        let (pos_c, pos_rest) = out.positions.split_at_mut(nv);
        let (pos_e, pos_i) = pos_rest.split_at_mut(ne * per_edge);
        let (nrm_c, nrm_rest) = out.normals.split_at_mut(nv);
        let (nrm_e, nrm_i) = nrm_rest.split_at_mut(ne * per_edge);

        // Corners: input positions bit for bit; the normal the patches use (step 4 of pn docs).
        pos_c.copy_from_slice(self.positions);
        nrm_c.copy_from_slice(&self.unit);

        let threads = threads_for(&counts, threads);
        let ctx = Ctx {
            t: self,
            lat: &lat,
            edge_base: nv as u32,
            interior_base: (nv + ne * per_edge) as u32,
            simd,
        };
        if threads <= 1 {
            ctx.edges(0..ne, pos_e, nrm_e);
            ctx.patches(0..nt, pos_i, nrm_i, &mut out.indices);
            return Ok(());
        }
        let eb: Vec<usize> = (0..=threads).map(|r| ne * r / threads).collect();
        let tb: Vec<usize> = (0..=threads).map(|r| nt * r / threads).collect();
        let pe = split_parts(pos_e, &eb, per_edge);
        let ne_ = split_parts(nrm_e, &eb, per_edge);
        let pi = split_parts(pos_i, &tb, per_patch);
        let ni = split_parts(nrm_i, &tb, per_patch);
        let ix = split_parts(&mut out.indices, &tb, 3 * tris_per_patch);
        let ctx = &ctx;
        std::thread::scope(|s| {
            let parts = pe.into_iter().zip(ne_).zip(pi).zip(ni).zip(ix).enumerate();
            for (r, ((((pe, ne_), pi), ni), ix)) in parts {
                let (er, tr) = (eb[r]..eb[r + 1], tb[r]..tb[r + 1]);
                s.spawn(move || {
                    ctx.edges(er, pe, ne_);
                    ctx.patches(tr, pi, ni, ix);
                });
            }
        });
        Ok(())
    }

    /// One-shot tessellation at `level` into a new mesh.
    pub fn run(&self, level: u32, threads: usize) -> Result<TessMesh, TessError> {
        let mut out = TessMesh::default();
        self.run_into(level, threads, &mut out)?;
        Ok(out)
    }
}

/// What the per-thread loops need.
struct Ctx<'c, 'a> {
    t: &'c Tessellator<'a>,
    lat: &'c Lattice,
    edge_base: u32,
    interior_base: u32,
    /// Use the AVX/AVX2 paths where the CPU has them.
    simd: bool,
}

impl Ctx<'_, '_> {
    /// Edge points of edges `range` into `pos`/`nrm` (the block of those edges), [`EDGE_LANES`]
    /// edges at a time in SIMD lanes ([`AVX_EDGE_LANES`] where the CPU has AVX; a last partial
    /// group repeats its last edge in the unused lanes, which are not stored). Every lane is
    /// the scalar evaluation bit for bit whatever the width (see [`crate::pn::lanes`]).
    fn edges(&self, range: Range<usize>, pos: &mut [Vec3], nrm: &mut [Vec3]) {
        #[cfg(target_arch = "x86_64")]
        if self.simd && std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX.
            return unsafe { self.edges_avx(range, pos, nrm) };
        }
        self.edges_lanes::<EDGE_LANES, false>(range, pos, nrm)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn edges_avx(&self, range: Range<usize>, pos: &mut [Vec3], nrm: &mut [Vec3]) {
        self.edges_lanes::<AVX_EDGE_LANES, true>(range, pos, nrm)
    }

    #[inline(always)]
    fn edges_lanes<const N: usize, const AVX: bool>(
        &self,
        range: Range<usize>,
        pos: &mut [Vec3],
        nrm: &mut [Vec3],
    ) {
        let per_edge = self.lat.edge_basis.len();
        let p = self.t.positions;
        let n = &self.t.unit;
        for (g, group) in self.t.edges[range].chunks(N).enumerate() {
            let e = |l: usize| group[l.min(group.len() - 1)];
            let lanes = |end: usize, of: &[Vec3]| V3::gather(|l| of[e(l)[end] as usize]);
            let edge =
                EdgeL::<Fx<N>>::from_guarded(lanes(0, p), lanes(0, n), lanes(1, p), lanes(1, n));
            let base = N * g * per_edge;
            let count = group.len();
            let gpos = &mut pos[base..base + count * per_edge];
            let gnrm = &mut nrm[base..base + count * per_edge];
            for (s, k) in self.lat.edge_basis.iter().enumerate().take(per_edge) {
                let (q, m) = edge.eval_l(k);
                #[cfg(target_arch = "x86_64")]
                if AVX && count == N && s + 1 < per_edge {
                    // SAFETY: AVX only in the AVX paths; all lanes; not a lane's last point.
                    unsafe {
                        store_point_avx(gpos, per_edge, s, &q);
                        store_point_avx(gnrm, per_edge, s, &m);
                    }
                    continue;
                }
                for l in 0..count {
                    // SAFETY: l < count and s < per_edge: below count · per_edge = len.
                    unsafe {
                        *gpos.get_unchecked_mut(l * per_edge + s) = q.lane(l);
                        *gnrm.get_unchecked_mut(l * per_edge + s) = m.lane(l);
                    }
                }
            }
        }
    }

    /// Interior points and triangles of patches `range` into their blocks.
    fn patches(&self, range: Range<usize>, pos: &mut [Vec3], nrm: &mut [Vec3], idx: &mut [u32]) {
        let lat = self.lat;
        let per_patch = lat.interior_count();
        let tri_idx = 3 * lat.triangles.len();

        if per_patch > 0 {
            self.interior(range.clone(), pos, nrm);
        }

        // Triangles: every corner slot's output index is `base[class] ± offset` (see
        // Lattice::slot_class), 8 slots at a time with AVX2.
        #[cfg(target_arch = "x86_64")]
        if self.simd && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            return unsafe { self.triangles_avx2(range, idx) };
        }
        for (r, t) in range.enumerate() {
            let (a, m) = self.patch_bases(t);
            let out = &mut idx[r * tri_idx..(r + 1) * tri_idx];
            for ((o, &c), &off) in out.iter_mut().zip(&lat.slot_class).zip(&lat.slot_offset) {
                let (a, m) = (a[c as usize & 7], m[c as usize & 7]);
                *o = a.wrapping_add((off ^ m).wrapping_sub(m));
            }
        }
    }
}

impl Ctx<'_, '_> {
    /// The output-index bases of patch `t`'s seven slot classes (corners 0–2, edges 0–2,
    /// interior; the 8th unused) and their signs as masks (all ones: the edge runs against the
    /// patch, its step `s` has index `base + per_edge − 1 − s`): a slot's index is
    /// `base + ((offset ^ mask) − mask)`, i.e. `base ± offset`.
    #[inline(always)]
    fn patch_bases(&self, t: usize) -> ([u32; 8], [u32; 8]) {
        let tri = &self.t.indices[3 * t..3 * t + 3];
        let eoh = &self.t.edge_of_halfedge[3 * t..3 * t + 3];
        let per_edge = self.lat.edge_basis.len() as u32;
        let per_patch = self.lat.interior_count() as u32;
        let mut a = [tri[0], tri[1], tri[2], 0, 0, 0, 0, 0];
        let mut m = [0u32; 8];
        for e in 0..3 {
            let base = self.edge_base + eoh[e] * per_edge;
            if tri[e] <= tri[(e + 1) % 3] {
                a[3 + e] = base;
            } else {
                a[3 + e] = (base + per_edge).wrapping_sub(1);
                m[3 + e] = u32::MAX;
            }
        }
        a[6] = self.interior_base + t as u32 * per_patch;
        (a, m)
    }

    /// The triangles of patches `range` into `idx` with AVX2: per 8 slots, two permutes pick
    /// the slots' bases and signs from the patch's 8-entry tables.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn triangles_avx2(&self, range: Range<usize>, idx: &mut [u32]) {
        use std::arch::x86_64::*;
        let lat = self.lat;
        let slots = lat.slot_class.len();
        let full = slots / 8 * 8;
        assert_eq!(idx.len(), range.len() * slots);
        for (r, t) in range.enumerate() {
            let (a, m) = self.patch_bases(t);
            let out = &mut idx[r * slots..(r + 1) * slots];
            // SAFETY: loads and stores of 8 u32 at `j < full <= slots`, within the class,
            // offset and output slices of `slots` elements each.
            let av = _mm256_loadu_si256(a.as_ptr() as *const __m256i);
            let mv = _mm256_loadu_si256(m.as_ptr() as *const __m256i);
            for j in (0..full).step_by(8) {
                let cls = _mm256_loadu_si256(lat.slot_class.as_ptr().add(j) as *const __m256i);
                let off = _mm256_loadu_si256(lat.slot_offset.as_ptr().add(j) as *const __m256i);
                let base = _mm256_permutevar8x32_epi32(av, cls);
                let sign = _mm256_permutevar8x32_epi32(mv, cls);
                let v = _mm256_add_epi32(base, _mm256_sub_epi32(_mm256_xor_si256(off, sign), sign));
                _mm256_storeu_si256(out.as_mut_ptr().add(j) as *mut __m256i, v);
            }
            for (j, o) in out.iter_mut().enumerate().skip(full) {
                let c = lat.slot_class[j] as usize & 7;
                let (b, s) = (a[c], m[c]);
                *o = b.wrapping_add((lat.slot_offset[j] ^ s).wrapping_sub(s));
            }
        }
    }

    /// Interior vertices of patches `range` into their blocks, [`PATCH_LANES`] patches at a
    /// time in SIMD lanes ([`AVX_PATCH_LANES`] where the CPU has AVX).
    fn interior(&self, range: Range<usize>, pos: &mut [Vec3], nrm: &mut [Vec3]) {
        #[cfg(target_arch = "x86_64")]
        if self.simd && std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX.
            return unsafe { self.interior_avx(range, pos, nrm) };
        }
        self.interior_lanes::<PATCH_LANES, false>(range, pos, nrm)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn interior_avx(&self, range: Range<usize>, pos: &mut [Vec3], nrm: &mut [Vec3]) {
        self.interior_lanes::<AVX_PATCH_LANES, true>(range, pos, nrm)
    }

    #[inline(always)]
    fn interior_lanes<const N: usize, const AVX: bool>(
        &self,
        range: Range<usize>,
        pos: &mut [Vec3],
        nrm: &mut [Vec3],
    ) {
        let lat = self.lat;
        let per_patch = lat.interior_count();
        let p = self.t.positions;
        let n = &self.t.unit;
        let indices = self.t.indices;
        for g in 0..range.len().div_ceil(N) {
            let t0 = range.start + N * g;
            let count = (range.end - t0).min(N);
            let t = |l: usize| t0 + l.min(count - 1);
            let lanes = |c: usize, of: &[Vec3]| V3::gather(|l| of[indices[3 * t(l) + c] as usize]);
            let patch = PatchL::<Fx<N>>::from_guarded(
                [lanes(0, p), lanes(1, p), lanes(2, p)],
                [lanes(0, n), lanes(1, n), lanes(2, n)],
            );
            let base = N * g * per_patch;
            let gpos = &mut pos[base..base + count * per_patch];
            let gnrm = &mut nrm[base..base + count * per_patch];
            for (k, basis) in lat.interior_basis.iter().enumerate().take(per_patch) {
                let (q, m) = patch.eval_local_l(basis);
                let q = patch.origin + q;
                #[cfg(target_arch = "x86_64")]
                if AVX && count == N && k + 1 < per_patch {
                    // SAFETY: AVX only in the AVX paths; all lanes; not a lane's last point.
                    unsafe {
                        store_point_avx(gpos, per_patch, k, &q);
                        store_point_avx(gnrm, per_patch, k, &m);
                    }
                    continue;
                }
                for l in 0..count {
                    // SAFETY: l < count and k < per_patch: below count · per_patch = len.
                    unsafe {
                        *gpos.get_unchecked_mut(l * per_patch + k) = q.lane(l);
                        *gnrm.get_unchecked_mut(l * per_patch + k) = m.lane(l);
                    }
                }
            }
        }
    }
}

// The AVX point store writes a Vec3 as the first 12 of 16 bytes.
const _: () = assert!(std::mem::size_of::<Vec3>() == 12 && std::mem::align_of::<Vec3>() == 4);

/// Point `k` of all 8 lanes (`v`, lane `l` to `out[l · per + k]`) with AVX: x, y, z are
/// transposed in registers (a 4×4 transpose per 128-bit half) and every lane's Vec3 goes out as
/// one 16-byte store instead of three single-float extracts. The 4 bytes past the Vec3 land on
/// the x of point `k + 1` of the same lane, which is written after this one: hence `k + 1 < per`
/// (a lane's last point must use exact stores). Pure data movement.
///
/// # Safety
/// The CPU must have AVX; `N == 8`, `out.len() == 8 · per`, `k + 1 < per`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn store_point_avx<const N: usize>(out: &mut [Vec3], per: usize, k: usize, v: &V3<Fx<N>>) {
    use std::arch::x86_64::*;
    assert!(N == 8 && out.len() == 8 * per && k + 1 < per);
    // (No closures: a closure does not inherit `target_feature`; the intrinsics would become
    // calls.)
    let x = _mm256_loadu_ps(v.x.0.as_ptr());
    let y = _mm256_loadu_ps(v.y.0.as_ptr());
    let z = _mm256_loadu_ps(v.z.0.as_ptr());
    let a = _mm256_unpacklo_ps(x, y); // x0 y0 x1 y1 | x4 y4 x5 y5
    let b = _mm256_unpacklo_ps(z, z); // z0 z0 z1 z1 | z4 z4 z5 z5
    let c = _mm256_unpackhi_ps(x, y); // x2 y2 x3 y3 | x6 y6 x7 y7
    let d = _mm256_unpackhi_ps(z, z);
    let t = [
        _mm256_shuffle_ps::<0x44>(a, b), // x0 y0 z0 z0 | x4 y4 z4 z4
        _mm256_shuffle_ps::<0xEE>(a, b), // lane 1 | lane 5
        _mm256_shuffle_ps::<0x44>(c, d), // lane 2 | lane 6
        _mm256_shuffle_ps::<0xEE>(c, d), // lane 3 | lane 7
    ];
    let base = out.as_mut_ptr() as *mut f32;
    for (i, ti) in t.iter().enumerate() {
        // SAFETY: 16 bytes at element l·per + k (l = i, i + 4 < 8) end inside element
        // l·per + k + 1 < 8·per.
        _mm_storeu_ps(base.add(3 * (i * per + k)), _mm256_castps256_ps128(*ti));
        _mm_storeu_ps(
            base.add(3 * ((i + 4) * per + k)),
            _mm256_extractf128_ps::<1>(*ti),
        );
    }
}

/// The threads a one-shot run with these output sizes really uses for a requested `threads`
/// (0 = all cores): at most one per [`MIN_VERTICES_PER_THREAD`] output vertices (a thread costs
/// more to start than it saves below that) and one per patch.
pub fn threads_for(counts: &TessCounts, threads: usize) -> usize {
    resolve_threads(threads)
        .min(counts.vertices.div_ceil(MIN_VERTICES_PER_THREAD))
        .min(counts.input_triangles)
        .max(1)
}

/// Threads for `threads` (0 = all available cores).
pub fn resolve_threads(threads: usize) -> usize {
    if threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        threads
    }
}

/// Splits `s` into parts of `(bounds[r+1] - bounds[r]) * unit` elements.
fn split_parts<'s, T>(mut s: &'s mut [T], bounds: &[usize], unit: usize) -> Vec<&'s mut [T]> {
    let mut out = Vec::with_capacity(bounds.len().saturating_sub(1));
    for w in bounds.windows(2) {
        let (a, b) = std::mem::take(&mut s).split_at_mut((w[1] - w[0]) * unit);
        out.push(a);
        s = b;
    }
    out
}

/// Numbers the undirected edges of `indices`: a counting sort of the half-edges by lower vertex
/// `lo` (stable, so half-edge order within a bucket), then one pass per bucket that gives each
/// new higher vertex `hi` the next edge id (a stamp array replaces a sort). Edge order: `lo`
/// ascending, then order of the first half-edge. Returns the edges and the edge id of every
/// half-edge `3t + e`. Linear time and memory; no hashing.
fn build_edges(nv: usize, indices: &[u32]) -> (Vec<[u32; 2]>, Vec<u32>) {
    let nh = indices.len();
    let half_edges = |t: &[u32]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
    let mut start = vec![0u32; nv + 1];
    for t in indices.chunks_exact(3) {
        for (a, b) in half_edges(t) {
            start[a.min(b) as usize + 1] += 1;
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    // Counting sort of the half-edges by `lo` (stable: triangle order within a bucket); the
    // (lo, hi) pairs are recomputed from the indices rather than stored.
    let mut fill: Vec<u32> = start[..nv].to_vec();
    let mut slots = vec![[0u32; 2]; nh];
    for (k, t) in indices.chunks_exact(3).enumerate() {
        for (e, (a, b)) in half_edges(t).into_iter().enumerate() {
            let f = &mut fill[a.min(b) as usize];
            slots[*f as usize] = [a.max(b), (3 * k + e) as u32];
            *f += 1;
        }
    }
    drop(fill);
    let mut edges = Vec::with_capacity(nh / 2 + 1);
    let mut eoh = vec![0u32; nh];
    // mark[hi] = [lo + 1, id] once edge (lo, hi) got its id (one look-up for both).
    let mut mark = vec![[0u32; 2]; nv];
    for v in 0..nv {
        let tag = v as u32 + 1;
        for &[hi, h] in &slots[start[v] as usize..start[v + 1] as usize] {
            let m = &mut mark[hi as usize];
            if m[0] != tag {
                *m = [tag, edges.len() as u32];
                edges.push([v as u32, hi]);
            }
            eoh[h as usize] = m[1];
        }
    }
    (edges, eoh)
}

/// How the tessellator finds a mesh's edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EdgeSearch {
    /// Half-edges counting-sorted by their lower vertex: linear time.
    #[default]
    Sorted,
    /// Each half-edge looked up by a linear scan of the edges found so far: quadratic time,
    /// the thesis' pnTess (its fault `quadratic-edge-search`, src/thesis/faults.rs).
    LinearScan,
}

/// [`build_edges`]'s result by the thesis' linear scan: edges in order of first occurrence,
/// then stably sorted by their lower vertex, which is [`build_edges`]'s order (by `lo`, then
/// first occurrence), so that the tessellation is the same.
fn build_edges_by_scan(indices: &[u32]) -> (Vec<[u32; 2]>, Vec<u32>) {
    let mut found: Vec<[u32; 2]> = Vec::new();
    let mut eoh = Vec::with_capacity(indices.len());
    for t in indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let key = [a.min(b), a.max(b)];
            let id = match found.iter().position(|e| *e == key) {
                Some(i) => i,
                None => {
                    found.push(key);
                    found.len() - 1
                }
            };
            eoh.push(id as u32);
        }
    }
    let mut order: Vec<u32> = (0..found.len() as u32).collect();
    order.sort_by_key(|&i| found[i as usize][0]);
    let mut renumber = vec![0u32; found.len()];
    for (new, &old) in order.iter().enumerate() {
        renumber[old as usize] = new as u32;
    }
    let edges = order.iter().map(|&i| found[i as usize]).collect();
    (
        edges,
        eoh.into_iter().map(|e| renumber[e as usize]).collect(),
    )
}

/// One-shot tessellation of `mesh` at `level` on one thread, the edges found by `search`.
pub fn tessellate_one_shot(
    mesh: &Mesh,
    level: u32,
    search: EdgeSearch,
) -> Result<TessMesh, TessError> {
    if level > MAX_LEVEL {
        return Err(TessError::LevelTooHigh(level));
    }
    let mut out = TessMesh::default();
    Tessellator::with_edge_search(mesh, search)?.run_into(level, 1, &mut out)?;
    Ok(out)
}

/// Tessellates `mesh` as `opts` says into a new mesh.
pub fn tessellate(mesh: &Mesh, opts: &TessOptions) -> Result<TessMesh, TessError> {
    let mut out = TessMesh::default();
    tessellate_into(mesh, opts, &mut out)?;
    Ok(out)
}

/// Tessellates `mesh` as `opts` says into `out`, reusing its allocations.
pub fn tessellate_into(
    mesh: &Mesh,
    opts: &TessOptions,
    out: &mut TessMesh,
) -> Result<(), TessError> {
    if opts.level > MAX_LEVEL {
        return Err(TessError::LevelTooHigh(opts.level));
    }
    match opts.mode {
        TessMode::OneShot => Tessellator::new(mesh)?.run_into(opts.level, opts.threads, out),
        TessMode::Recursive => {
            let tess = Tessellator::new(mesh)?;
            if opts.level == 0 {
                tess.run_into(0, opts.threads, out)?;
            } else {
                tess.run_into(1, opts.threads, out)?;
                let mut tmp = TessMesh::default();
                for _ in 1..opts.level {
                    std::mem::swap(out, &mut tmp);
                    Tessellator::from_parts(&tmp.positions, &tmp.normals, &tmp.indices)?.run_into(
                        1,
                        opts.threads,
                        out,
                    )?;
                }
            }
            out.level = opts.level;
            out.mode = TessMode::Recursive;
            out.counts.input_vertices = mesh.positions.len();
            out.counts.input_triangles = mesh.indices.len() / 3;
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_linear_scan_finds_the_same_edges_in_the_same_order() {
        let mesh = crate::scene::BuiltinMesh::Blob.mesh();
        let sorted = build_edges(mesh.positions.len(), &mesh.indices);
        assert_eq!(build_edges_by_scan(&mesh.indices), sorted);
        let a = tessellate_one_shot(&mesh, 2, EdgeSearch::Sorted).unwrap();
        let b = tessellate_one_shot(&mesh, 2, EdgeSearch::LinearScan).unwrap();
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.indices, b.indices);
    }

    #[test]
    fn lattice_counts_and_orientation() {
        for level in 0..=5 {
            let lat = Lattice::new(level);
            let n = lat.n as usize;
            assert_eq!(lat.points, (n + 1) * (n + 2) / 2);
            assert_eq!(lat.triangles.len(), n * n);
            assert_eq!(
                lat.interior_count(),
                if n >= 2 { (n - 1) * (n - 2) / 2 } else { 0 }
            );
            // Every point used, orientation positive in (j, k).
            let mut ij = vec![(0i64, 0i64); lat.points];
            for i in 0..=n {
                for j in 0..=n - i {
                    let id = (0..i).map(|r| n - r + 1).sum::<usize>() + j;
                    ij[id] = (j as i64, (n - i - j) as i64);
                }
            }
            for t in &lat.triangles {
                let [a, b, c] = t.map(|k| ij[k as usize]);
                let det = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
                assert_eq!(det, 1, "level {level} {t:?}");
            }
        }
    }

    /// The AVX/AVX2 paths (where this CPU has them) and the portable ones give the same output
    /// bit for bit, and the triangles equal a direct look-up of every lattice point's output
    /// vertex (the class/offset scheme of `Lattice::slot_class`).
    #[test]
    fn simd_and_portable_paths_agree_and_indices_match_the_lattice() {
        let mut mesh = crate::scene::procedural::blob().weld_by_position();
        mesh.rebuild_normals_area_weighted();
        let t = Tessellator::new(&mesh).unwrap();
        for level in 0..=4 {
            let mut a = TessMesh::default();
            let mut b = TessMesh::default();
            t.run_into_with(level, 1, &mut a, true).unwrap();
            t.run_into_with(level, 1, &mut b, false).unwrap();
            let bits = |m: &TessMesh| -> Vec<u32> {
                m.positions
                    .iter()
                    .chain(&m.normals)
                    .flat_map(|v| v.to_array().map(f32::to_bits))
                    .collect()
            };
            assert_eq!(bits(&a), bits(&b), "level {level}: vertices");
            assert_eq!(a.indices, b.indices, "level {level}: indices");
            if level == 0 {
                continue;
            }
            // Reference: each lattice point's output vertex, looked up point by point.
            let lat = Lattice::new(level);
            let (n, per_edge) = (lat.n, lat.n - 1);
            let nv = mesh.positions.len() as u32;
            let ne = t.edges().len() as u32;
            let per_patch = lat.interior_count() as u32;
            for (p, tri) in mesh.indices.chunks_exact(3).enumerate() {
                let mut local = vec![u32::MAX; lat.points];
                for c in 0..3 {
                    local[lat.corner_ids[c] as usize] = tri[c];
                }
                for e in 0..3 {
                    let (va, vb) = (tri[e], tri[(e + 1) % 3]);
                    let id = t.edge_of_halfedge[3 * p + e];
                    assert_eq!(t.edges()[id as usize], [va.min(vb), va.max(vb)]);
                    for (s, &l) in lat.edge_ids[e].iter().enumerate() {
                        let step = if va <= vb {
                            s as u32
                        } else {
                            per_edge - 1 - s as u32
                        };
                        local[l as usize] = nv + id * per_edge + step;
                    }
                }
                for (k, &l) in lat.interior_ids.iter().enumerate() {
                    local[l as usize] = nv + ne * per_edge + p as u32 * per_patch + k as u32;
                }
                let tris = (n * n) as usize;
                for (j, lt) in lat.triangles.iter().enumerate() {
                    let got = &a.indices[3 * (p * tris + j)..3 * (p * tris + j) + 3];
                    assert_eq!(
                        got,
                        lt.map(|l| local[l as usize]),
                        "level {level} patch {p}"
                    );
                }
            }
        }
    }

    #[test]
    fn edges_are_deduplicated() {
        // Two triangles sharing edge (1, 2), one degenerate.
        let idx = [0, 1, 2, 2, 1, 3, 3, 3, 0];
        let (edges, eoh) = build_edges(4, &idx);
        assert_eq!(
            edges,
            vec![[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3], [3, 3]]
        );
        assert_eq!(eoh[1], eoh[3]);
        assert_eq!(edges[eoh[6] as usize], [3, 3]);
    }
}
