//! CPU tessellation of a [`Mesh`] with PN triangles (the webgl1 profile's tessellate pass), the
//! index-format plan for WebGL 1, and the tessellation benchmark.
//!
//! # One-shot (default)
//!
//! Level `L` (0..=[`MAX_LEVEL`]; the webgl1 pipeline uses 0..=3) evaluates the **original** PN
//! patch of every triangle once on the barycentric lattice of `L` midpoint splits:
//! `n = 2^L` segments per edge, lattice points `(i/n, j/n, k/n)` with `i + j + k = n` (`i/n` is
//! the weight `u` of corner 0, `j/n` = `v` of corner 1, `k/n` = `w` of corner 2; exact in f32
//! since `n` is a power of two), `4^L = n²` triangles per patch. This is the surface the GL 4.5
//! TES renders (at other domain points: see docs/DESIGN.md §3, compare by evaluating
//! [`crate::pn::PnPatch::eval`] at the captured `gl_TessCoord`s).
//!
//! # Output layout ([`TessMesh`])
//!
//! Vertices, in this order (so the layout is deterministic and independent of thread count):
//! 1. `V` corner vertices: output vertex `i` is input vertex `i` (position bit-identical, normal
//!    = its sanitized unit normal), including unreferenced input vertices.
//! 2. `E·(n-1)` edge vertices: the mesh's undirected edges `(lo, hi)` (lower vertex index
//!    first) are numbered by `lo` ascending, then by the first half-edge (triangle order, edges
//!    0→1, 1→2, 2→0 of each) that uses them; edge `e`'s interior points occupy
//!    the block `V + e·(n-1) ..`, point `s = 1..n-1` at offset `s-1`, at parameter `t = s/n`
//!    from `lo`. Evaluated once with [`crate::pn::PnEdge`] built from `(lo, hi)`: watertight and
//!    bit-identical for every triangle on that edge (see the `pn` module docs for why the
//!    patches themselves are not used there).
//! 3. `T·(n-1)(n-2)/2` interior vertices: patch `t`'s block at
//!    `V + E·(n-1) + t·(n-1)(n-2)/2`, lattice points with `i, j, k ≥ 1` in order of `i`
//!    ascending, then `j` ascending (see [`cpu::Lattice`]).
//!
//! Triangles: patch `t` owns triangles `t·n² .. (t+1)·n²` (so the patch of triangle `k` is
//! `k >> 2L`, [`TessMesh::patch_of_triangle`]), wound like the input triangle.
//!
//! # Recursive ([`TessMode::Recursive`]) — reproduces the thesis, not the GPU surface
//!
//! The thesis' CPU code re-fits a new PN patch to every sub-triangle at every level: level `L`
//! is `L` one-shot level-1 passes, each on the previous output (its positions and PN normals).
//! That is a different surface from the one-shot patch (it drifts further from the flat
//! triangle at every level) and is offered only to reproduce the thesis' numbers; reports must
//! name it. Output layout: that of the last level-1 pass; triangle `k` still comes from input
//! patch `k >> 2L`.

pub mod bench;
pub mod cpu;

use std::ops::Range;

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

use crate::pn::{safe_normalize, FALLBACK_NORMAL};
use crate::scene::Mesh;

pub use cpu::{tessellate, tessellate_into, tessellate_one_shot, EdgeSearch, Tessellator};

/// Highest level accepted: 2^8 = 256 segments per edge, 65 536 triangles per patch. (GL's own
/// limit is a tessellation level of 64 = 2^6; level 8 only exists for density sweeps on small
/// meshes.)
pub const MAX_LEVEL: u32 = 8;
/// Levels the webgl1 pipeline offers by default.
pub const DEFAULT_LEVELS: Range<u32> = 0..4;

/// A requested lattice level as the web profiles take it (webgl1's CPU tessellator, webgl2's
/// vertex shader, webgpu's compute pass): a whole number 0 to [`MAX_LEVEL`]; anything else
/// (negative, fractional, NaN, too high) is an error naming it.
pub fn lattice_level(requested: f32) -> anyhow::Result<u32> {
    if !(0.0..=MAX_LEVEL as f32).contains(&requested) || requested.fract() != 0.0 {
        anyhow::bail!(
            "lattice tessellation level {requested} (webgl1, webgl2, webgpu): the lattice takes \
             whole levels 0 to {MAX_LEVEL}"
        );
    }
    Ok(requested as u32)
}
/// Most distinct vertices one 16-bit-indexed draw can reference (indices 0..=65535; WebGL 1 has
/// no primitive restart, so 65535 is an ordinary index).
pub const MAX_U16_VERTICES: usize = 65_536;

/// How sub-triangles get their surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TessMode {
    /// Evaluate the original PN patch once on the level's lattice (what the GPU renders).
    #[default]
    OneShot,
    /// The thesis' fault: re-fit a PN patch to every sub-triangle at every level.
    Recursive,
}

impl TessMode {
    pub fn name(self) -> &'static str {
        match self {
            TessMode::OneShot => "one_shot",
            TessMode::Recursive => "recursive",
        }
    }
}

/// What to tessellate how.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TessOptions {
    /// 0..=[`MAX_LEVEL`]; 0 returns the input mesh (with sanitized normals).
    pub level: u32,
    pub mode: TessMode,
    /// Worker threads: 1 = single-threaded, 0 = all available cores. The output is bit-identical
    /// for every thread count.
    pub threads: usize,
}

impl Default for TessOptions {
    fn default() -> Self {
        TessOptions {
            level: 1,
            mode: TessMode::OneShot,
            threads: 1,
        }
    }
}

impl TessOptions {
    pub fn new(level: u32) -> Self {
        TessOptions {
            level,
            ..Default::default()
        }
    }
}

/// Why a mesh cannot be tessellated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TessError {
    #[error("tessellation level {0} is above the maximum {MAX_LEVEL}")]
    LevelTooHigh(u32),
    #[error("{0} indices is not a whole number of triangles")]
    PartialTriangle(usize),
    #[error("triangle {triangle} refers to vertex {index}, but the mesh has {vertices} vertices")]
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        vertices: usize,
    },
    #[error("vertex {0} has a non-finite position")]
    NonFinitePosition(usize),
    #[error(
        "level {level} output would have {vertices} vertices and {triangles} triangles: more than \
         32-bit indices / one GL draw (2^31-1 indices) can hold"
    )]
    TooLarge {
        level: u32,
        vertices: u64,
        triangles: u64,
    },
}

/// Sizes of a tessellation's output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TessCounts {
    pub input_vertices: usize,
    pub input_triangles: usize,
    /// Undirected mesh edges (of the last pass, for recursive mode).
    pub edges: usize,
    pub corner_vertices: usize,
    pub edge_vertices: usize,
    pub interior_vertices: usize,
    pub vertices: usize,
    pub triangles: usize,
}

impl TessCounts {
    /// Bytes of the output arrays: positions and normals (12 bytes each a vertex) and 32-bit
    /// indices (12 bytes a triangle).
    pub fn output_bytes(&self) -> usize {
        self.vertices * 24 + self.triangles * 12
    }
}

/// A tessellated mesh.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TessMesh {
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position.
    pub normals: Vec<Vec3>,
    /// Three per triangle, counter-clockwise like the input.
    pub indices: Vec<u32>,
    pub level: u32,
    pub mode: TessMode,
    pub counts: TessCounts,
}

impl TessMesh {
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The input triangle (patch) that output triangle `tri` belongs to.
    pub fn patch_of_triangle(&self, tri: usize) -> usize {
        tri >> (2 * self.level)
    }

    /// For every output triangle, the barycentrics of its three corners in the domain of its
    /// input patch ([`patch_of_triangle`](Self::patch_of_triangle)), `(u, v, w)` weighting the
    /// patch's corners 0, 1, 2. Exact in f32 (dyadic with at most `level` bits).
    ///
    /// One-shot: lattice triangle `k mod 4^L` of [`cpu::Lattice`] at level `L`. Recursive: the
    /// composition of `L` level-1 lattices (pass `m`'s triangle `k` is level-1 triangle `k mod 4`
    /// of pass `m − 1`'s triangle `k / 4`, so its corners are those lattice points mapped through
    /// the parent's corner barycentrics). The recursive mode puts these parameters on the re-fit
    /// surface, not the original patch: evaluating the original patch at them measures the
    /// thesis' re-fit error.
    pub fn triangle_barycentrics(&self) -> Vec<[Vec3; 3]> {
        let corners = |lat: &cpu::Lattice| -> Vec<[Vec3; 3]> {
            let n = lat.n;
            let mut coords = vec![Vec3::ZERO; lat.points];
            let mut id = 0;
            for i in 0..=n {
                for j in 0..=n - i {
                    coords[id] = Vec3::new(i as f32, j as f32, (n - i - j) as f32) / n as f32;
                    id += 1;
                }
            }
            lat.triangles
                .iter()
                .map(|t| t.map(|l| coords[l as usize]))
                .collect()
        };
        let patches = self.counts.input_triangles;
        match self.mode {
            TessMode::OneShot => {
                let local = corners(&cpu::Lattice::new(self.level));
                (0..self.triangle_count())
                    .map(|k| local[k % local.len()])
                    .collect()
            }
            TessMode::Recursive => {
                let one = corners(&cpu::Lattice::new(1));
                let mut bary: Vec<[Vec3; 3]> = vec![[Vec3::X, Vec3::Y, Vec3::Z]; patches];
                for _ in 0..self.level {
                    bary = bary
                        .iter()
                        .flat_map(|parent| {
                            one.iter().map(move |child| {
                                child.map(|l| parent[0] * l.x + parent[1] * l.y + parent[2] * l.z)
                            })
                        })
                        .collect();
                }
                debug_assert_eq!(bary.len(), self.triangle_count());
                bary
            }
        }
    }

    /// The output as a [`Mesh`] (copies).
    pub fn to_mesh(&self) -> Mesh {
        Mesh {
            positions: self.positions.clone(),
            normals: self.normals.clone(),
            indices: self.indices.clone(),
        }
    }

    /// Index-format plan for this mesh (see [`index_plan`]).
    pub fn index_plan(&self, has_uint_ext: bool) -> IndexPlan {
        index_plan(self.vertex_count(), has_uint_ext, &self.indices)
    }
}

/// Per-vertex unit normals as the tessellator uses them, and as the GL path must upload them so
/// that both profiles see the same patches: each input normal through
/// [`safe_normalize`]; a zero, non-finite or missing normal becomes the normalized area-weighted
/// sum of the vertex's faces' normals (f64 cross products), else [`FALLBACK_NORMAL`].
/// Per vertex rather than per patch, so that every patch around a vertex gets the same normal
/// (the per-patch face-normal guard inside [`crate::pn::PnPatch`] would crack the mesh).
/// Indices out of range are ignored here.
pub fn sanitize_vertex_normals(mesh: &Mesh) -> Vec<Vec3> {
    sanitize_normals_slices(&mesh.positions, &mesh.normals, &mesh.indices)
}

/// [`sanitize_vertex_normals`] over the three arrays.
pub(crate) fn sanitize_normals_slices(
    positions: &[Vec3],
    normals: &[Vec3],
    indices: &[u32],
) -> Vec<Vec3> {
    let nv = positions.len();
    let mut out = Vec::with_capacity(nv);
    let mut bad = Vec::new();
    for i in 0..nv {
        let n = normals.get(i).copied().unwrap_or(Vec3::ZERO);
        let s = safe_normalize(n, Vec3::ZERO);
        if s == Vec3::ZERO {
            bad.push(i);
        }
        out.push(s);
    }
    if bad.is_empty() {
        return out;
    }
    let mut sums = vec![DVec3::ZERO; nv];
    for t in indices.chunks_exact(3) {
        let Some(p) = t
            .iter()
            .map(|&i| positions.get(i as usize).map(|p| p.as_dvec3()))
            .collect::<Option<Vec<_>>>()
        else {
            continue;
        };
        let c = (p[1] - p[0]).cross(p[2] - p[0]);
        if c.is_finite() {
            for &i in t {
                sums[i as usize] += c;
            }
        }
    }
    for i in bad {
        let s = sums[i];
        let l = s.length();
        out[i] = if l > 0.0 && l.is_finite() {
            safe_normalize((s / l).as_vec3(), FALLBACK_NORMAL)
        } else {
            FALLBACK_NORMAL
        };
    }
    out
}

/// How a WebGL 1 page must draw a mesh's indices.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum IndexPlan {
    /// ≤ 65 536 vertices: one draw with `UNSIGNED_SHORT` indices.
    U16,
    /// More, and OES_element_index_uint is available: one draw with `UNSIGNED_INT` indices.
    U32,
    /// More, without the extension: consecutive triangle ranges, each referencing ≤ 65 536
    /// distinct vertices; build the per-draw arrays with [`split_draws`].
    SplitDraws(Vec<Range<usize>>),
}

/// Chooses the index format (see [`IndexPlan`]). For split draws, triangles are grouped greedily
/// in their order (so a patch's triangles stay together), a new group starting when the next
/// triangle would push the group past [`MAX_U16_VERTICES`] distinct vertices. Ranges are in
/// triangles (`indices[3·r.start .. 3·r.end]`). Indices ≥ `vertex_count` are tolerated (counted
/// as vertices); a trailing partial triangle is ignored.
pub fn index_plan(vertex_count: usize, has_uint_ext: bool, indices: &[u32]) -> IndexPlan {
    if vertex_count <= MAX_U16_VERTICES {
        return IndexPlan::U16;
    }
    if has_uint_ext {
        return IndexPlan::U32;
    }
    let size = indices
        .iter()
        .map(|&i| i as usize + 1)
        .max()
        .unwrap_or(0)
        .max(vertex_count);
    let mut stamp = vec![u32::MAX; size];
    let mut ranges = Vec::new();
    let mut group = 0u32;
    let mut start = 0usize;
    let mut count = 0usize;
    for (k, t) in indices.chunks_exact(3).enumerate() {
        let fresh = |stamp: &[u32], g: u32| {
            let mut c = 0;
            for (m, &i) in t.iter().enumerate() {
                if stamp[i as usize] != g && !t[..m].contains(&i) {
                    c += 1;
                }
            }
            c
        };
        let mut new = fresh(&stamp, group);
        if count + new > MAX_U16_VERTICES {
            ranges.push(start..k);
            start = k;
            group += 1;
            count = 0;
            new = fresh(&stamp, group);
        }
        for &i in t {
            stamp[i as usize] = group;
        }
        count += new;
    }
    let end = indices.len() / 3;
    if start < end {
        ranges.push(start..end);
    }
    IndexPlan::SplitDraws(ranges)
}

/// One 16-bit draw of a split mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawBatch {
    /// The triangles of the source mesh this draw covers.
    pub triangles: Range<usize>,
    /// Draw-local vertices, in order of first reference.
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Draw-local indices.
    pub indices: Vec<u16>,
    /// Source vertex of each draw-local vertex.
    pub source_vertex: Vec<u32>,
}

/// Builds the per-draw vertex and 16-bit index arrays for the ranges of
/// [`IndexPlan::SplitDraws`]. Panics if a range has more than [`MAX_U16_VERTICES`] distinct
/// vertices or an index is out of range of `positions`/`normals` (ranges from [`index_plan`]
/// over a [`TessMesh`] never do).
pub fn split_draws(
    positions: &[Vec3],
    normals: &[Vec3],
    indices: &[u32],
    ranges: &[Range<usize>],
) -> Vec<DrawBatch> {
    let mut local = vec![u32::MAX; positions.len()];
    ranges
        .iter()
        .map(|r| {
            let mut b = DrawBatch {
                triangles: r.clone(),
                positions: Vec::new(),
                normals: Vec::new(),
                indices: Vec::with_capacity(r.len() * 3),
                source_vertex: Vec::new(),
            };
            for &i in &indices[3 * r.start..3 * r.end] {
                let slot = &mut local[i as usize];
                if *slot == u32::MAX {
                    assert!(
                        b.source_vertex.len() < MAX_U16_VERTICES,
                        "draw range {r:?} references more than {MAX_U16_VERTICES} vertices"
                    );
                    *slot = b.source_vertex.len() as u32;
                    b.source_vertex.push(i);
                    b.positions.push(positions[i as usize]);
                    b.normals.push(normals[i as usize]);
                }
                b.indices.push(*slot as u16);
            }
            for &v in &b.source_vertex {
                local[v as usize] = u32::MAX;
            }
            b
        })
        .collect()
}
