//! `portloss bench truth`: the truth's AO rays traced side by side through the tracers, on
//! the same rays, interleaved round by round.
//!
//! The rays are the truth's own ([`PixelRays`]): for every covered pixel of a CPU G-buffer, the
//! first `rays_per_pixel / 16` rays of each of the 16 replicates, each a closest-hit query up
//! to R. Every round times, on all threads and in this order:
//! - **obvhs**: the obvhs 0.4 CWBVH ([`SceneBvh`], the truth's tracer before Embree);
//! - **embree1**: Embree 3's `rtcIntersect1` ray by ray ([`EmbreeScene::closest_hit`]);
//! - **embree16**: Embree 3's `rtcIntersect16`, the 16 rays of one origin (ray i of every
//!   replicate) as a packet ([`EmbreeScene::closest_hits`], the truth's tracer);
//! - **truth**: the whole estimator at the same fixed ray count ([`ground_truth_with_threads`]
//!   with no target: direction sampling, tracing, the per-hit visibility classification, the
//!   replicate statistics and the BVH build), the figure the truth's speed is judged by.
//!
//! Rounds interleave so that load on a shared machine lands on every row alike; a row's figure
//! is the median over rounds. The first round also checks that obvhs and Embree did the same
//! work (the rays one hits and the other misses, the hit distances that differ and the largest
//! difference where both hit), that Embree's packets give exactly its single rays' hits, and
//! that a second Embree build of the same triangles does too (the build is deterministic).

use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Result};
use glam::Vec3;
use serde::Serialize;

use super::{
    ground_truth_with_threads, EmbreeScene, Hit, PixelRays, SceneBvh, Triangles, TruthRequest,
    REPLICATES,
};
use crate::passes::ao::AoParams;
use crate::passes::geometry::GBufferData;
use crate::scene::{CameraDesc, Mesh};

/// What to measure.
#[derive(Debug, Clone, Copy)]
pub struct TruthBenchConfig {
    /// Rays per covered pixel (a multiple of 16).
    pub rays_per_pixel: u32,
    pub rounds: usize,
    pub threads: usize,
}

/// One tracer's timings.
#[derive(Debug, Clone, Serialize)]
pub struct TracerRow {
    pub tracer: &'static str,
    pub what: &'static str,
    /// Median over rounds.
    pub seconds: f64,
    pub rays_per_second: f64,
    /// Every round's seconds, in order.
    pub rounds: Vec<f64>,
}

/// Whether two tracers found the same hits for the same rays.
#[derive(Debug, Clone, Serialize)]
pub struct HitAgreement {
    pub rays: u64,
    pub hits_obvhs: u64,
    pub hits_embree: u64,
    /// Rays one tracer hit within R and the other did not.
    pub hit_miss_differences: u64,
    /// Largest |t_obvhs − t_embree| over rays both hit, absolute and relative to R.
    pub max_distance_difference: f64,
    pub max_distance_difference_over_r: f64,
    /// Rays both hit whose distances differ by more than [`DISTANCE_TOLERANCE`]·R.
    pub distance_differences: u64,
    /// Rays both hit, on different triangles (a tie at a shared edge is one).
    pub triangle_differences: u64,
}

/// Relative tolerance (of R) of the hit-distance comparison: ~100 f32 ulps at R, and far
/// above the two triangle tests' rounding.
pub const DISTANCE_TOLERANCE: f64 = 1e-5;

#[derive(Debug, Clone, Serialize)]
pub struct TruthBenchReport {
    pub triangles: usize,
    pub size: [u32; 2],
    pub covered_pixels: usize,
    pub rays_per_pixel: u32,
    pub rays: u64,
    pub radius: f32,
    pub threads: usize,
    pub rounds: usize,
    pub rows: Vec<TracerRow>,
    /// Whether Embree traces 16-ray packets natively on this CPU.
    pub native_packets: bool,
    /// Embree's best rays/s (single rays or packets) over the truth's and over obvhs's.
    pub embree_over_truth: f64,
    pub embree_over_obvhs: f64,
    pub agreement: HitAgreement,
}

/// The AO rays: per covered pixel its origin and `per_pixel` directions, in the truth's
/// order (ray i of every replicate, then ray i + 1: [`REPLICATES`] rays of one origin in a row,
/// the packets the truth traces).
struct Rays {
    origins: Vec<Vec3>,
    dirs: Vec<Vec3>,
    per_pixel: usize,
}

fn collect_rays(req: &TruthRequest<'_>, per_replicate: u32) -> Rays {
    let un = super::PixelUnprojector::new(req.camera, req.width, req.height);
    let scale = req.mesh.bbox_diagonal();
    let mut origins = Vec::new();
    let mut dirs = Vec::new();
    for y in 0..req.height {
        for x in 0..req.width {
            let Some(p) = PixelRays::of_pixel(req, &un, scale, x, y) else {
                continue;
            };
            origins.push(p.origin);
            for i in 0..per_replicate {
                for r in 0..REPLICATES as usize {
                    dirs.push(p.direction(r, i));
                }
            }
        }
    }
    Rays {
        origins,
        dirs,
        per_pixel: (per_replicate * REPLICATES) as usize,
    }
}

/// Traces every ray with `trace` on `threads` threads, [`REPLICATES`] rays of one origin per
/// call (`trace(origin, dirs, hits)`); the hits and the seconds it took.
fn trace_all<F>(rays: &Rays, threads: usize, trace: F) -> (Vec<Option<Hit>>, f64)
where
    F: Fn(Vec3, &[Vec3], &mut [Option<Hit>]) + Sync,
{
    /// Pixels per unit of work.
    const CHUNK: usize = 64;
    let per = rays.per_pixel;
    let mut out = vec![None; rays.dirs.len()];
    let start = Instant::now();
    {
        let work = Mutex::new(
            rays.origins
                .chunks(CHUNK)
                .zip(rays.dirs.chunks(CHUNK * per))
                .zip(out.chunks_mut(CHUNK * per)),
        );
        std::thread::scope(|s| {
            for _ in 0..threads.max(1) {
                s.spawn(|| loop {
                    let next = work.lock().unwrap().next();
                    let Some(((os, ds), hs)) = next else { break };
                    for ((&o, d), h) in os.iter().zip(ds.chunks(per)).zip(hs.chunks_mut(per)) {
                        let packets = REPLICATES as usize;
                        for (dp, hp) in d.chunks(packets).zip(h.chunks_mut(packets)) {
                            trace(o, dp, hp);
                        }
                    }
                });
            }
        });
    }
    (out, start.elapsed().as_secs_f64())
}

/// A single-ray tracer as a packet one.
fn one_by_one<T>(trace: T) -> impl Fn(Vec3, &[Vec3], &mut [Option<Hit>]) + Sync
where
    T: Fn(Vec3, Vec3) -> Option<Hit> + Sync,
{
    move |o, ds, hs| {
        for (d, h) in ds.iter().zip(hs) {
            *h = trace(o, *d);
        }
    }
}

fn agreement(a: &[Option<Hit>], b: &[Option<Hit>], radius: f32) -> HitAgreement {
    let mut g = HitAgreement {
        rays: a.len() as u64,
        hits_obvhs: 0,
        hits_embree: 0,
        hit_miss_differences: 0,
        max_distance_difference: 0.0,
        max_distance_difference_over_r: 0.0,
        distance_differences: 0,
        triangle_differences: 0,
    };
    for (x, y) in a.iter().zip(b) {
        g.hits_obvhs += x.is_some() as u64;
        g.hits_embree += y.is_some() as u64;
        match (x, y) {
            (Some(x), Some(y)) => {
                let dt = (x.t - y.t).abs() as f64;
                g.max_distance_difference = g.max_distance_difference.max(dt);
                g.distance_differences += (dt > DISTANCE_TOLERANCE * radius as f64) as u64;
                g.triangle_differences += (x.triangle != y.triangle) as u64;
            }
            (None, None) => {}
            _ => g.hit_miss_differences += 1,
        }
    }
    g.max_distance_difference_over_r = g.max_distance_difference / radius as f64;
    g
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

/// Measures the tracers on the AO rays of `mesh` (world space) seen by `camera` at
/// `width`×`height` with `params` (module doc).
pub fn bench_truth(
    mesh: &Mesh,
    camera: &CameraDesc,
    (width, height): (u32, u32),
    params: &AoParams,
    cfg: &TruthBenchConfig,
) -> Result<TruthBenchReport> {
    if cfg.rounds == 0 || cfg.rays_per_pixel == 0 || !cfg.rays_per_pixel.is_multiple_of(REPLICATES)
    {
        bail!(
            "bench truth: --rounds must be at least 1 and --rays a positive multiple of {REPLICATES} (got {} and {})",
            cfg.rounds,
            cfg.rays_per_pixel
        );
    }
    if !(params.radius > 0.0 && params.radius.is_finite()) {
        bail!(
            "bench truth: the AO radius {} must be positive",
            params.radius
        );
    }
    let gbuffer: GBufferData = super::cpu_gbuffer(mesh, camera, width, height)?;
    let req = TruthRequest {
        mesh,
        camera,
        width,
        height,
        gbuffer: &gbuffer,
        params,
        max_rays: cfg.rays_per_pixel,
        target_error: 0.0,
    };
    let rays = collect_rays(&req, cfg.rays_per_pixel / REPLICATES);
    let view = camera.view_matrix().as_dmat4();
    let tris = Triangles::new(mesh, view);
    let embree = EmbreeScene::build(&tris)?;
    let obvhs = SceneBvh::build(mesh, view);
    let r = params.radius;
    let mut times = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    let mut agreed = None;
    let mut truth_rays = 0u64;
    for round in 0..cfg.rounds {
        let (hits_obvhs, t) = trace_all(
            &rays,
            cfg.threads,
            one_by_one(|o, d| obvhs.closest_hit(o, d, 0.0, r)),
        );
        times[0].push(t);
        let (hits_embree, t) = trace_all(
            &rays,
            cfg.threads,
            one_by_one(|o, d| embree.closest_hit(o, d, 0.0, r)),
        );
        times[1].push(t);
        let (hits_packets, t) = trace_all(&rays, cfg.threads, |o, ds, hs| {
            embree.closest_hits(o, ds, 0.0, r, hs)
        });
        times[2].push(t);
        if round == 0 {
            agreed = Some(agreement(&hits_obvhs, &hits_embree, r));
            if hits_packets != hits_embree {
                bail!("bench truth: Embree's packets and single rays found different hits");
            }
            // A second build of the same triangles must give the same hits (determinism).
            let again = EmbreeScene::build(&tris)?;
            let (hits_again, _) = trace_all(
                &rays,
                cfg.threads,
                one_by_one(|o, d| again.closest_hit(o, d, 0.0, r)),
            );
            if hits_again != hits_embree {
                let n = hits_again
                    .iter()
                    .zip(&hits_embree)
                    .filter(|(a, b)| a != b)
                    .count();
                bail!(
                    "bench truth: a second Embree build of the same triangles found {n} other hits"
                );
            }
        }
        drop((hits_obvhs, hits_embree, hits_packets));
        let truth = ground_truth_with_threads(&req, cfg.threads)?;
        times[3].push(truth.seconds);
        truth_rays = truth.rays_total;
    }
    let n = rays.dirs.len() as u64;
    if truth_rays != n {
        bail!("bench truth: the truth traced {truth_rays} rays, the tracers {n}");
    }
    let row = |tracer, what, t: &Vec<f64>| TracerRow {
        tracer,
        what,
        seconds: median(t),
        rays_per_second: n as f64 / median(t),
        rounds: t.clone(),
    };
    let rows = vec![
        row("obvhs", "obvhs 0.4 CWBVH closest hit (the tracer before)", &times[0]),
        row("embree1", "Embree 3 rtcIntersect1, high-quality BVH built on one thread", &times[1]),
        row(
            "embree16",
            "Embree 3 rtcIntersect16, 16 rays of one origin a packet (the truth's tracer)",
            &times[2],
        ),
        row(
            "truth",
            "the whole estimator, same rays: sampling, Embree packets, visibility, statistics, BVH build",
            &times[3],
        ),
    ];
    let best = rows[1].rays_per_second.max(rows[2].rays_per_second);
    Ok(TruthBenchReport {
        triangles: tris.corners.len(),
        size: [width, height],
        covered_pixels: rays.origins.len(),
        rays_per_pixel: cfg.rays_per_pixel,
        rays: n,
        radius: r,
        threads: cfg.threads,
        rounds: cfg.rounds,
        native_packets: embree.native_packets(),
        embree_over_truth: best / rows[3].rays_per_second,
        embree_over_obvhs: best / rows[0].rays_per_second,
        rows,
        agreement: agreed.expect("at least one round"),
    })
}

/// The report as a table.
pub fn format_report(r: &TruthBenchReport) -> String {
    let mut s = format!(
        "AO rays at {}x{}: {} covered pixels × {} rays = {} rays (R = {}), {} triangles, {} threads, medians of {} rounds\n",
        r.size[0], r.size[1], r.covered_pixels, r.rays_per_pixel, r.rays, r.radius, r.triangles, r.threads, r.rounds
    );
    s.push_str(&format!(
        "{:<8} {:>9} {:>10}  {}\n",
        "tracer", "seconds", "Mrays/s", "what"
    ));
    for row in &r.rows {
        s.push_str(&format!(
            "{:<8} {:>9.3} {:>10.2}  {}\n",
            row.tracer,
            row.seconds,
            row.rays_per_second / 1e6,
            row.what
        ));
    }
    let a = &r.agreement;
    s.push_str(&format!(
        "best Embree / truth {:.2}, best Embree / obvhs {:.2} (native 16-ray packets: {})\nhits: obvhs {}, embree {} of {} rays; hit/miss differences {}; \
         where both hit: |Δt| > {:.0e} R {}, max |Δt| {:.3e} ({:.3e} R), other triangle {}\n",
        r.embree_over_truth,
        r.embree_over_obvhs,
        r.native_packets,
        a.hits_obvhs,
        a.hits_embree,
        a.rays,
        a.hit_miss_differences,
        DISTANCE_TOLERANCE,
        a.distance_differences,
        a.max_distance_difference,
        a.max_distance_difference_over_r,
        a.triangle_differences
    ));
    s
}
