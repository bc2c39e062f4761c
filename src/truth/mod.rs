//! CPU ray-traced ground truth of the AO quantity (docs/DESIGN.md §4), from a G-buffer.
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
//! 3. cosine-weighted directions about n ([`sampling`]: K = 16 replicates, each a digitally
//!    shifted Sobol' (0, 2)-sequence, [`PixelRays`]) are traced against the mesh in view space
//!    (Embree 3, [`embree`]; ray i of every replicate as one 16-ray packet) with closest hit up
//!    to R: a hit at d ≤ R adds W(d), a miss adds 0 ([`hit_weights`] decides what a hit adds to
//!    each reference). Since the directions have density cosθ/π, the mean of W *is* the
//!    estimator of (1/π)∫ W cosθ dω;
//! 4. the pixel gets `shade(occlusion)`; its standard error is intensity × the standard error of
//!    the occlusion estimate, from the spread of the K replicate means (an unbiased estimate of
//!    the estimator's variance, stratification gain included). It is the error of the unclamped
//!    `1 − intensity·occlusion`; clamping can only shrink the error;
//! 5. **adaptive sampling** ([`RayPlan`]): the replicates are extended together, and after at
//!    least [`MIN_RAYS`] rays (more for a small target: see there why) the pixel stops at the
//!    first check where the standard errors of both its full and its on-screen shaded AO
//!    are at most the target (`TruthRequest::target_error`, default [`DEFAULT_TARGET_ERROR`]),
//!    or at the cap (`max_rays`, default [`DEFAULT_MAX_RAYS`]), where it is counted in
//!    [`Truth::pixels_at_cap`]. With target 0 every pixel gets the cap (a fixed ray count).
//!    Stopping on a spread that came out low by chance makes the stated errors of an adaptive
//!    truth somewhat optimistic: on the hall at the defaults two truths with different seeds
//!    differ by an RMS 1.20× what their stated errors predict, while the measured error itself
//!    (RMS 0.0030 a pixel) stays at the target (docs/results.md, the truth).
//!
//! The same rays also give the **on-screen truth** (`ao_onscreen`, `occlusion_onscreen`): a hit
//! within R counts for it only if the hit point projects (with the G-buffer's camera and
//! projection) inside the image rectangle at a linear depth in [near, far] ([`OnScreen`]). It
//! loses exactly the occluders outside the view frustum, the loss no screen-space method can
//! avoid; occluders hidden behind nearer surfaces still count (a depth-buffer method recovers
//! much of them: the back of a thin board lies just behind its front). Before version 5 this
//! was a "screen-visible" truth that also required the hit's own face to be the one the
//! G-buffer shows; that called the back face of a 5 cm pew board hidden although the board is
//! on screen, so a better HBAO scored worse against it (issue 10). Its standard error comes
//! from the same K replicates.
//!
//! Background pixels (depth ≤ 0) are 1 with error 0. Pixels whose depth or normal is not finite
//! have no truth: NaN in `ao` and `std_error`, counted in [`Truth::invalid_pixels`]. Faces are hit
//! from both sides (no culling, as the geometry pass draws).
//!
//! Directions are deterministic: each pixel seeds its own generator from its index and
//! [`AoParams::seed`], and its stopping depends on its own rays only, so the result does not
//! depend on the thread count (Embree's single-threaded BVH build is deterministic too). Rows
//! are spread over `std::thread::available_parallelism()` threads.
//!
//! The mesh must be the one the G-buffer was rendered from (for a tessellated run: the
//! tessellated mesh), in world space; the camera transforms it to view space once.
//!
//! What a comparison with the screen-space methods measures: the truth sees every surface
//! within R, the methods only what the depth buffer holds and only on screen (hence the
//! on-screen truth). Where every occluder is on screen and in view (a floor meeting a wall seen
//! obliquely, `tests/integration/ao/truth.rs`) the two truths are equal. Measured with a one-off
//! classifier of each hit on the built-in hall at 640×360 (camera at eye height among pews and
//! columns): of the mean occlusion 0.137, 0.065 came from hits the camera sees, 0.035 from hits
//! hidden behind nearer surfaces and 0.037 from hits outside the frustum.
//! [`crate::measure::ao`] compares the methods with both truths and with each method's own
//! converged estimate, in units of occlusion.

pub mod bench;
pub mod bvh;
pub mod cache;
pub mod embree;
pub mod reconstruct;
pub mod sampling;

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use glam::{Mat3, Vec3};
use serde::Serialize;

use crate::measure::rng::SplitMix64;
use crate::passes::ao::AoParams;
use crate::passes::geometry::GBufferData;
use crate::scene::{CameraDesc, Mesh};

pub use bvh::{Hit, SceneBvh, Triangles};
pub use cache::{cache_key, cache_path};
pub use embree::EmbreeScene;
pub use reconstruct::{view_position, world_position, PixelUnprojector};

/// Version of the estimator; part of the cache key and file, so a change of the algorithm
/// invalidates old cache files.
/// 3: the screen-visible truth is traced alongside and cached with it.
/// 4: adaptive sampling to a target standard error (Sobol' (0, 2)-sequence replicates), rays
///    per pixel cached; Embree as the tracer.
/// 5: the on-screen truth (hits inside the view frustum) replaces the screen-visible one.
pub const TRUTH_VERSION: u32 = 5;

/// Default target standard error of each pixel's shaded AO (full and on-screen truth).
pub const DEFAULT_TARGET_ERROR: f32 = 0.003;

/// Default cap on rays per pixel: pixels that reach it before their target are counted
/// ([`Truth::pixels_at_cap`]). Measured on the built-in hall at 640×360 (AO defaults: R = 2,
/// intensity 1.5) at the default target: see docs/results.md (the truth).
pub const DEFAULT_MAX_RAYS: u32 = 4096;

/// Independent replicates per pixel (for the standard error).
pub const REPLICATES: u32 = 16;

/// Least rays per pixel before the target may stop it, whatever the target: 16 per replicate.
/// The target can stop a pixel only once its replicates' spread is an estimate worth trusting,
/// and the failure it must guard against is an occluder that no ray has found yet (the spread
/// is then 0). The K replicates are independent and each ray is uniform, so an occluder region
/// of cosine-weighted measure q is missed by all N rays with probability about e^(−Nq); the
/// expected occlusion lost that way, q·e^(−Nq), is at most 1/(e·N). [`RayPlan::new`] raises the
/// minimum so that this is no more than the target (in occlusion units): at the defaults
/// (target 0.003 shaded, intensity 1.5, so 0.002 in occlusion) that needs N ≥ 184, and 256
/// bounds the loss at 0.0014 (0.0022 shaded). 16 replicates give the standard error 15 degrees
/// of freedom (its own relative spread about 18 %).
pub const MIN_RAYS: u32 = 256;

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
    /// Cap on rays per pixel (≥ 2); rounded up to a multiple of the replicate count. With
    /// `target_error` 0 every covered pixel gets exactly this many.
    pub max_rays: u32,
    /// Target standard error of each pixel's shaded AO (≥ 0; 0: no target, `max_rays` rays
    /// everywhere). A pixel stops once both its full and its on-screen truth reach it.
    pub target_error: f32,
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
    /// The on-screen truth (module doc), from the same rays: hits inside the view frustum only.
    /// Shaded, its standard error, unshaded and its standard error, as the four above.
    pub ao_onscreen: Vec<f32>,
    pub std_error_onscreen: Vec<f32>,
    pub occlusion_onscreen: Vec<f32>,
    pub occlusion_onscreen_error: Vec<f32>,
    /// Rays traced per pixel (0 for background and non-finite pixels).
    pub rays: Vec<u32>,
    /// Mean of `ao` / `ao_onscreen` over covered, finite pixels.
    pub ao_mean: f64,
    pub ao_onscreen_mean: f64,
    /// Mean of `std_error_onscreen` over covered, finite pixels.
    pub std_error_onscreen_mean: f64,
    /// Mean, 99th percentile and maximum of `std_error` over covered, finite pixels.
    pub std_error_mean: f64,
    pub std_error_p99: f64,
    pub std_error_max: f64,
    /// The ray plan: target (shaded), least and most rays a pixel gets.
    pub target_error: f32,
    pub min_rays: u32,
    pub max_rays: u32,
    /// Mean, 99th percentile and maximum of `rays` over covered, finite pixels, and their sum.
    pub rays_mean: f64,
    pub rays_p99: f64,
    pub rays_max: u32,
    pub rays_total: u64,
    /// Covered, finite pixels that got `max_rays` rays without reaching the target.
    pub pixels_at_cap: usize,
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
    /// Target standard error of the shaded AO per pixel (0: none, a fixed ray count).
    pub target_error: f32,
    pub min_rays_per_pixel: u32,
    pub max_rays_per_pixel: u32,
    /// Rays per covered pixel actually traced: mean, 99th percentile, maximum.
    pub rays_per_pixel_mean: f64,
    pub rays_per_pixel_p99: f64,
    pub rays_per_pixel_max: u32,
    /// Covered pixels that reached the cap before the target.
    pub pixels_at_cap: usize,
    pub replicates: u32,
    /// Achieved standard error of the shaded AO: mean, 99th percentile, maximum.
    pub std_error_mean: f64,
    pub std_error_p99: f64,
    pub std_error_max: f64,
    pub seconds: f64,
    /// Rays traced per second of `seconds` (BVH build included).
    pub rays_per_second: f64,
    pub covered_pixels: usize,
    pub invalid_pixels: usize,
    pub from_cache: bool,
    pub estimator: &'static str,
    /// Mean shaded AO of the full truth and of the on-screen truth (covered pixels).
    pub ao_mean: f64,
    pub ao_onscreen_mean: f64,
    pub std_error_onscreen_mean: f64,
    pub onscreen_truth: &'static str,
}

impl Truth {
    pub fn summary(&self) -> TruthSummary {
        TruthSummary {
            target_error: self.target_error,
            min_rays_per_pixel: self.min_rays,
            max_rays_per_pixel: self.max_rays,
            rays_per_pixel_mean: self.rays_mean,
            rays_per_pixel_p99: self.rays_p99,
            rays_per_pixel_max: self.rays_max,
            pixels_at_cap: self.pixels_at_cap,
            replicates: REPLICATES.min(self.max_rays),
            std_error_mean: self.std_error_mean,
            std_error_p99: self.std_error_p99,
            std_error_max: self.std_error_max,
            seconds: self.seconds,
            rays_per_second: if self.seconds > 0.0 {
                self.rays_total as f64 / self.seconds
            } else {
                0.0
            },
            covered_pixels: self.covered_pixels,
            invalid_pixels: self.invalid_pixels,
            from_cache: self.from_cache,
            estimator: "cosine-weighted rays, closest hit within R (Embree 3), \
                        mean of W(d)=max(0,1-d²/R²); 16 digitally shifted Sobol' (0,2)-sequence \
                        replicates, extended per pixel until the standard error of the shaded AO \
                        (full and on-screen) is at most the target, between the least and \
                        the most rays",
            ao_mean: self.ao_mean,
            ao_onscreen_mean: self.ao_onscreen_mean,
            std_error_onscreen_mean: self.std_error_onscreen_mean,
            onscreen_truth: "same rays, a hit counts only if it projects inside the image at \
                             linear depth in [near, far] (occluders outside the view frustum are \
                             lost; hidden ones count)",
        }
    }
}

/// How many rays a pixel gets: `replicates` replicates, each extended to the next entry of
/// `checks` (points per replicate, ascending) until the pixel's error is at most
/// `occlusion_target`; the last entry is the cap.
#[derive(Debug, Clone, PartialEq)]
pub struct RayPlan {
    pub replicates: u32,
    pub checks: Vec<u32>,
    /// The target in occlusion units (target / |intensity|; 0: none).
    pub occlusion_target: f32,
}

impl RayPlan {
    /// The plan of a request's cap, target and intensity (module doc, [`MIN_RAYS`]). Checks
    /// follow at steps of an eighth of the next lower power of two (e.g. 16, 18, 20, …, 32,
    /// 36, …, 64, 72, … points per replicate), so a pixel overshoots the rays it needs by at
    /// most 12.5 %; each check costs two means and spreads of 16 numbers.
    pub fn new(max_rays: u32, target_error: f32, intensity: f32) -> RayPlan {
        let k = REPLICATES.min(max_rays.max(2));
        let cap = max_rays.max(2).div_ceil(k);
        if target_error <= 0.0 {
            return RayPlan {
                replicates: k,
                checks: vec![cap],
                occlusion_target: 0.0,
            };
        }
        let occlusion_target = target_error / intensity.abs();
        // Least rays so that an occluder every ray misses costs at most the target.
        let needed = (1.0 / (std::f64::consts::E * occlusion_target as f64)).ceil();
        let least = needed.min(u32::MAX as f64).max(MIN_RAYS as f64) as u32;
        let mut n = least.div_ceil(k).min(cap);
        let mut checks = vec![n];
        while n < cap {
            let step = ((1u32 << (31 - n.leading_zeros())) / 8).max(1);
            n = (n + step).min(cap);
            checks.push(n);
        }
        RayPlan {
            replicates: k,
            checks,
            occlusion_target,
        }
    }

    /// Least and most rays a covered pixel gets.
    pub fn min_rays(&self) -> u32 {
        self.replicates * self.checks[0]
    }
    pub fn max_rays(&self) -> u32 {
        self.replicates * self.checks[self.checks.len() - 1]
    }
}

fn plan_of(req: &TruthRequest<'_>) -> RayPlan {
    RayPlan::new(req.max_rays, req.target_error, req.params.intensity)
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
    if req.max_rays < 2 {
        bail!(
            "ground truth: at most {} rays a pixel: it must be at least 2 (one ray gives no error estimate)",
            req.max_rays
        );
    }
    if !(req.target_error.is_finite() && req.target_error >= 0.0) {
        bail!(
            "ground truth: target standard error {}: it must be a finite number ≥ 0 (0: no target)",
            req.target_error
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

/// Runs `row_fn(y, row)` over all rows of `out` on `threads` threads.
fn for_rows<T, F>(threads: usize, width: usize, out: &mut [T], row_fn: F)
where
    T: Send,
    F: Fn(usize, &mut [T]) + Sync,
{
    if width == 0 {
        return;
    }
    let threads = threads.min(out.len() / width).max(1);
    let rows = Mutex::new(out.chunks_mut(width).enumerate());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let next = rows.lock().unwrap().next();
                let Some((y, row)) = next else { break };
                row_fn(y, row);
            });
        }
    });
}

/// Mean of `v` over covered (depth > 0) pixels where it is finite; 1 with none.
fn covered_mean(v: &[f32], depth: &[f32]) -> f64 {
    let (mut s, mut n) = (0.0f64, 0usize);
    for (x, d) in v.iter().zip(depth) {
        if *d > 0.0 && x.is_finite() {
            s += *x as f64;
            n += 1;
        }
    }
    if n == 0 {
        1.0
    } else {
        s / n as f64
    }
}

/// Whether a view-space point is on screen: it projects inside the image rectangle at a
/// linear depth in [near, far] (module doc).
pub struct OnScreen {
    un: PixelUnprojector,
    near: f32,
    far: f32,
}

impl OnScreen {
    /// For an image of `un.width`×`un.height` rendered with `camera`.
    pub fn new(camera: &CameraDesc, un: PixelUnprojector) -> OnScreen {
        OnScreen {
            un,
            near: camera.near,
            far: camera.far,
        }
    }

    /// Whether the view-space point `q` is inside the view frustum.
    pub fn contains(&self, q: Vec3) -> bool {
        let Some((pix, d)) = self.un.project(q) else {
            return false;
        };
        let (w, h) = (self.un.width as f32, self.un.height as f32);
        // Written as one range test, so a NaN depth or position is not on screen.
        pix.x >= 0.0 && pix.x < w && pix.y >= 0.0 && pix.y < h && d >= self.near && d <= self.far
    }
}

/// Mean, 99th percentile, max of `v` over covered finite pixels (0s with none).
fn stats(v: &[f32], depth: &[f32]) -> (f64, f64, f64) {
    let covered: Vec<f32> = v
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

/// Mean and standard error of the mean of K replicate sums of `n` rays each.
fn mean_and_error(sums: &[f64], n: u32) -> (f32, f32) {
    let k = sums.len() as f64;
    let means = sums.iter().map(|s| s / n as f64);
    let occ = means.clone().sum::<f64>() / k;
    let var = means.map(|x| (x - occ) * (x - occ)).sum::<f64>() / (k * (k - 1.0));
    (occ as f32, var.sqrt() as f32)
}

/// The scene the AO rays are traced in: the mesh's triangles in view space in Embree, and
/// the corners of each mesh triangle (for the hit's plane).
pub struct TracedScene<'a> {
    pub embree: EmbreeScene,
    positions: Vec<Vec3>,
    indices: &'a [u32],
}

impl<'a> TracedScene<'a> {
    /// `mesh` (world space) seen by `camera`.
    pub fn new(mesh: &'a Mesh, camera: &CameraDesc) -> Result<TracedScene<'a>> {
        let tris = Triangles::new(mesh, camera.view_matrix().as_dmat4());
        Ok(TracedScene {
            embree: EmbreeScene::build(&tris)?,
            positions: tris.positions,
            indices: &mesh.indices,
        })
    }
}

/// One covered pixel's rays: the origin, the frame about the normal, and each replicate's
/// digital shift. Ray `i` of replicate `r` is [`PixelRays::direction`]`(r, i)`.
pub struct PixelRays {
    pub origin: Vec3,
    /// The ray-origin offset ε (module doc).
    pub eps: f32,
    normal: Vec3,
    tangent: Vec3,
    bitangent: Vec3,
    shifts: [[u32; 2]; REPLICATES as usize],
}

impl PixelRays {
    /// The rays of pixel `i` at (x, y) of a request's G-buffer: None for background and
    /// non-finite pixels (the caller tells them apart).
    pub fn of_pixel(
        req: &TruthRequest<'_>,
        un: &PixelUnprojector,
        scene_scale: f32,
        x: u32,
        y: u32,
    ) -> Option<PixelRays> {
        let i = (y * req.width + x) as usize;
        let (d, n) = (req.gbuffer.depth[i], req.gbuffer.normals[i]);
        if !(d.is_finite() && n.is_finite() && d > 0.0) {
            return None;
        }
        let p = un.position(x, y, d);
        let n = n.try_normalize().unwrap_or_else(|| -p.normalize_or_zero());
        let eps = EPS_SCENE * scene_scale + EPS_DEPTH * d;
        let (tangent, bitangent) = sampling::orthonormal_basis(n);
        let mut rng = SplitMix64(pixel_seed(req.params.seed, i));
        let shifts = std::array::from_fn(|_| {
            let bits = rng.next_u64();
            [bits as u32, (bits >> 32) as u32]
        });
        Some(PixelRays {
            origin: p + n * eps,
            eps,
            normal: n,
            tangent,
            bitangent,
            shifts,
        })
    }

    /// Direction of ray `i` of replicate `r` (unit, cosine-distributed about the normal).
    #[inline]
    pub fn direction(&self, r: usize, i: u32) -> Vec3 {
        self.direction_of(sampling::Sobol02Point::new(i), r)
    }

    /// Ray `i` of each replicate into `out[r]` (r < `out.len()`): one Sobol' point, shifted
    /// per replicate.
    #[inline]
    pub fn directions(&self, i: u32, out: &mut [Vec3]) {
        let point = sampling::Sobol02Point::new(i);
        for (r, d) in out.iter_mut().enumerate() {
            *d = self.direction_of(point, r);
        }
    }

    #[inline]
    fn direction_of(&self, point: sampling::Sobol02Point, r: usize) -> Vec3 {
        let (u, v) = point.shifted(self.shifts[r]);
        let l = sampling::cosine_hemisphere(u, v);
        self.tangent * l.x + self.bitangent * l.y + self.normal * l.z
    }
}

/// What one hit within R adds to each reference: (full truth, on-screen truth). The one
/// place that decides which references a hit counts for.
#[inline]
fn hit_weights(
    on_screen: &OnScreen,
    params: &AoParams,
    rays: &PixelRays,
    dir: Vec3,
    hit: Hit,
) -> (f64, f64) {
    let w = params.falloff(hit.t) as f64;
    if w <= 0.0 {
        return (0.0, 0.0);
    }
    let seen = on_screen.contains(rays.origin + dir * hit.t);
    (w, if seen { w } else { 0.0 })
}

/// One pixel's estimates.
#[derive(Debug, Clone, Copy, Default)]
struct PixelEstimate {
    occlusion: f32,
    error: f32,
    onscreen: f32,
    onscreen_error: f32,
    rays: u32,
    /// Stopped at the cap with an error still above the target.
    at_cap: bool,
}

impl PixelEstimate {
    const INVALID: PixelEstimate = PixelEstimate {
        occlusion: f32::NAN,
        error: f32::NAN,
        onscreen: f32::NAN,
        onscreen_error: f32::NAN,
        rays: 0,
        at_cap: false,
    };
}

/// Traces a pixel's replicates to each check of `plan` in turn until both references'
/// errors are at most the target.
fn pixel_estimate(
    scene: &TracedScene<'_>,
    on_screen: &OnScreen,
    params: &AoParams,
    plan: &RayPlan,
    rays: &PixelRays,
) -> PixelEstimate {
    let k = plan.replicates as usize;
    let mut full = [0.0f64; REPLICATES as usize];
    let mut onscreen = [0.0f64; REPLICATES as usize];
    let mut done = 0u32;
    let mut out = PixelEstimate::default();
    let mut dirs = [Vec3::ZERO; REPLICATES as usize];
    let mut hits = [None; REPLICATES as usize];
    for &upto in &plan.checks {
        // Ray i of every replicate, one packet.
        for i in done..upto {
            rays.directions(i, &mut dirs[..k]);
            scene
                .embree
                .closest_hits(rays.origin, &dirs[..k], 0.0, params.radius, &mut hits[..k]);
            for r in 0..k {
                if let Some(hit) = hits[r] {
                    let (f, v) = hit_weights(on_screen, params, rays, dirs[r], hit);
                    full[r] += f;
                    onscreen[r] += v;
                }
            }
        }
        done = upto;
        let (occlusion, error) = mean_and_error(&full[..k], done);
        let (on_occ, on_error) = mean_and_error(&onscreen[..k], done);
        out = PixelEstimate {
            occlusion,
            error,
            onscreen: on_occ,
            onscreen_error: on_error,
            rays: done * plan.replicates,
            at_cap: error.max(on_error) > plan.occlusion_target,
        };
        if !out.at_cap {
            break;
        }
    }
    out
}

/// Counters a running truth advances (per image row), for a progress display.
#[derive(Debug, Default)]
pub struct TruthProgress {
    /// Pixels done (covered or not) of width × height.
    pub pixels: AtomicU64,
    /// Rays traced.
    pub rays: AtomicU64,
}

/// Ray-traced ground truth of the AO image (see the module documentation), on
/// [`default_threads`] threads.
pub fn ground_truth(req: &TruthRequest<'_>) -> Result<Truth> {
    ground_truth_with_threads(req, default_threads())
}

/// The unshaded estimate: occlusion and its standard error per pixel, and the rays.
struct Estimate {
    occlusion: Vec<f32>,
    occlusion_error: Vec<f32>,
    occlusion_onscreen: Vec<f32>,
    occlusion_onscreen_error: Vec<f32>,
    rays: Vec<u32>,
    pixels_at_cap: usize,
    seconds: f64,
}

fn estimate(req: &TruthRequest<'_>, threads: usize, progress: &TruthProgress) -> Result<Estimate> {
    let start = Instant::now();
    let (w, h) = (req.width as usize, req.height as usize);
    let plan = plan_of(req);
    let params = *req.params;
    let g = req.gbuffer;
    let un = PixelUnprojector::new(req.camera, req.width, req.height);
    let need_scene = params.radius > 0.0 && g.depth.iter().any(|d| *d > 0.0);
    let empty = Mesh::default();
    let scene = TracedScene::new(if need_scene { req.mesh } else { &empty }, req.camera)?;
    let scene_scale = req.mesh.bbox_diagonal();
    let on_screen = OnScreen::new(req.camera, un);

    let mut est = vec![PixelEstimate::default(); w * h];
    for_rows(threads, w, &mut est, |y, row| {
        let mut row_rays = 0u64;
        for (x, out) in row.iter_mut().enumerate() {
            let i = y * w + x;
            if !(g.depth[i].is_finite() && g.normals[i].is_finite()) {
                *out = PixelEstimate::INVALID;
                continue;
            }
            if params.radius <= 0.0 {
                continue;
            }
            let Some(rays) = PixelRays::of_pixel(req, &un, scene_scale, x as u32, y as u32) else {
                continue;
            };
            *out = pixel_estimate(&scene, &on_screen, &params, &plan, &rays);
            row_rays += out.rays as u64;
        }
        progress.rays.fetch_add(row_rays, Ordering::Relaxed);
        progress.pixels.fetch_add(w as u64, Ordering::Relaxed);
    });
    let column = |f: fn(&PixelEstimate) -> f32| est.iter().map(f).collect::<Vec<f32>>();
    Ok(Estimate {
        occlusion: column(|e| e.occlusion),
        occlusion_error: column(|e| e.error),
        occlusion_onscreen: column(|e| e.onscreen),
        occlusion_onscreen_error: column(|e| e.onscreen_error),
        rays: est.iter().map(|e| e.rays).collect(),
        pixels_at_cap: est.iter().filter(|e| e.at_cap).count(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Shades an estimate with the request's intensity into a [`Truth`].
fn shaded(req: &TruthRequest<'_>, e: Estimate, from_cache: bool) -> Truth {
    let p = req.params;
    let g = req.gbuffer;
    let plan = plan_of(req);
    let shade = |occ: &[f32]| -> Vec<f32> {
        occ.iter()
            .map(|&o| if o.is_nan() { o } else { p.shade(o) })
            .collect()
    };
    let scale = |se: &[f32]| -> Vec<f32> { se.iter().map(|&s| p.intensity.abs() * s).collect() };
    let (ao, ao_onscreen) = (shade(&e.occlusion), shade(&e.occlusion_onscreen));
    let std_error = scale(&e.occlusion_error);
    let std_error_onscreen = scale(&e.occlusion_onscreen_error);
    let (covered, invalid) = counts(&g.depth, &g.normals);
    let (mean, p99, max) = stats(&std_error, &g.depth);
    let (onscreen_mean, _, _) = stats(&std_error_onscreen, &g.depth);
    // Rays of covered finite pixels (non-finite ones have 0 rays and NaN AO: left out).
    let rays_f: Vec<f32> = e
        .rays
        .iter()
        .zip(&ao)
        .map(|(&r, a)| if a.is_finite() { r as f32 } else { f32::NAN })
        .collect();
    let (rays_mean, rays_p99, _) = stats(&rays_f, &g.depth);
    Truth {
        ao_mean: covered_mean(&ao, &g.depth),
        ao_onscreen_mean: covered_mean(&ao_onscreen, &g.depth),
        std_error_onscreen_mean: onscreen_mean,
        ao,
        std_error,
        occlusion: e.occlusion,
        occlusion_error: e.occlusion_error,
        ao_onscreen,
        std_error_onscreen,
        occlusion_onscreen: e.occlusion_onscreen,
        occlusion_onscreen_error: e.occlusion_onscreen_error,
        std_error_mean: mean,
        std_error_p99: p99,
        std_error_max: max,
        target_error: if plan.occlusion_target > 0.0 {
            req.target_error
        } else {
            0.0
        },
        min_rays: plan.min_rays(),
        max_rays: plan.max_rays(),
        rays_mean,
        rays_p99,
        rays_max: e.rays.iter().copied().max().unwrap_or(0),
        rays_total: e.rays.iter().map(|&r| r as u64).sum(),
        rays: e.rays,
        pixels_at_cap: e.pixels_at_cap,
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
    Ok(shaded(
        req,
        estimate(req, threads, &TruthProgress::default())?,
        false,
    ))
}

/// [`ground_truth`] through a cache in `cache_dir` (created if missing), keyed by
/// [`cache_key`]. A missing, short, corrupt or mismatching file is ignored and rewritten. The
/// cache holds the unshaded occlusion, so requests that differ only in the intensity (or in
/// parameters the truth does not use) share one file, as long as the target in occlusion
/// units (target / |intensity|) is the same.
pub fn ground_truth_cached(req: &TruthRequest<'_>, cache_dir: &Path) -> Result<Truth> {
    ground_truth_cached_with_progress(req, cache_dir, &TruthProgress::default())
}

/// [`ground_truth_cached`], advancing `progress` while it traces.
pub fn ground_truth_cached_with_progress(
    req: &TruthRequest<'_>,
    cache_dir: &Path,
    progress: &TruthProgress,
) -> Result<Truth> {
    check_request(req)?;
    let key = cache_key(req);
    let path = cache_path(cache_dir, key);
    let plan = plan_of(req);
    if let Ok(bytes) = std::fs::read(&path) {
        if let Some(c) = cache::decode(&bytes, key, req.width, req.height, &plan) {
            let e = Estimate {
                occlusion: c.occlusion,
                occlusion_error: c.occlusion_error,
                occlusion_onscreen: c.occlusion_onscreen,
                occlusion_onscreen_error: c.occlusion_onscreen_error,
                rays: c.rays,
                pixels_at_cap: c.pixels_at_cap,
                seconds: c.seconds,
            };
            return Ok(shaded(req, e, true));
        }
    }
    let e = estimate(req, default_threads(), progress)?;
    let bytes = cache::encode(
        key,
        req.width,
        req.height,
        &plan,
        e.seconds,
        e.pixels_at_cap,
        [
            &e.occlusion,
            &e.occlusion_error,
            &e.occlusion_onscreen,
            &e.occlusion_onscreen_error,
        ],
        &e.rays,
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
///
/// An error only when Embree cannot build the scene.
pub fn cpu_gbuffer(
    mesh: &Mesh,
    camera: &CameraDesc,
    width: u32,
    height: u32,
) -> Result<GBufferData> {
    let (w, h) = (width as usize, height as usize);
    let view = camera.view_matrix();
    let scene = TracedScene::new(mesh, camera)?;
    let normal_matrix = Mat3::from_mat4(view).inverse().transpose();
    let vertex_normals = (mesh.normals.len() == mesh.positions.len()).then(|| {
        mesh.normals
            .iter()
            .map(|n| normal_matrix * *n)
            .collect::<Vec<Vec3>>()
    });
    let un = PixelUnprojector::new(camera, width, height);
    let mut hits: Vec<Option<(f32, Vec3)>> = vec![None; w * h];
    for_rows(default_threads(), w, &mut hits, |y, row| {
        for (x, out) in row.iter_mut().enumerate() {
            *out = cast_primary(&scene, vertex_normals.as_deref(), &un, camera, x, y);
        }
    });
    let mut depth = vec![0.0f32; w * h];
    let mut normals = vec![Vec3::ZERO; w * h];
    for (i, hit) in hits.into_iter().enumerate() {
        if let Some((d, n)) = hit {
            depth[i] = d;
            normals[i] = n;
        }
    }
    Ok(GBufferData {
        width,
        height,
        normals,
        depth,
    })
}

/// The mesh triangle each pixel centre's primary ray meets first (as [`cpu_gbuffer`] casts
/// them), None for background; rows top-down. It gives each pixel the scene part it shows
/// ([`crate::scene::Region`]).
pub fn primary_triangles(
    mesh: &Mesh,
    camera: &CameraDesc,
    width: u32,
    height: u32,
) -> Result<Vec<Option<u32>>> {
    let w = width as usize;
    let scene = TracedScene::new(mesh, camera)?;
    let un = PixelUnprojector::new(camera, width, height);
    let mut out = vec![None; w * height as usize];
    for_rows(default_threads(), w, &mut out, |y, row| {
        for (x, t) in row.iter_mut().enumerate() {
            let dir = un.position_f64(x as u32, y as u32, 1.0).as_vec3();
            *t = scene
                .embree
                .closest_hit(Vec3::ZERO, dir, camera.near, camera.far)
                .map(|h| h.triangle);
        }
    });
    Ok(out)
}

fn cast_primary(
    scene: &TracedScene<'_>,
    vertex_normals: Option<&[Vec3]>,
    un: &PixelUnprojector,
    camera: &CameraDesc,
    x: usize,
    y: usize,
) -> Option<(f32, Vec3)> {
    // Direction with z = −1: t along it is the linear depth.
    let dir = un.position_f64(x as u32, y as u32, 1.0).as_vec3();
    let hit = scene
        .embree
        .closest_hit(Vec3::ZERO, dir, camera.near, camera.far)?;
    let q = dir * hit.t;
    let ti = hit.triangle as usize * 3;
    let idx = [
        scene.indices[ti] as usize,
        scene.indices[ti + 1] as usize,
        scene.indices[ti + 2] as usize,
    ];
    let [a, b, c] = idx.map(|i| scene.positions[i]);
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
