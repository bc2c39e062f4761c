//! How much of the thesis' GL-vs-WebGL difference each of its faults accounts for: every scene
//! rendered under gl4 and webgl1 (tier `min`, the only one where the packed-depth fault can act:
//! its depth is packed into RGBA8) with no fault, with each fault alone and with all of them.
//! Per AO method the difference is the FLIP mean of webgl1's final image against gl4's (what the
//! thesis' survey compared by eye), and the time ratio webgl1 / gl4 of the frame (geometry and
//! the method's AO passes). A fault's share is its own change of the difference over the change
//! all faults make together (shares need not sum to 100 %: faults interact).

use super::faults::{ThesisFault, ThesisFaults};
use super::grid::GridScene;
use crate::measure::metrics;
use crate::measure::timing::{frame_median, OutsideFrame};
use crate::output::StagedDir;
use crate::profile::{ProfileChoice, ProfileKind};
use crate::rig::frames::FrameOptions;
use crate::rig::run::{self, RunOptions, RunSummary};
use crate::rig::Progress;
use crate::scene::{AoMethod, Size};
use anyhow::{Context, Result};
use serde::Serialize;

/// One scene under one fault set (none, one fault, or all).
#[derive(Debug, Clone, Serialize)]
pub struct FaultRun {
    pub scene: String,
    /// "none", a fault's name, or "all".
    pub faults: String,
    /// Per method: webgl1's final image against gl4's, FLIP mean.
    pub flip_vs_gl4: Vec<(AoMethod, f64)>,
    /// Per method: webgl1's frame time over gl4's.
    pub time_ratio: Vec<(AoMethod, f64)>,
    /// webgl1's CPU tessellation (ms), tessellated scenes.
    pub cpu_tessellation_ms: Option<f64>,
}

/// A fault's effect on one scene and method, against the run with no fault.
#[derive(Debug, Clone, Serialize)]
pub struct FaultEffect {
    pub scene: String,
    pub method: AoMethod,
    pub fault: String,
    /// Change of the FLIP difference against the run with no fault.
    pub flip_change: f64,
    /// That change as a share of the change all faults together make (None where they make
    /// none).
    pub share_of_all: Option<f64>,
    /// webgl1 / gl4 frame-time ratio with the fault, and with none.
    pub time_ratio: f64,
    pub time_ratio_clean: f64,
}

/// Everything the section shows.
#[derive(Debug, Clone, Serialize)]
pub struct Attribution {
    pub size: [u32; 2],
    pub tier: &'static str,
    pub runs: Vec<FaultRun>,
    pub effects: Vec<FaultEffect>,
}

/// The fault sets run: none, each fault, all.
fn fault_sets() -> Vec<(String, ThesisFaults)> {
    let mut sets = vec![("none".to_string(), ThesisFaults::NONE)];
    sets.extend(
        ThesisFault::ALL
            .into_iter()
            .map(|f| (f.name().to_string(), ThesisFaults::one(f))),
    );
    sets.push(("all".to_string(), ThesisFaults::all()));
    sets
}

/// Run every scene under every fault set at `size` (no truth: the section compares the profiles)
/// into `staged`'s `faults/` folder, which is removed once read (the runs' records stay in
/// thesis.json).
pub fn attribute(
    scenes: &[GridScene],
    size: Size,
    frames: FrameOptions,
    progress: Progress,
    staged: &StagedDir,
) -> Result<Attribution> {
    let tier = crate::profile::Tier::min();
    let mut runs = Vec::new();
    for s in scenes {
        for (name, faults) in fault_sets() {
            progress.say(format!("thesis faults: {} with {name}", s.name));
            let rel = format!("faults/{}-{name}", s.name);
            let mut args = RunOptions {
                scene: Some(s.scene.clone()),
                profile: ProfileChoice::Both,
                tier: tier.clone(),
                size: Some(size),
                out: staged.path(&rel)?,
                frames,
                quiet: !progress.on,
                thesis_faults: vec![faults],
                ..RunOptions::default()
            };
            args.truth.no_truth = true;
            let summary = run::run(&args).with_context(|| format!("thesis faults, {rel}"))?;
            runs.push(fault_run(&s.name, &name, &summary)?);
            std::fs::remove_dir_all(staged.path(&rel)?)
                .with_context(|| format!("cannot remove the fault run {rel}"))?;
        }
    }
    let _ = std::fs::remove_dir(staged.path("faults")?);
    Ok(Attribution {
        size: [size.width, size.height],
        tier: "min",
        effects: effects(&runs),
        runs,
    })
}

fn fault_run(scene: &str, faults: &str, summary: &RunSummary) -> Result<FaultRun> {
    let find = |k: ProfileKind| {
        summary
            .profiles
            .iter()
            .find(|p| p.under.profile() == k)
            .with_context(|| format!("the fault run has no {k} profile"))
    };
    let (gl4, webgl1) = (find(crate::profile::REFERENCE)?, find(ProfileKind::Webgl1)?);
    let mut flip_vs_gl4 = Vec::new();
    let mut time_ratio = Vec::new();
    for (a, b) in gl4.ao.iter().zip(&webgl1.ao) {
        flip_vs_gl4.push((
            a.method,
            metrics::compare(&a.final_image, &b.final_image)?.flip_mean,
        ));
        let frame = |p: &crate::rig::render::ProfileRun, m: &crate::rig::render::AoMethodRun| {
            frame_median(p.times.iter().chain(m.times.iter()))
        };
        time_ratio.push((a.method, frame(webgl1, b) / frame(gl4, a)));
    }
    Ok(FaultRun {
        scene: scene.to_string(),
        faults: faults.to_string(),
        flip_vs_gl4,
        time_ratio,
        cpu_tessellation_ms: webgl1
            .outside_frame
            .iter()
            .find(|t| t.pass == OutsideFrame::CpuTessellation)
            .map(|t| t.median_ms),
    })
}

/// Each fault's change against the clean run of its scene, per method.
fn effects(runs: &[FaultRun]) -> Vec<FaultEffect> {
    let mut out = Vec::new();
    let of =
        |scene: &str, faults: &str| runs.iter().find(|r| r.scene == scene && r.faults == faults);
    let value = |v: &[(AoMethod, f64)], m: AoMethod| v.iter().find(|x| x.0 == m).map(|x| x.1);
    for clean in runs.iter().filter(|r| r.faults == "none") {
        let Some(all) = of(&clean.scene, "all") else {
            continue;
        };
        for r in runs
            .iter()
            .filter(|r| r.scene == clean.scene && r.faults != "none")
        {
            for &(method, flip) in &r.flip_vs_gl4 {
                let (Some(base), Some(all_flip)) = (
                    value(&clean.flip_vs_gl4, method),
                    value(&all.flip_vs_gl4, method),
                ) else {
                    continue;
                };
                let change = flip - base;
                let all_change = all_flip - base;
                out.push(FaultEffect {
                    scene: clean.scene.clone(),
                    method,
                    fault: r.faults.clone(),
                    flip_change: change,
                    share_of_all: (all_change.abs() > 1e-9).then(|| change / all_change),
                    time_ratio: value(&r.time_ratio, method).unwrap_or(f64::NAN),
                    time_ratio_clean: value(&clean.time_ratio, method).unwrap_or(f64::NAN),
                });
            }
        }
    }
    out
}
