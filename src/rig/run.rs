//! A run, the work of `portloss run` (and of `portloss thesis`, which runs it per scene with
//! both its webgl1 tiers, [`run_tiers`]): [`plan`] (scene, size, tier, tessellation level, AO
//! methods, pass list), render (each rig's frames, [`super::render`]), [`references`] (the
//! truth and gl4's references, once), [`compare`] (per tier: the profiles' difference, each AO
//! image against gl4 and the truths), write ([`crate::rig::run_folder`]). With `--trace` the run's
//! webgl1 or webgl2 rig records the WebGL calls it makes, written as `<out>/trace/`.

use super::frames::FrameOptions;
use super::profile_diff::{FrameImages, ProfileDiff};
use super::references::{self, References};
use super::render::{self, ProfileRun, RenderOptions};
use super::scene::SceneSetup;
use super::truth::{self, TruthInput, TruthOptions, TruthRun};
use super::{OpenOptions, Progress, Recording, Renders, Rig, Under};
use crate::faults::{ThesisFault, ThesisFaults};
use crate::measure::ao::AoHeatMaps;
use crate::measure::image_diff::ImageDiff;
use crate::measure::{AoComparison, AoOutputs, AoReferences, TruthReferences};
use crate::passes::ao::footprint::Footprint;
use crate::passes::ao::{AoParams, ViewUniforms};
use crate::passes::geometry::GBufferData;
use crate::passes::{self, PassNeeds, PassPlan};
use crate::profile::{ProfileChoice, ProfileKind, Tier};
use crate::rig::run_folder::{self, RunReport};
use crate::scene::description::DEFAULT_RUN_SCENE;
use crate::scene::{AoMethod, Region, Scene, Size, TessNeeds};
use crate::truth::Truth;
use crate::webgl1::precision::PrecisionSwitch;
use crate::webgl2::tier::Webgl2Tier;
use crate::webgpu::tier::WebgpuTier;
use anyhow::{Context, Result};
use serde::Serialize;
use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// What `portloss run` does, as plain options (the command line's flags are parsed into these
/// by `portloss::cli::run`); [`RunOptions::default`] is `portloss run` with no flags.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// A built-in scene, a scene TOML file or an OBJ mesh; None: [`DEFAULT_RUN_SCENE`].
    pub scene: Option<Scene>,
    /// The profiles to render under.
    pub profile: ProfileChoice,
    /// The WebGL 1 tier.
    pub tier: Tier,
    /// The WebGL 2 tier (with webgl2 among the profiles).
    pub webgl2_tier: Webgl2Tier,
    /// The WebGPU tier (with webgpu among the profiles).
    pub webgpu_tier: WebgpuTier,
    /// Output size; None: the scene's.
    pub size: Option<Size>,
    /// Output folder; replaced whole only when the run succeeds.
    pub out: PathBuf,
    pub frames: FrameOptions,
    /// No progress lines on stderr.
    pub quiet: bool,
    /// Tessellation level L (the lattices', 0-8); None: the scene's highest level.
    pub tess: Option<u32>,
    /// AO methods; None: the scene's [needs] ao.
    pub ao: Option<Vec<AoMethod>>,
    pub truth: TruthOptions,
    /// Record the WebGL calls of the run's webgl1 or webgl2 profile as <out>/trace/.
    pub trace: bool,
    /// How the webgl1 profile computes floats.
    pub precision: PrecisionSwitch,
    /// The thesis' faults to reproduce.
    pub thesis_faults: Vec<ThesisFaults>,
    /// Parameters of every AO pass and of the ground truth.
    pub ao_params: AoParams,
}

/// `portloss run`'s default output folder.
pub const DEFAULT_OUT: &str = "portloss-out";

impl RunOptions {
    /// The thesis faults asked for, as one set.
    pub fn faults(&self) -> ThesisFaults {
        ThesisFaults::from_args(&self.thesis_faults)
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            scene: None,
            profile: ProfileChoice::Both,
            tier: Tier::desktop(),
            webgl2_tier: Webgl2Tier::desktop(),
            webgpu_tier: WebgpuTier::default_tier(),
            size: None,
            out: PathBuf::from(DEFAULT_OUT),
            frames: FrameOptions::default(),
            quiet: false,
            tess: None,
            ao: None,
            truth: TruthOptions::default(),
            trace: false,
            precision: PrecisionSwitch::Tier,
            thesis_faults: Vec::new(),
            ao_params: AoParams::default(),
        }
    }
}

/// What a finished run hands back. Its profiles and truth are shared (`Rc`) with the other
/// tiers' summaries of a [`run_tiers`], which render gl4 once for all of them.
pub struct RunSummary {
    pub out: PathBuf,
    pub profiles: Vec<Rc<ProfileRun>>,
    /// Each other profile's final image against gl4's (when gl4 ran).
    pub final_diffs: Vec<(ProfileKind, ImageDiff)>,
    /// The AO ground truth, when one was computed.
    pub truth: Option<Rc<Truth>>,
    /// Per profile, per AO method: its comparisons.
    pub ao: Vec<Vec<AoComparison>>,
}

/// One WebGL 1 tier of a [`run_tiers`], and the folder its run is written to.
#[derive(Debug, Clone)]
pub struct TierOut {
    pub tier: Tier,
    pub out: PathBuf,
}

/// What a [`run_tiers`] hands back: one summary per tier, in order, and what each rig
/// rendered in all (gl4: one scene's frames and one set of references, whatever the tiers).
pub struct TiersSummary {
    pub runs: Vec<RunSummary>,
    pub renders: Vec<RigRenders>,
}

/// One rig's [`Renders`], by its label ("gl4", "webgl1 (min)", …).
#[derive(Debug, Clone, Serialize)]
pub struct RigRenders {
    pub rig: String,
    #[serde(flatten)]
    pub renders: Renders,
}

/// What the run will do, decided before any context opens.
pub struct RunPlan {
    pub setup: SceneSetup,
    pub unders: Vec<Under>,
    /// Per rig of `unders`: the index of the tier whose run alone it belongs to (webgl1), or
    /// None where every tier's run shares it (gl4, webgl2, webgpu).
    pub tier_of: Vec<Option<usize>>,
    pub ao_methods: Vec<AoMethod>,
    pub pass_plan: PassPlan,
}

/// What a run compares every profile with besides gl4, made once for all its tiers.
pub struct RunReferences<'a> {
    pub truth: Option<TruthRun>,
    /// The G-buffer the truth started from ([`truth::start_gbuffer`]).
    truth_gbuffer: Option<Cow<'a, GBufferData>>,
    /// With a truth: the converged estimates, the blurred truth and its composite (gl4).
    pub references: Option<References>,
    /// The scene region each pixel shows, where the scene defines regions (with a truth).
    pub regions: Option<Vec<Option<Region>>>,
}

/// The comparisons of one tier's renderings.
pub struct RunComparison {
    /// Per profile, per AO method.
    pub ao: Vec<Vec<AoComparison>>,
    /// Each other profile against gl4 (final image, G-buffer), when gl4 ran.
    pub differences: Vec<(ProfileKind, ProfileDiff)>,
}

/// Plan, render, compare, write: `args` at its one tier (`args.tier`) into `args.out`.
pub fn run(args: &RunOptions) -> Result<RunSummary> {
    let one = TierOut {
        tier: args.tier.clone(),
        out: args.out.clone(),
    };
    run_tiers(args, std::slice::from_ref(&one))?
        .runs
        .pop()
        .context("a run at one tier gives one summary")
}

/// `args` once per WebGL 1 tier of `tiers` (`args.tier` and `args.out` are not read: the
/// truth's default cache is the first tier's folder's), each tier's run written into its own
/// folder as `run --tier T --out F` writes it, with gl4 (and
/// webgl2 and webgpu, when asked for) rendered once: its frames, the truth and the references
/// are made once and every tier's run compares with them, so gl4's images and times are the
/// same in every folder. Several tiers need gl4 (the truth starts from its G-buffer; without it
/// each tier's own would) and webgl1.
pub fn run_tiers(args: &RunOptions, tiers: &[TierOut]) -> Result<TiersSummary> {
    let progress = Progress { on: !args.quiet };
    let plan = plan_tiers(
        args,
        &tiers.iter().map(|t| t.tier.clone()).collect::<Vec<_>>(),
    )?;
    let (width, height) = plan.setup.size();
    progress.say(format!(
        "scene `{}`: {} triangles, {width}x{height}, profiles {}",
        plan.setup.scene.name,
        plan.setup.mesh().triangle_count(),
        plan.unders
            .iter()
            .map(|u| u.label())
            .collect::<Vec<_>>()
            .join(" + ")
    ));
    let options = OpenOptions {
        recording: if args.trace {
            Recording::Trace
        } else {
            Recording::Off
        },
        precision: args.precision,
        faults: args.faults(),
    };
    let mut rigs = Rig::open_all_with(plan.unders.clone(), options)?;
    let opts = RenderOptions {
        frames: args.frames,
        ao_methods: &plan.ao_methods,
        ao_params: &args.ao_params,
        progress,
    };
    let profiles = rigs
        .iter_mut()
        .map(|rig| Ok(Rc::new(render::render_profile(rig, &plan.setup, &opts)?)))
        .collect::<Result<Vec<_>>>()?;
    let cache_dir = args.truth.cache_dir_for(&tiers[0].out);
    let refs = references(&plan, args, &cache_dir, &profiles, &mut rigs, progress)?;
    // Each profile's AO compared once, for every tier's run it is in (gl4's is in all).
    let gl4 = profiles.iter().find(|r| r.under.profile().is_reference());
    let ao_of = profiles
        .iter()
        .map(|r| compare_ao(&plan, args, gl4, r, &refs))
        .collect::<Result<Vec<_>>>()?;
    let mut written = Vec::new();
    for (i, t) in tiers.iter().enumerate() {
        // This tier's run: the shared profiles and its own webgl1, in the plan's order.
        let members: Vec<usize> = (0..profiles.len())
            .filter(|&p| plan.tier_of[p].is_none_or(|of| of == i))
            .collect();
        let group: Vec<Rc<ProfileRun>> = members.iter().map(|&p| Rc::clone(&profiles[p])).collect();
        let mut comparison = RunComparison {
            ao: members.iter().map(|&p| ao_of[p].clone()).collect(),
            differences: differences(&plan, args, gl4, &group)?,
        };
        progress.say(format!("writing {}", t.out.display()));
        let out = run_folder::write(
            &t.out,
            &RunReport {
                setup: &plan.setup,
                pass_plan: &plan.pass_plan,
                frames: args.frames,
                ao_params: (!plan.ao_methods.is_empty()).then_some(&args.ao_params),
                profiles: &group,
                ao_comparisons: &comparison.ao,
                differences: &comparison.differences,
                truth: refs.truth.as_ref(),
                references: refs.references.as_ref(),
                faults: args.faults(),
            },
        )?;
        // The pictures are in the folder: what the summary keeps is the figures.
        for c in comparison.ao.iter_mut().flatten() {
            c.heat = AoHeatMaps::default();
        }
        written.push((out, group, comparison));
    }
    let truth = refs.truth.map(|t| Rc::new(t.truth));
    Ok(TiersSummary {
        runs: written
            .into_iter()
            .map(|(out, profiles, comparison)| RunSummary {
                out,
                final_diffs: comparison
                    .differences
                    .into_iter()
                    .map(|(p, d)| (p, d.final_image))
                    .collect(),
                truth: truth.clone(),
                ao: comparison.ao,
                profiles,
            })
            .collect(),
        renders: rigs
            .iter()
            .map(|r| RigRenders {
                rig: r.label(),
                renders: r.renders(),
            })
            .collect(),
    })
}

/// Whether `run --trace` can record `profile`'s calls as the WebGL calls a page would make.
fn traceable(profile: ProfileKind) -> bool {
    match profile {
        ProfileKind::Webgl1 | ProfileKind::Webgl2 => true,
        ProfileKind::Gl4 | ProfileKind::Webgpu => false,
    }
}

/// `--trace` records one WebGL profile of the run (its folder has one `trace/`): refuse a choice
/// with none or two.
fn check_traced(choice: ProfileChoice) -> Result<()> {
    let traced: Vec<ProfileKind> = choice
        .profiles()
        .into_iter()
        .filter(|&p| traceable(p))
        .collect();
    match traced.as_slice() {
        [_] => Ok(()),
        [] => anyhow::bail!(
            "--trace records the WebGL calls of the webgl1 or the webgl2 profile (gl4 and webgpu \
             make none): it needs --profile webgl1, both or webgl2, not {}",
            choice.name()
        ),
        _ => anyhow::bail!(
            "--trace records one WebGL profile (a run folder has one trace/), and --profile {} \
             runs {}: choose --profile webgl1, both or webgl2",
            choice.name(),
            traced
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(" and ")
        ),
    }
}

/// The scene (`--scene`, else [`DEFAULT_RUN_SCENE`]) with `--size` and `--tess` applied and
/// set up, the rigs to open, the AO methods (`--ao` or the scene's, duplicates dropped) and the
/// pass list.
pub fn plan(args: &RunOptions) -> Result<RunPlan> {
    plan_tiers(args, std::slice::from_ref(&args.tier))
}

/// [`plan`] with a webgl1 rig for each of `tiers` (in place of `args.tier`'s one).
pub fn plan_tiers(args: &RunOptions, tiers: &[Tier]) -> Result<RunPlan> {
    args.frames.validate()?;
    let profiles = args.profile.profiles();
    match tiers.len() {
        0 => anyhow::bail!("a run needs a WebGL 1 tier"),
        1 => {}
        n if !profiles.contains(&ProfileKind::Gl4) || !profiles.contains(&ProfileKind::Webgl1) => {
            anyhow::bail!(
                "{n} WebGL 1 tiers in one run share gl4's renderings: that needs gl4 and webgl1 \
                 among the profiles, not --profile {}",
                args.profile.name()
            )
        }
        _ => {}
    }
    if args.trace {
        check_traced(args.profile)?;
    }
    let mut scene = match &args.scene {
        Some(scene) => scene.clone(),
        None => Scene::builtin(DEFAULT_RUN_SCENE).context("the default scene is built in")?,
    };
    if let Some(size) = args.size {
        scene.size = size.into();
    }
    if let Some(level) = args.tess {
        // --tess on any scene: it then tessellates (and gets PN's welded normals) at that level.
        scene.needs.tessellation = Some(TessNeeds {
            levels: vec![level as i32],
        });
    }
    let mut ao_methods: Vec<AoMethod> = Vec::new();
    for &m in args.ao.as_deref().unwrap_or(&scene.needs.ao) {
        if !ao_methods.contains(&m) {
            ao_methods.push(m);
        }
    }
    if !ao_methods.is_empty() {
        args.ao_params.validate()?;
    }
    let setup = SceneSetup::new(scene)?;
    let pass_plan = passes::plan(&PassNeeds {
        tessellation_levels: setup
            .scene
            .needs
            .tessellation
            .as_ref()
            .map(|t| t.levels.clone())
            .unwrap_or_default(),
        ao: ao_methods.clone(),
    });
    let unders = Under::each(
        &profiles,
        tiers,
        std::slice::from_ref(&args.webgl2_tier),
        std::slice::from_ref(&args.webgpu_tier),
    );
    let mut webgl1_rigs = 0..;
    let tier_of = unders
        .iter()
        .map(|u| match u {
            Under::Webgl1(_) => webgl1_rigs.next(),
            Under::Gl4 | Under::Webgl2(_) | Under::Webgpu(_) => None,
        })
        .collect();
    Ok(RunPlan {
        setup,
        unders,
        tier_of,
        ao_methods,
        pass_plan,
    })
}

/// The AO ground truth from gl4's G-buffer (else the first profile's; cached in `cache_dir`)
/// and, with it, the
/// references rendered on gl4 (each method's converged estimate, the truth blurred and
/// composited: [`references::render`]) and each pixel's region, where the scene has regions.
pub fn references<'a>(
    plan: &RunPlan,
    args: &RunOptions,
    cache_dir: &Path,
    profiles: &'a [Rc<ProfileRun>],
    rigs: &mut [Rig],
    progress: Progress,
) -> Result<RunReferences<'a>> {
    let start = if !args.truth.no_truth && !plan.ao_methods.is_empty() {
        let drawn: Vec<(ProfileKind, &GBufferData)> = profiles
            .iter()
            .map(|r| (r.under.profile(), &r.gbuffer))
            .collect();
        Some(truth::start_gbuffer(&plan.setup, rigs, &drawn)?)
    } else {
        None
    };
    let truth = match &start {
        Some((gbuffer, from)) => Some(truth::compute(
            &TruthInput {
                setup: &plan.setup,
                gbuffer,
                gbuffer_from: from.clone(),
                params: &args.ao_params,
                cache_dir,
            },
            &args.truth,
            progress,
        )?),
        None => None,
    };
    let gl4_rig = rigs.iter_mut().find(|r| r.profile().is_reference());
    let (references, regions) = match (&truth, gl4_rig) {
        (Some(t), Some(rig)) => (
            Some(references::render(
                rig,
                &plan.setup,
                &plan.ao_methods,
                &args.ao_params,
                Some(&t.truth.ao),
                progress,
            )?),
            references::pixel_regions(&plan.setup)?,
        ),
        _ => (None, None),
    };
    Ok(RunReferences {
        truth,
        truth_gbuffer: start.map(|(g, _)| g),
        references,
        regions,
    })
}

/// Each profile of `profiles` other than gl4 against gl4 (`gl4`, when it ran).
fn differences(
    plan: &RunPlan,
    args: &RunOptions,
    gl4: Option<&Rc<ProfileRun>>,
    profiles: &[Rc<ProfileRun>],
) -> Result<Vec<(ProfileKind, ProfileDiff)>> {
    let mut differences = Vec::new();
    for (g, r) in profiles
        .iter()
        .filter(|r| !r.under.profile().is_reference())
        .filter_map(|r| Some((gl4?, r)))
    {
        let diff = ProfileDiff::new(
            frame_images(g),
            frame_images(r),
            &footprints_to_final(plan, args),
        )?;
        differences.push((r.under.profile(), diff));
    }
    Ok(differences)
}

/// One profile's AO, per method, against the references: gl4's (`gl4`, for the other
/// profiles), the truth and the converged estimates.
fn compare_ao(
    plan: &RunPlan,
    args: &RunOptions,
    gl4: Option<&Rc<ProfileRun>>,
    r: &ProfileRun,
    refs: &RunReferences<'_>,
) -> Result<Vec<AoComparison>> {
    let references = refs.references.as_ref();
    let truth_refs = match (&refs.truth, &refs.truth_gbuffer) {
        (Some(t), Some(base)) => Some(TruthReferences {
            full: &t.truth.ao,
            onscreen: &t.truth.ao_onscreen,
            full_blurred: references.and_then(|r| r.truth_blurred.as_deref()),
            final_image: references.and_then(|r| r.truth_final.as_ref()),
            depth: &base.depth,
            regions: refs.regions.as_deref(),
        }),
        _ => None,
    };
    let (width, height) = plan.setup.size();
    let mut per_method = Vec::new();
    for m in &r.ao {
        let gl4_ao = gl4
            .filter(|_| !r.under.profile().is_reference())
            .and_then(|g| g.ao.iter().find(|x| x.method == m.method));
        let refs = AoReferences {
            width,
            height,
            intensity: args.ao_params.intensity,
            gl4: gl4_ao.map(|g| g.ao.as_slice()),
            truth: truth_refs,
            converged: references.and_then(|r| r.converged_of(m.method)),
        };
        let outputs = AoOutputs {
            raw: &m.raw_ao,
            blurred: &m.ao,
            final_image: Some(&m.final_image),
        };
        per_method.push(AoComparison::new(&outputs, &refs)?);
    }
    Ok(per_method)
}

fn frame_images(r: &ProfileRun) -> FrameImages<'_> {
    FrameImages {
        final_image: &r.final_image,
        gbuffer: &r.gbuffer,
        packed: r.gbuffer_packed,
    }
}

/// The footprints of the passes from the G-buffer to the final image: the shade pass, or the
/// first AO method's pass, its blur and its composite, with the settings both profiles ran
/// (the thesis' 4× radius taken where asked: the larger reach).
fn footprints_to_final(plan: &RunPlan, args: &RunOptions) -> Vec<Footprint> {
    let Some(method) = plan.ao_methods.first() else {
        return vec![Footprint::Pixel];
    };
    let mut params = args.ao_params;
    if args.faults().contains(ThesisFault::RadiusX4) {
        params.radius *= 4.0;
    }
    let view = ViewUniforms::new(&plan.setup.frame(), &params);
    let pass = match method {
        AoMethod::Ssao => Footprint::Ssao {
            proj_info: view.proj_info,
            radius: params.radius,
        },
        AoMethod::Hbao | AoMethod::HbaoPlus => Footprint::Horizon {
            radius_to_screen: view.radius_to_screen,
            steps: params.hbao_steps,
            cell: if *method == AoMethod::Hbao { 1 } else { 4 },
        },
    };
    vec![
        pass,
        Footprint::Blur {
            radius: params.blur_radius,
        },
        Footprint::Pixel,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiers(names: &[&str]) -> Vec<Tier> {
        names.iter().map(|t| Tier::resolve(t).unwrap()).collect()
    }

    #[test]
    fn several_tiers_share_gl4_and_each_has_its_own_webgl1_rig() {
        let args = RunOptions::default();
        let plan = plan_tiers(&args, &tiers(&["desktop", "min"])).unwrap();
        let labels: Vec<String> = plan.unders.iter().map(|u| u.label()).collect();
        assert_eq!(labels, ["gl4", "webgl1 (desktop)", "webgl1 (min)"]);
        assert_eq!(plan.tier_of, [None, Some(0), Some(1)]);
    }

    #[test]
    fn several_tiers_without_gl4_or_webgl1_are_refused() {
        for profile in [ProfileChoice::Webgl1, ProfileChoice::Gl4] {
            let args = RunOptions {
                profile,
                ..RunOptions::default()
            };
            let e = plan_tiers(&args, &tiers(&["desktop", "min"]))
                .err()
                .unwrap();
            assert!(e.to_string().contains("share gl4's renderings"), "{e}");
        }
        assert!(plan_tiers(&RunOptions::default(), &[]).is_err());
    }
}
