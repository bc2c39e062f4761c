//! CPU ray-traced ground truth of the AO quantity (DESIGN.md §4), from a G-buffer.
//!
//! The quantity is the one [`crate::passes::ao`] defines: ambient obscurance
//! `occlusion(p, n) = (1/π) ∫_hemisphere(n) W(d(ω)) cosθ dω` with `W(d) = max(0, 1 − d²/R²)`, shaded
//! as [`AoParams::shade`]. For every covered pixel of the G-buffer:
//!
//! 1. the view-space point p is rebuilt from the pixel centre and the linear depth
//!    ([`reconstruct`]), the normal n is the G-buffer's (normalized; a zero normal faces the
//!    camera). The normal is used as given, as the AO passes use it: no flip towards the eye;
//! 2. the ray origin is p + ε·n with ε = [`EPS_SCENE`]·(mesh bounding-box diagonal) +
//!    [`EPS_DEPTH`]·depth, which clears the f32 error of the reconstructed point and of the
//!    intersection test and is far below R for any sensible radius;
//! 3. rays_per_pixel cosine-weighted directions about n ([`sampling`]: K = 16 replicates of an
//!    M-point randomly shifted Hammersley set, K·M ≥ the requested count) are traced against the
//!    mesh in view space (BVH from `obvhs`, [`bvh`]) with closest hit up to R: a hit at d ≤ R adds
//!    W(d), a miss adds 0. Since the directions have density cosθ/π, the mean of W *is* the
//!    estimator of (1/π)∫ W cosθ dω;
//! 4. the pixel gets `shade(occlusion)`; its standard error is intensity × the standard error of
//!    the occlusion estimate, from the spread of the K replicate means (an unbiased estimate of
//!    the estimator's variance, stratification gain included). It is the error of the unclamped
//!    `1 − intensity·occlusion`; clamping can only shrink the error.
//!
//! Background pixels (depth ≤ 0) are 1 with error 0. Pixels whose depth or normal is not finite
//! have no truth: NaN in `ao` and `std_error`, counted in [`Truth::invalid_pixels`]. Faces are hit
//! from both sides (no culling, as the geometry pass draws).
//!
//! Directions are deterministic: each pixel seeds its own generator from its index and
//! [`AoParams::seed`], so the result does not depend on the thread count. Rows are spread over
//! `std::thread::available_parallelism()` threads.
//!
//! The mesh must be the one the G-buffer was rendered from (for a tessellated run: the
//! tessellated mesh), in world space; the camera transforms it to view space once.
//!
//! What a comparison with the screen-space methods measures: the truth sees every surface
//! within R, the methods only what the depth buffer holds. Where every occluder is on screen
//! and in view (a floor meeting a wall seen obliquely, `tests/ao_truth.rs`) they agree within
//! about 0.02 a pixel and FLIP 0.03–0.05. On the built-in hall at 640×360 (camera at eye
//! height among pews and columns) they do not, and that is the estimators' bias. Measured,
//! classifying each truth ray's hit: of the mean occlusion 0.137, 0.065 comes from hits the
//! camera sees, 0.035 from hits hidden behind nearer surfaces and 0.037 from hits outside the
//! frustum. The truth shaded from the visible hits alone has mean AO 0.903 (HBAO 0.901, HBAO+
//! 0.908) and FLIP 0.28 against the full truth. SSAO (mean 0.828) also counts samples hidden far
//! behind foreground objects (its range check only weights them down), which is
//! over-occlusion, and it misses occluders seen edge-on. FLIP rises fast on grey images: the
//! truth plus 0.05 everywhere scores 0.16, plus 0.1 scores 0.25, an all-white image 0.47.

pub mod bvh;
pub mod cache;
pub mod reconstruct;
pub mod sampling;

use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use glam::{Mat3, Vec3};
use serde::Serialize;

use crate::passes::ao::{AoParams, SplitMix64};
use crate::passes::geometry::GBufferData;
use crate::scene::{CameraDesc, Mesh};

pub use bvh::SceneBvh;
pub use cache::{cache_key, cache_path};
pub use reconstruct::{view_position, world_position, PixelUnprojector};

/// Version of the estimator; part of the cache key and file, so a change of the algorithm
/// invalidates old cache files.
pub const TRUTH_VERSION: u32 = 2;

/// Default rays per pixel. Measured on the built-in hall (AO defaults: R = 2, intensity 1.5),
/// standard error of the shaded AO over covered pixels:
///
/// | rays | mean | p99 | max | share > 0.01 |
/// |---|---|---|---|---|
/// | 256 | 0.0096 | 0.0215 | 0.035 | 52 % |
/// | 512 | 0.0055 | 0.0126 | 0.021 | 7.4 % |
/// | 1024 | 0.0032 | 0.0073 | 0.015 | 0.02 % |
///
/// (the stratified sets beat 1/√N: the error falls about as N^-0.8). Two truths with different
/// seeds at 1024 rays differ by an RMS of 0.0037 per estimate against a stated 0.0038, so the
/// stated errors are honest. Cost on 2 cores: about 1.7–2.2 M rays/s, i.e. ~110–130 s at
/// 640×360 and ~21 min at 1920×1080 (hence the cache).
pub const DEFAULT_RAYS_PER_PIXEL: u32 = 1024;

/// Independent replicates per pixel (for the standard error).
pub const REPLICATES: u32 = 16;

/// Ray-origin offset along the normal: this fraction of the mesh's bounding-box diagonal ...
pub const EPS_SCENE: f32 = 1e-5;
/// ... plus this fraction of the pixel's depth.
pub const EPS_DEPTH: f32 = 1e-5;

/// What to compute the truth of.
#[derive(Clone, Copy)]
pub struct TruthRequest<'a> {
    /// The rendered mesh, world space.
    pub mesh: &'a Mesh,
    pub camera: &'a CameraDesc,
    pub width: u32,
    pub height: u32,
    /// The G-buffer to start from (gl4's, or [`cpu_gbuffer`]), `width`×`height`, rows top-down.
    pub gbuffer: &'a GBufferData,
    pub params: &'a AoParams,
    /// Requested rays per pixel (≥ 2); rounded up to a multiple of the replicate count.
    pub rays_per_pixel: u32,
}

/// The ground truth of one request.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// Shaded AO per pixel, rows top-down: 1 = unoccluded, 1 for background, NaN where the
    /// G-buffer was not finite.
    pub ao: Vec<f32>,
    /// Standard error of each pixel's `ao` (0 for background, NaN where `ao` is NaN):
    /// |intensity| × `occlusion_error`.
    pub std_error: Vec<f32>,
    /// The unshaded estimate (1/π)∫ W cosθ dω per pixel (0 for background, NaN where the
    /// G-buffer was not finite), and its standard error: for shading with another intensity.
    pub occlusion: Vec<f32>,
    pub occlusion_error: Vec<f32>,
    /// Mean, 99th percentile and maximum of `std_error` over covered, finite pixels.
    pub std_error_mean: f64,
    pub std_error_p99: f64,
    pub std_error_max: f64,
    /// Rays actually traced per covered pixel (the request rounded up).
    pub rays_per_pixel: u32,
    /// Seconds the estimate took to compute (for a cached result: when it was computed).
    pub seconds: f64,
    /// Pixels with depth > 0 (finite or not) / of those, the non-finite ones.
    pub covered_pixels: usize,
    pub invalid_pixels: usize,
    /// True when read from the cache.
    pub from_cache: bool,
    /// Set when the cache file could not be written (the result is still good).
    pub cache_warning: Option<String>,
}

/// The figures of a [`Truth`] for a run record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TruthSummary {
    pub rays_per_pixel: u32,
    pub replicates: u32,
    pub std_error_mean: f64,
    pub std_error_p99: f64,
    pub std_error_max: f64,
    pub seconds: f64,
    pub covered_pixels: usize,
    pub invalid_pixels: usize,
    pub from_cache: bool,
    pub estimator: &'static str,
}

impl Truth {
    pub fn summary(&self) -> TruthSummary {
        TruthSummary {
            rays_per_pixel: self.rays_per_pixel,
            replicates: REPLICATES.min(self.rays_per_pixel),
            std_error_mean: self.std_error_mean,
            std_error_p99: self.std_error_p99,
            std_error_max: self.std_error_max,
            seconds: self.seconds,
            covered_pixels: self.covered_pixels,
            invalid_pixels: self.invalid_pixels,
            from_cache: self.from_cache,
            estimator: "cosine-weighted rays, closest hit within R (obvhs CWBVH), \
                        mean of W(d)=max(0,1-d²/R²); shifted Hammersley replicates",
        }
    }
}

/// (replicates K, points per replicate M) for a requested ray count (≥ 2).
pub fn ray_plan(requested: u32) -> (u32, u32) {
    let k = REPLICATES.min(requested.max(2));
    (k, requested.max(2).div_ceil(k))
}

fn check_request(req: &TruthRequest<'_>) -> Result<()> {
    let g = req.gbuffer;
    let n = req.width as usize * req.height as usize;
    if (g.width, g.height) != (req.width, req.height) {
        bail!(
            "ground truth: the G-buffer is {}x{}, the request {}x{}",
            g.width,
            g.height,
            req.width,
            req.height
        );
    }
    if g.depth.len() != n || g.normals.len() != n {
        bail!(
            "ground truth: a {}x{} G-buffer holds {} depths and {} normals, not {n}",
            g.width,
            g.height,
            g.depth.len(),
            g.normals.len()
        );
    }
    if req.rays_per_pixel < 2 {
        bail!(
            "ground truth: rays_per_pixel must be at least 2 (got {}): one ray gives no error estimate",
            req.rays_per_pixel
        );
    }
    if !req.params.radius.is_finite() || !req.params.intensity.is_finite() {
        bail!(
            "ground truth: AO radius {} and intensity {} must be finite",
            req.params.radius,
            req.params.intensity
        );
    }
    Ok(())
}

/// Per-pixel generator seed from the pixel index and the AO seed.
fn pixel_seed(seed: u64, index: usize) -> u64 {
    let mut g = SplitMix64(seed ^ (index as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    g.next_u64()
}

/// The default thread count: `std::thread::available_parallelism()`.
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Runs `row_fn(y, row_a, row_b)` over all rows on `threads` threads.
fn for_rows<F>(threads: usize, width: usize, a: &mut [f32], b: &mut [f32], row_fn: F)
where
    F: Fn(usize, &mut [f32], &mut [f32]) + Sync,
{
    if width == 0 {
        return;
    }
    let threads = threads.min(a.len() / width).max(1);
    let rows = Mutex::new(a.chunks_mut(width).zip(b.chunks_mut(width)).enumerate());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let next = rows.lock().unwrap().next();
                let Some((y, (ra, rb))) = next else { break };
                row_fn(y, ra, rb);
            });
        }
    });
}

/// Mean, 99th percentile, max of the standard errors of covered finite pixels.
fn error_stats(se: &[f32], depth: &[f32]) -> (f64, f64, f64) {
    let covered: Vec<f32> = se
        .iter()
        .zip(depth)
        .filter(|(s, d)| **d > 0.0 && s.is_finite())
        .map(|(s, _)| *s)
        .collect();
    if covered.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mean = covered.iter().map(|&s| s as f64).sum::<f64>() / covered.len() as f64;
    let max = covered.iter().fold(0.0f32, |m, &s| m.max(s)) as f64;
    (
        mean,
        crate::measure::metrics::percentile(&covered, 0.99),
        max,
    )
}

fn counts(depth: &[f32], normals: &[Vec3]) -> (usize, usize) {
    let mut covered = 0;
    let mut invalid = 0;
    for (d, n) in depth.iter().zip(normals) {
        if !(d.is_finite() && n.is_finite()) {
            covered += 1;
            invalid += 1;
        } else if *d > 0.0 {
            covered += 1;
        }
    }
    (covered, invalid)
}

/// The occlusion estimate and its standard error at one view-space point.
fn occlusion_at(
    bvh: &SceneBvh,
    origin: Vec3,
    n: Vec3,
    params: &AoParams,
    k: u32,
    m: u32,
    seed: u64,
) -> (f32, f32) {
    let r = params.radius;
    let (t, b) = sampling::orthonormal_basis(n);
    let mut rng = SplitMix64(seed);
    let mut means = [0.0f64; REPLICATES as usize];
    for mean in means.iter_mut().take(k as usize) {
        let (sx, sy) = (rng.next_f32(), rng.next_f32());
        let mut sum = 0.0f64;
        for i in 0..m {
            let (u, v) = sampling::hammersley(i, m);
            let l = sampling::cosine_hemisphere(sampling::wrap01(u + sx), sampling::wrap01(v + sy));
            let dir = t * l.x + b * l.y + n * l.z;
            if let Some(hit) = bvh.closest_hit(origin, dir, 0.0, r) {
                sum += params.falloff(hit.t) as f64;
            }
        }
        *mean = sum / m as f64;
    }
    let means = &means[..k as usize];
    let occ = means.iter().sum::<f64>() / k as f64;
    let var =
        means.iter().map(|x| (x - occ) * (x - occ)).sum::<f64>() / (k as f64 * (k as f64 - 1.0));
    (occ as f32, var.sqrt() as f32)
}

/// Ray-traced ground truth of the AO image (see the module documentation), on
/// [`default_threads`] threads.
pub fn ground_truth(req: &TruthRequest<'_>) -> Result<Truth> {
    ground_truth_with_threads(req, default_threads())
}

/// The unshaded estimate: occlusion and its standard error per pixel.
struct Estimate {
    occlusion: Vec<f32>,
    occlusion_error: Vec<f32>,
    rays_per_pixel: u32,
    seconds: f64,
}

fn estimate(req: &TruthRequest<'_>, threads: usize) -> Estimate {
    let start = Instant::now();
    let (w, h) = (req.width as usize, req.height as usize);
    let (k, m) = ray_plan(req.rays_per_pixel);
    let params = *req.params;
    let g = req.gbuffer;
    let un = PixelUnprojector::new(req.camera, req.width, req.height);
    let view = req.camera.view_matrix().as_dmat4();
    let need_bvh = params.radius > 0.0 && g.depth.iter().any(|d| *d > 0.0);
    let bvh = if need_bvh {
        SceneBvh::build(req.mesh, view)
    } else {
        SceneBvh::build(&Mesh::default(), view)
    };
    let scene_scale = req.mesh.bbox_diagonal();

    let mut occ = vec![0.0f32; w * h];
    let mut se = vec![0.0f32; w * h];
    for_rows(threads, w, &mut occ, &mut se, |y, row_occ, row_se| {
        for x in 0..w {
            let i = y * w + x;
            let (d, n) = (g.depth[i], g.normals[i]);
            if !(d.is_finite() && n.is_finite()) {
                row_occ[x] = f32::NAN;
                row_se[x] = f32::NAN;
                continue;
            }
            if d <= 0.0 || params.radius <= 0.0 {
                continue;
            }
            let p = un.position(x as u32, y as u32, d);
            let n = n.try_normalize().unwrap_or_else(|| -p.normalize_or_zero());
            let eps = EPS_SCENE * scene_scale + EPS_DEPTH * d;
            let origin = p + n * eps;
            let (o, e) = occlusion_at(&bvh, origin, n, &params, k, m, pixel_seed(params.seed, i));
            row_occ[x] = o;
            row_se[x] = e;
        }
    });
    Estimate {
        occlusion: occ,
        occlusion_error: se,
        rays_per_pixel: k * m,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// Shades an estimate with the request's intensity into a [`Truth`].
fn shaded(req: &TruthRequest<'_>, e: Estimate, from_cache: bool) -> Truth {
    let p = req.params;
    let g = req.gbuffer;
    let ao: Vec<f32> = e
        .occlusion
        .iter()
        .map(|&o| if o.is_nan() { o } else { p.shade(o) })
        .collect();
    let std_error: Vec<f32> = e
        .occlusion_error
        .iter()
        .map(|&s| p.intensity.abs() * s)
        .collect();
    let (covered, invalid) = counts(&g.depth, &g.normals);
    let (mean, p99, max) = error_stats(&std_error, &g.depth);
    Truth {
        ao,
        std_error,
        occlusion: e.occlusion,
        occlusion_error: e.occlusion_error,
        std_error_mean: mean,
        std_error_p99: p99,
        std_error_max: max,
        rays_per_pixel: e.rays_per_pixel,
        seconds: e.seconds,
        covered_pixels: covered,
        invalid_pixels: invalid,
        from_cache,
        cache_warning: None,
    }
}

/// [`ground_truth`] on `threads` threads (at least 1); the result is the same for any count.
pub fn ground_truth_with_threads(req: &TruthRequest<'_>, threads: usize) -> Result<Truth> {
    check_request(req)?;
    Ok(shaded(req, estimate(req, threads), false))
}

/// [`ground_truth`] through a cache in `cache_dir` (created if missing), keyed by
/// [`cache_key`]. A missing, short, corrupt or mismatching file is ignored and rewritten. The
/// cache holds the unshaded occlusion, so requests that differ only in the intensity (or in
/// parameters the truth does not use) share one file.
pub fn ground_truth_cached(req: &TruthRequest<'_>, cache_dir: &Path) -> Result<Truth> {
    check_request(req)?;
    let key = cache_key(req);
    let path = cache_path(cache_dir, key);
    let (k, m) = ray_plan(req.rays_per_pixel);
    if let Ok(bytes) = std::fs::read(&path) {
        if let Some(c) = cache::decode(&bytes, key, req.width, req.height, k * m) {
            let e = Estimate {
                occlusion: c.occlusion,
                occlusion_error: c.occlusion_error,
                rays_per_pixel: k * m,
                seconds: c.seconds,
            };
            return Ok(shaded(req, e, true));
        }
    }
    let e = estimate(req, default_threads());
    let bytes = cache::encode(
        key,
        req.width,
        req.height,
        e.rays_per_pixel,
        e.seconds,
        &e.occlusion,
        &e.occlusion_error,
    );
    let mut truth = shaded(req, e, false);
    let written = std::fs::create_dir_all(cache_dir)
        .and_then(|_| cache::write_atomic(&path, &bytes))
        .with_context(|| format!("writing the ground-truth cache {}", path.display()));
    if let Err(e) = written {
        truth.cache_warning = Some(format!("{e:#}"));
    }
    Ok(truth)
}

/// A G-buffer ray cast on the CPU: what the geometry pass writes, for tests and cross-checks.
///
/// Primary rays from the eye through pixel centres, closest hit with linear depth in
/// [near, far] (the clip planes), both faces. Depth = −z_view of the hit; normal = the vertex
/// normals interpolated with the hit's barycentrics, times the normal matrix (inverse transpose
/// of the view's 3×3), normalized, (0, 0, 1) if zero, as `geometry.frag` does. A mesh without one
/// normal per position gets the face normal. Background: depth 0, normal 0.
pub fn cpu_gbuffer(mesh: &Mesh, camera: &CameraDesc, width: u32, height: u32) -> GBufferData {
    let (w, h) = (width as usize, height as usize);
    let view = camera.view_matrix();
    let bvh = SceneBvh::build(mesh, view.as_dmat4());
    let normal_matrix = Mat3::from_mat4(view).inverse().transpose();
    let vertex_normals = (mesh.normals.len() == mesh.positions.len()).then(|| {
        mesh.normals
            .iter()
            .map(|n| normal_matrix * *n)
            .collect::<Vec<Vec3>>()
    });
    let un = PixelUnprojector::new(camera, width, height);
    let mut hits: Vec<Option<(f32, Vec3)>> = vec![None; w * h];
    {
        let rows = Mutex::new(hits.chunks_mut(w.max(1)).enumerate());
        let threads = default_threads().min(h.max(1));
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| loop {
                    let next = rows.lock().unwrap().next();
                    let Some((y, row)) = next else { break };
                    for (x, out) in row.iter_mut().enumerate() {
                        *out =
                            cast_primary(&bvh, mesh, vertex_normals.as_deref(), &un, camera, x, y);
                    }
                });
            }
        });
    }
    let mut depth = vec![0.0f32; w * h];
    let mut normals = vec![Vec3::ZERO; w * h];
    for (i, hit) in hits.into_iter().enumerate() {
        if let Some((d, n)) = hit {
            depth[i] = d;
            normals[i] = n;
        }
    }
    GBufferData {
        width,
        height,
        normals,
        depth,
    }
}

fn cast_primary(
    bvh: &SceneBvh,
    mesh: &Mesh,
    vertex_normals: Option<&[Vec3]>,
    un: &PixelUnprojector,
    camera: &CameraDesc,
    x: usize,
    y: usize,
) -> Option<(f32, Vec3)> {
    // Direction with z = −1: t along it is the linear depth.
    let dir = un.position_f64(x as u32, y as u32, 1.0).as_vec3();
    let hit = bvh.closest_hit(Vec3::ZERO, dir, camera.near, camera.far)?;
    let q = dir * hit.t;
    let ti = hit.triangle as usize * 3;
    let idx = [
        mesh.indices[ti] as usize,
        mesh.indices[ti + 1] as usize,
        mesh.indices[ti + 2] as usize,
    ];
    let [a, b, c] = idx.map(|i| bvh.positions[i]);
    let n = match vertex_normals {
        Some(vn) => {
            let (u, v, w) = barycentric(q, a, b, c);
            vn[idx[0]] * u + vn[idx[1]] * v + vn[idx[2]] * w
        }
        None => (b - a).cross(c - a),
    };
    Some((-q.z, n.try_normalize().unwrap_or(Vec3::Z)))
}

/// Barycentric coordinates of `q` (in the triangle's plane) for corners a, b, c, in f64.
fn barycentric(q: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (f32, f32, f32) {
    let (q, a, b, c) = (q.as_dvec3(), a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let (e0, e1, e2) = (b - a, c - a, q - a);
    let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (d20, d21) = (e2.dot(e0), e2.dot(e1));
    let den = d00 * d11 - d01 * d01;
    if den.abs() <= 0.0 {
        return (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
    }
    let v = (d11 * d20 - d01 * d21) / den;
    let w = (d00 * d21 - d01 * d20) / den;
    ((1.0 - v - w) as f32, v as f32, w as f32)
}
