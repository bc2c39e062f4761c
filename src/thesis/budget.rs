//! How many copies of an object fit a frame budget: the thesis' Tables 4 and 6 ("WebGL
//! Additional Evaluation"). Its browsers capped the frame rate at 60 FPS, so it counted the
//! objects a fixed space in front of the camera held while the rate stayed within a band (54–60,
//! 45–50, 30–34 FPS). portloss has no cap to dodge; it asks the same question as a ratio: copies
//! added until the frame time passes `ratio` × one copy's frame time, the ratios being the
//! bands' midpoints as fractions of 60 FPS (60/57, 60/47.5, 60/32).
//!
//! The search: the frame (geometry pass with N copies, then one AO method's passes) timed at
//! N = 1, 2, 4, … until every method's frame passes the largest ratio (or N reaches the cap);
//! a crossing is interpolated linearly between the two doubling counts that bracket it (the
//! frame time grows about linearly with N between them). All three methods are timed on the
//! same G-buffer at each N.

use crate::measure::timing::{frame_median, PassTimer};
use crate::passes::ao::{AoParams, AoPipeline};
use crate::passes::geometry::GeometryPass;
use crate::passes::PassId;
use crate::rig::frames::FrameOptions;
use crate::rig::scene::{SceneGeometry, SceneSetup};
use crate::rig::{Progress, Rig};
use crate::scene::AoMethod;
use anyhow::Result;
use glam::Vec3;
use serde::Serialize;

/// The thesis' FPS bands (Tables 4 and 6) and the frame-time ratio each stands for here.
pub const BANDS: [(&str, f64); 3] = [
    ("54-60 FPS", 60.0 / 57.0),
    ("45-50 FPS", 60.0 / 47.5),
    ("30-34 FPS", 60.0 / 32.0),
];

/// Most copies a search tries.
pub const MAX_COPIES: usize = 1 << 14;

/// One measured point: N copies, each method's median frame time.
#[derive(Debug, Clone, Serialize)]
pub struct BudgetPoint {
    pub copies: usize,
    /// Per method, in the order of [`Budget::methods`]: geometry + the method's AO passes, ms.
    pub frame_ms: Vec<f64>,
}

/// One profile's search on one scene.
#[derive(Debug, Clone, Serialize)]
pub struct Budget {
    pub scene: String,
    /// "gl4" or "webgl1 (desktop)".
    pub profile: String,
    pub methods: Vec<AoMethod>,
    pub points: Vec<BudgetPoint>,
    /// Per method, per band of [`BANDS`]: the copies at the crossing (None: not reached by
    /// [`MAX_COPIES`]).
    pub copies: Vec<Vec<Option<f64>>>,
}

/// The copies' offsets: copy 0 where the object is, the others spread uniformly (fixed seed)
/// over a box three times the object's extent, centred on it: a fixed space before the camera.
pub fn offsets(setup: &SceneSetup, n: usize) -> Vec<Vec3> {
    let (lo, hi) = setup.mesh().bounds();
    let extent = (hi - lo) * 3.0;
    let mut rng = crate::measure::rng::SplitMix64(0x00b1_ec75);
    let mut out = Vec::with_capacity(n);
    out.push(Vec3::ZERO);
    while out.len() < n {
        let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - Vec3::splat(0.5);
        out.push(u * extent);
    }
    out
}

/// The first crossing of `limit` by the points' `method`-th frame time, interpolated linearly
/// between the last point at or under it and the first over it.
pub fn crossing(points: &[BudgetPoint], method: usize, limit: f64) -> Option<f64> {
    points.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        let (ta, tb) = (a.frame_ms[method], b.frame_ms[method]);
        (ta <= limit && tb > limit)
            .then(|| a.copies as f64 + (limit - ta) / (tb - ta) * (b.copies - a.copies) as f64)
    })
}

/// Search the copies `rig` renders of `setup` within each band, for every method.
pub fn search(
    rig: &mut Rig,
    setup: &SceneSetup,
    methods: &[AoMethod],
    params: &AoParams,
    frames: FrameOptions,
    progress: Progress,
) -> Result<Budget> {
    rig.make_current()?;
    let scene = SceneGeometry::upload(rig, setup, 1)?;
    let (w, h) = setup.size();
    let frame = setup.frame();
    let label = format!("{}: budget of `{}`", rig.label(), setup.scene.name);
    let profile = rig.label();
    let gpu = rig.gpu();
    let geometry = GeometryPass::new(gpu, w, h)?;
    let pipelines = methods
        .iter()
        .map(|&m| AoPipeline::new(gpu, m, params, w, h, &geometry))
        .collect::<Result<Vec<_>>>()?;
    let mut points: Vec<BudgetPoint> = Vec::new();
    let mut n = 1;
    let searched = loop {
        let copies = offsets(setup, n);
        let mut geometry_timer = PassTimer::new();
        let mut ao_timers: Vec<PassTimer> = pipelines.iter().map(|_| PassTimer::new()).collect();
        frames.run(|f| {
            geometry_timer.recording = f.measured;
            geometry_timer.time(gpu, PassId::Geometry, |g| {
                scene.draw_copies(g, &geometry, &frame, &copies)
            })?;
            for (p, t) in pipelines.iter().zip(ao_timers.iter_mut()) {
                t.recording = f.measured;
                p.draw(gpu, &geometry, &frame, t)?;
            }
            Ok(())
        })?;
        let geometry_times = geometry_timer.summary();
        let frame_ms: Vec<f64> = ao_timers
            .iter()
            .map(|t| frame_median(geometry_times.iter().chain(t.summary().iter())))
            .collect();
        progress.say(format!(
            "{label}: {n} copies: {}",
            methods
                .iter()
                .zip(&frame_ms)
                .map(|(m, t)| format!("{m} {t:.1} ms"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        points.push(BudgetPoint {
            copies: n,
            frame_ms,
        });
        let base = &points[0].frame_ms;
        let last = &points[points.len() - 1].frame_ms;
        let top = BANDS[BANDS.len() - 1].1;
        let done = last.iter().zip(base).all(|(t, b)| *t > top * b);
        if done || n >= MAX_COPIES {
            break points;
        }
        n *= 2;
    };
    for p in pipelines {
        p.delete(gpu);
    }
    geometry.delete(gpu);
    scene.delete(gpu);
    let copies = (0..methods.len())
        .map(|m| {
            BANDS
                .iter()
                .map(|&(_, ratio)| crossing(&searched, m, ratio * searched[0].frame_ms[m]))
                .collect()
        })
        .collect();
    Ok(Budget {
        scene: setup.scene.name.clone(),
        profile,
        methods: methods.to_vec(),
        points: searched,
        copies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(copies: usize, ms: f64) -> BudgetPoint {
        BudgetPoint {
            copies,
            frame_ms: vec![ms],
        }
    }

    #[test]
    fn a_crossing_is_interpolated_between_the_counts_that_bracket_it() {
        let points = [
            point(1, 10.0),
            point(2, 10.2),
            point(4, 11.0),
            point(8, 13.0),
        ];
        // 12 ms lies half way from 4 copies (11 ms) to 8 (13 ms).
        assert_eq!(crossing(&points, 0, 12.0), Some(6.0));
        assert_eq!(crossing(&points, 0, 20.0), None);
        // The first crossing counts, even if a noisy later point dips under the limit again.
        let noisy = [
            point(1, 10.0),
            point(2, 12.0),
            point(4, 10.5),
            point(8, 14.0),
        ];
        assert_eq!(crossing(&noisy, 0, 11.0), Some(1.5));
    }

    #[test]
    fn the_bands_are_the_thesis_bands_midpoints_as_ratios_of_60_fps() {
        let ratios: Vec<f64> = BANDS.iter().map(|b| b.1).collect();
        assert!((ratios[0] - 1.0526).abs() < 1e-3);
        assert!((ratios[1] - 1.2632).abs() < 1e-3);
        assert!((ratios[2] - 1.875).abs() < 1e-3);
    }
}
