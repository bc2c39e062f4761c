//! How much of the thesis' GL-vs-WebGL difference each of its faults accounts for: every scene
//! rendered under gl4 and webgl1 (tier `min`, the only one where the packed-depth fault can act:
//! its depth is packed into RGBA8) with no fault, with each fault alone and with all of them.
//! Per AO method the difference is the FLIP mean of webgl1's final image against gl4's (what the
//! thesis' survey compared by eye), and the time ratio webgl1 / gl4 of the frame (geometry and
//! the method's AO passes). A fault's share is its own change of the difference over the change
//! all faults make together (shares need not sum to 100 %: faults interact).
//!
//! A fault acts on one profile only ([`ThesisFault::profile`]), so each rig renders a scene once
//! per set of the faults that act on it: gl4 twice (none, doubled passes), webgl1 ten times (it
//! is the same with none and with doubled passes alone). Two rigs serve every scene, and nothing
//! is written: the section needs the figures, not run folders.

use super::faults::{ThesisFault, ThesisFaults};
use super::grid::GridScene;
use crate::measure::image_diff::Image;
use crate::measure::metrics;
use crate::measure::timing::{frame_median, OutsideFrame};
use crate::profile::ProfileKind;
use crate::rig::frames::FrameOptions;
use crate::rig::render::{self, AoMethodRun, ProfileRun, RenderOptions};
use crate::rig::run::{self, RigRenders, RunOptions};
use crate::rig::{Progress, Rig, Under};
use crate::scene::{AoMethod, Size};
use anyhow::{Context, Result};
use serde::Serialize;
use std::rc::Rc;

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
    /// What each rig rendered over all scenes and fault sets, as the rigs counted it.
    pub renders: Vec<RigRenders>,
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

/// One rig's renderings of one scene, by the faults that acted on them.
struct Rendered {
    rig: Rig,
    of_scene: Vec<(ThesisFaults, Rc<ProfileRun>)>,
}

impl Rendered {
    /// The scene under `faults` as this rig's profile sees them: rendered the first time that
    /// set acts on it, else the rendering already made.
    fn under(
        &mut self,
        faults: ThesisFaults,
        setup: &crate::rig::scene::SceneSetup,
        opts: &RenderOptions<'_>,
    ) -> Result<Rc<ProfileRun>> {
        let acting = faults.on(self.rig.profile());
        if let Some((_, done)) = self.of_scene.iter().find(|(f, _)| *f == acting) {
            return Ok(Rc::clone(done));
        }
        self.rig.gpu().set_thesis_faults(acting);
        let done = Rc::new(render::render_profile(&mut self.rig, setup, opts)?);
        self.of_scene.push((acting, Rc::clone(&done)));
        Ok(done)
    }
}

/// Run every scene under every fault set at `size` (no truth: the section compares the
/// profiles) on one gl4 and one webgl1 rig.
pub fn attribute(
    scenes: &[GridScene],
    size: Size,
    frames: FrameOptions,
    progress: Progress,
) -> Result<Attribution> {
    let tier = crate::profile::Tier::min();
    let mut rigs: Vec<Rendered> = Rig::open_all([Under::Gl4, Under::Webgl1(tier.clone())])?
        .into_iter()
        .map(|rig| Rendered {
            rig,
            of_scene: Vec::new(),
        })
        .collect();
    let mut runs = Vec::new();
    for s in scenes {
        let args = RunOptions {
            scene: Some(s.scene.clone()),
            profile: crate::profile::ProfileChoice::Both,
            tier: tier.clone(),
            size: Some(size),
            frames,
            ..RunOptions::default()
        };
        let plan = run::plan(&args).with_context(|| format!("thesis faults, {}", s.name))?;
        let opts = RenderOptions {
            frames,
            ao_methods: &plan.ao_methods,
            ao_params: &args.ao_params,
            progress: Progress { on: false },
        };
        for r in rigs.iter_mut() {
            r.of_scene.clear();
        }
        for (name, faults) in fault_sets() {
            progress.say(format!("thesis faults: {} with {name}", s.name));
            let mut of = |k: ProfileKind| -> Result<Rc<ProfileRun>> {
                let r = rigs
                    .iter_mut()
                    .find(|r| r.rig.profile() == k)
                    .with_context(|| format!("the fault runs have a {k} rig"))?;
                r.under(faults, &plan.setup, &opts)
                    .with_context(|| format!("thesis faults, {} with {name}", s.name))
            };
            let gl4 = of(crate::profile::REFERENCE)?;
            let webgl1 = of(ProfileKind::Webgl1)?;
            runs.push(fault_run(&s.name, &name, &gl4, &webgl1)?);
        }
    }
    Ok(Attribution {
        size: [size.width, size.height],
        tier: "min",
        effects: effects(&runs),
        runs,
        renders: rigs
            .iter()
            .map(|r| RigRenders {
                rig: r.rig.label(),
                renders: r.rig.renders(),
            })
            .collect(),
    })
}

fn fault_run(scene: &str, faults: &str, gl4: &ProfileRun, webgl1: &ProfileRun) -> Result<FaultRun> {
    let pairs: Vec<(&AoMethodRun, &AoMethodRun)> = gl4.ao.iter().zip(&webgl1.ao).collect();
    let finals: Vec<(&Image, &Image)> = pairs
        .iter()
        .map(|(a, b)| (&*a.final_image, &*b.final_image))
        .collect();
    let mut flip_vs_gl4 = Vec::new();
    let mut time_ratio = Vec::new();
    for ((a, b), flip) in pairs.into_iter().zip(metrics::flip_means(&finals)?) {
        flip_vs_gl4.push((a.method, flip));
        let frame =
            |p: &ProfileRun, m: &AoMethodRun| frame_median(p.times.iter().chain(m.times.iter()));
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
