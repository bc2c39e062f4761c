//! `portloss sweep`: one AO method's quality parameter swept under gl4, webgl1 (each tier) and
//! webgl2 (each `--webgl2-tier`, none by default),
//! giving points (AO time, error against the ground truth) per profile with the Pareto front
//! marked (docs/DESIGN.md §4, "error against run time").
//!
//! Configurations: SSAO samples 8, 16, 32, 64; HBAO and HBAO+ directions × steps 4×4, 8×4, 8×8,
//! 16×8. Every other parameter is the run's [`AoParams`]. The ground truth does not depend on
//! samples, directions or steps, so one truth (from gl4's G-buffer) serves every row, and so
//! does one converged estimate of the method (gl4, [`crate::rig::references`]). Each row's
//! AO before the blur is compared ([`AoComparison`]); the Pareto front is on the mean absolute
//! error of occlusion against the on-screen truth.

use super::args;
use crate::measure::ao::{find, OcclusionError};
use crate::measure::timing::{self, frame_median, PassTime};
use crate::measure::{pareto, AoComparison, AoOutputs, AoReferences, TruthReferences};
use crate::output::StagedDir;
use crate::passes::ao::AoParams;
use crate::passes::geometry::GBufferData;
use crate::passes::PassId;
use crate::profile::{ProfileKind, Tier};
use crate::rig::frames::{self, AoImages, AoTiming};
use crate::rig::references::{self, References};
use crate::rig::scene::{DrawnScene, SceneSetup};
use crate::rig::truth::{self, TruthInput, TruthRun};
use crate::rig::{Progress, Rig, Under};
use crate::scene::{AoMethod, Scene, Size};
use crate::truth::{Truth, TruthSummary};
use crate::webgl2::tier::Webgl2Tier;
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// ssao (samples 8/16/32/64), hbao or hbao+ (directions x steps 4x4, 8x4, 8x8, 16x8).
    #[arg(long, value_enum)]
    pub ao: AoMethod,
    /// WebGL 1 tier (repeatable): min, desktop, mobile, or a tier TOML file.
    #[arg(long, default_value = "desktop", value_parser = args::webgl1_tier)]
    pub tier: Vec<Tier>,
    /// WebGL 2 tier (repeatable): desktop, or a tier TOML file. Adds webgl2 rows; none by default.
    #[arg(long, value_parser = args::webgl2_tier)]
    pub webgl2_tier: Vec<Webgl2Tier>,
    /// Sweep webgpu too, at this WebGPU tier (repeatable; `default`, or a tier TOML file).
    #[arg(long, value_parser = args::webgpu_tier)]
    pub webgpu_tier: Vec<crate::webgpu::tier::WebgpuTier>,
    /// A built-in scene, a scene TOML file or an OBJ mesh.
    #[arg(long, default_value = "hall", value_parser = Scene::resolve)]
    pub scene: Scene,
    /// Output size WxH (default: the scene's).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Output folder; replaced whole only when the sweep succeeds.
    #[arg(long, default_value = "portloss-sweep")]
    pub out: PathBuf,
    #[command(flatten)]
    pub frames: args::FrameArgs,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Print the rows as a JSON array (as sweep.json has them) instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub truth: args::TruthArgs,
    /// Every parameter but the swept ones (not on the command line).
    #[arg(skip)]
    pub ao_params: AoParams,
}

impl Default for SweepArgs {
    /// The command line's defaults, sweeping HBAO.
    fn default() -> Self {
        super::args::args_from(&["--ao", "hbao"]).expect("sweep's defaults parse")
    }
}

/// The swept configurations of `method`, as full parameter sets over `base`.
pub fn configurations(method: AoMethod, base: &AoParams) -> Vec<AoParams> {
    match method {
        AoMethod::Ssao => [8, 16, 32, 64]
            .iter()
            .map(|&n| AoParams {
                ssao_samples: n,
                ..*base
            })
            .collect(),
        AoMethod::Hbao | AoMethod::HbaoPlus => [(4, 4), (8, 4), (8, 8), (16, 8)]
            .iter()
            .map(|&(d, s)| AoParams {
                hbao_directions: d,
                hbao_steps: s,
                ..*base
            })
            .collect(),
    }
}

/// The swept parameters of a configuration, as printed ("samples=16", "dirs=8 steps=4").
pub fn config_label(method: AoMethod, p: &AoParams) -> String {
    match method {
        AoMethod::Ssao => format!("samples={}", p.ssao_samples),
        AoMethod::Hbao | AoMethod::HbaoPlus => {
            format!("dirs={} steps={}", p.hbao_directions, p.hbao_steps)
        }
    }
}

/// One configuration under one profile (and tier).
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    pub method: AoMethod,
    pub profile: ProfileKind,
    /// The webgl1 tier; None (JSON null, "-" in the CSV and the table) for gl4.
    pub tier: Option<String>,
    pub params: String,
    pub ssao_samples: Option<u32>,
    pub hbao_directions: Option<u32>,
    pub hbao_steps: Option<u32>,
    /// Median over measured frames of linearize-depth + method + blur + composite.
    pub ao_time_ms: f64,
    /// Median of the method's own pass.
    pub method_pass_ms: f64,
    /// The AO image's FLIP mean against gl4's at the same configuration (webgl1 rows).
    pub flip_vs_gl4: Option<f64>,
    pub flip_p99_vs_gl4: Option<f64>,
    pub psnr_vs_gl4: Option<f64>,
    /// The AO before the blur against the ray-traced ground truth.
    pub flip_vs_truth: Option<f64>,
    pub flip_p99_vs_truth: Option<f64>,
    pub psnr_vs_truth: Option<f64>,
    pub ssim_vs_truth: Option<f64>,
    pub max_abs_vs_truth: Option<f64>,
    /// Non-finite pixels of the AO image.
    pub nonfinite: usize,
    /// On its profile's (and tier's) Pareto front of (ao_time_ms, mae_vs_truth_onscreen).
    pub pareto: bool,
    /// Against the on-screen ground truth (hits inside the view frustum only).
    pub flip_vs_truth_onscreen: Option<f64>,
    pub psnr_vs_truth_onscreen: Option<f64>,
    /// In units of occlusion against the on-screen truth over covered pixels: signed mean
    /// bias and mean absolute error; the share of its occlusion found where the truths agree.
    pub bias_vs_truth_onscreen: Option<f64>,
    pub mae_vs_truth_onscreen: Option<f64>,
    pub share_found_agree: Option<f64>,
    /// Mean absolute error of occlusion against the method's converged estimate (sampling
    /// error).
    pub mae_vs_converged: Option<f64>,
    /// Per-pass medians.
    #[serde(skip)]
    pub times: Vec<PassTime>,
}

#[derive(Serialize)]
struct SweepRecord<'a> {
    portloss_version: &'static str,
    scene: &'a str,
    size: [u32; 2],
    method: AoMethod,
    tiers: Vec<&'a str>,
    base_params: AoParams,
    timing: serde_json::Value,
    truth: Option<TruthSummary>,
    truth_mesh: Option<String>,
    pareto: &'static str,
    comparison: &'static str,
    rows: &'a [SweepRow],
}

pub struct SweepSummary {
    pub out: PathBuf,
    pub rows: Vec<SweepRow>,
    pub truth: Option<Truth>,
}

/// What one rig's sweep gives back: the G-buffer and, per configuration, AO and times.
pub struct ProfileSweep {
    under: Under,
    gbuffer: GBufferData,
    results: Vec<(AoImages, Vec<PassTime>)>,
}

pub fn execute(args: &SweepArgs) -> Result<ExitCode> {
    let summary = sweep(args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary.rows)?);
        eprintln!("portloss: wrote {}", summary.out.display());
    } else {
        print!("{}", format_table(&summary.rows));
        println!("wrote {}", summary.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn sweep(args: &SweepArgs) -> Result<SweepSummary> {
    args.frames.options().validate()?;
    args.ao_params.validate()?;
    let progress = Progress { on: !args.quiet };
    let mut scene = args.scene.clone();
    if let Some(size) = args.size {
        scene.size = size.into();
    }
    let setup = SceneSetup::new(scene)?;
    let (width, height) = setup.size();
    let configs = configurations(args.ao, &args.ao_params);
    let unders = Under::each(
        &ProfileKind::ALL,
        &args.tier,
        &args.webgl2_tier,
        &args.webgpu_tier,
    );
    progress.say(format!(
        "sweep {} on `{}` at {width}x{height}: {} configurations under {}",
        args.ao,
        setup.scene.name,
        configs.len(),
        unders
            .iter()
            .map(Under::label)
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let mut sweeps = Vec::new();
    let mut rigs = Rig::open_all(unders)?;
    for rig in &mut rigs {
        let label = rig.label();
        sweeps.push(sweep_rig(rig, &setup, &configs, args, progress).context(label)?);
    }
    // One truth for every row, from the G-buffer of the profile whose surface it traces.
    let truth = if args.truth.no_truth {
        None
    } else {
        let drawn: Vec<(ProfileKind, &GBufferData)> = sweeps
            .iter()
            .map(|s| (s.under.profile(), &s.gbuffer))
            .collect();
        let (gbuffer, from) = truth::start_gbuffer(&setup, &mut rigs, &drawn)?;
        Some(truth::compute(
            &TruthInput {
                setup: &setup,
                gbuffer: gbuffer.as_ref(),
                gbuffer_from: from,
                params: &args.ao_params,
                cache_dir: &args.truth.options().cache_dir_for(&args.out),
            },
            &args.truth.options(),
            progress,
        )?)
    };
    let (references, regions) = match &truth {
        Some(_) => (
            Some(references::render(
                &mut rigs[0],
                &setup,
                &[args.ao],
                &args.ao_params,
                None,
                progress,
            )?),
            references::pixel_regions(&setup)?,
        ),
        None => (None, None),
    };
    let truth_refs = truth.as_ref().map(|t| TruthReferences {
        full: &t.truth.ao,
        onscreen: &t.truth.ao_onscreen,
        full_blurred: None,
        final_image: None,
        depth: &sweeps[0].gbuffer.depth,
        regions: regions.as_deref(),
    });
    let mut rows = sweep_rows(
        args,
        &setup,
        &configs,
        &sweeps,
        truth_refs,
        references.as_ref(),
    )?;
    mark_pareto(&mut rows);
    let out = write(args, &setup, &rows, truth.as_ref())?;
    Ok(SweepSummary {
        out,
        rows,
        truth: truth.map(|t| t.truth),
    })
}

/// Geometry once, then each configuration's AO pipeline for warm-up + measured frames.
pub fn sweep_rig(
    rig: &mut Rig,
    setup: &SceneSetup,
    configs: &[AoParams],
    args: &SweepArgs,
    progress: Progress,
) -> Result<ProfileSweep> {
    let frame = setup.frame();
    let drawn = DrawnScene::new(rig, setup)?;
    let gpu = rig.gpu();
    let gbuffer = drawn.read_gbuffer(gpu, frame.far)?;
    let mut results = Vec::new();
    for params in configs {
        let timing = AoTiming {
            method: args.ao,
            params,
            frames: args.frames.options(),
            read: true,
        };
        let (ao, times) = frames::time_ao(gpu, &drawn.geometry, &frame, &timing)
            .with_context(|| config_label(args.ao, params))?;
        progress.say(format!(
            "{}: {} {}: {:.2} ms",
            gpu.profile(),
            args.ao,
            config_label(args.ao, params),
            frame_median(&times)
        ));
        results.push((ao.unwrap_or_default(), times));
    }
    drawn.delete(gpu);
    Ok(ProfileSweep {
        under: rig.under().clone(),
        gbuffer,
        results,
    })
}

/// One row per rig and configuration, each AO image compared with gl4's of the same
/// configuration and with the truths.
fn sweep_rows(
    args: &SweepArgs,
    setup: &SceneSetup,
    configs: &[AoParams],
    sweeps: &[ProfileSweep],
    truth: Option<TruthReferences<'_>>,
    references: Option<&References>,
) -> Result<Vec<SweepRow>> {
    let (width, height) = setup.size();
    let method = args.ao;
    let gl4 = &sweeps[0];
    let mut rows = Vec::new();
    for s in sweeps {
        for (ci, (ao, times)) in s.results.iter().enumerate() {
            let p = &configs[ci];
            let c = AoComparison::new(
                &AoOutputs {
                    raw: &ao.raw,
                    blurred: &ao.blurred,
                    final_image: None,
                },
                &AoReferences {
                    width,
                    height,
                    intensity: p.intensity,
                    gl4: (!s.under.profile().is_reference())
                        .then(|| gl4.results[ci].0.blurred.as_slice()),
                    truth,
                    converged: references.and_then(|r| r.converged_of(method)),
                },
            )?;
            let occ = c.occlusion.as_ref();
            let on_all = occ.and_then(|o| find(&o.vs_truth_onscreen, "all"));
            let on_agree = occ.and_then(|o| find(&o.vs_truth_onscreen, "agree"));
            let conv = occ
                .and_then(|o| o.vs_converged.as_deref())
                .and_then(|v| find(v, "all"));
            let (g, t, v) = (&c.vs_gl4, &c.vs_truth, &c.vs_truth_onscreen);
            let hbao = method != AoMethod::Ssao;
            rows.push(SweepRow {
                method,
                profile: s.under.profile(),
                tier: s.under.tier_name(),
                params: config_label(method, p),
                ssao_samples: (!hbao).then_some(p.ssao_samples),
                hbao_directions: hbao.then_some(p.hbao_directions),
                hbao_steps: hbao.then_some(p.hbao_steps),
                ao_time_ms: frame_median(times),
                method_pass_ms: times
                    .iter()
                    .find(|t| t.pass == PassId::from(method))
                    .map(|t| t.median_ms)
                    .unwrap_or(f64::NAN),
                flip_vs_gl4: g.as_ref().map(|m| m.flip_mean),
                flip_p99_vs_gl4: g.as_ref().map(|m| m.flip_p99),
                psnr_vs_gl4: g.as_ref().and_then(|m| m.psnr_db),
                flip_vs_truth: t.as_ref().map(|m| m.flip_mean),
                flip_p99_vs_truth: t.as_ref().map(|m| m.flip_p99),
                psnr_vs_truth: t.as_ref().and_then(|m| m.psnr_db),
                ssim_vs_truth: t.as_ref().map(|m| m.ssim),
                max_abs_vs_truth: t.as_ref().map(|m| m.max_abs),
                nonfinite: ao.raw.iter().filter(|v| !v.is_finite()).count(),
                pareto: false,
                flip_vs_truth_onscreen: v.as_ref().map(|m| m.flip_mean),
                psnr_vs_truth_onscreen: v.as_ref().and_then(|m| m.psnr_db),
                bias_vs_truth_onscreen: on_all.map(|e| e.bias),
                mae_vs_truth_onscreen: on_all.map(|e| e.mae),
                share_found_agree: on_agree.and_then(|e: &OcclusionError| e.share_found),
                mae_vs_converged: conv.map(|e| e.mae),
                times: times.to_vec(),
            });
        }
    }
    Ok(rows)
}

/// Mark each group's Pareto front of (ao_time_ms, mae_vs_truth_onscreen) ([`pareto::front`]);
/// rows without the error are off it. Groups: profile and tier.
pub fn mark_pareto(rows: &mut [SweepRow]) {
    let groups: Vec<(ProfileKind, Option<String>)> =
        rows.iter().map(|r| (r.profile, r.tier.clone())).collect();
    for group in &groups {
        let members: Vec<usize> = (0..rows.len()).filter(|&i| &groups[i] == group).collect();
        let points: Vec<(f64, f64)> = members
            .iter()
            .map(|&i| {
                (
                    rows[i].ao_time_ms,
                    rows[i].mae_vs_truth_onscreen.unwrap_or(f64::NAN),
                )
            })
            .collect();
        for (&i, on) in members.iter().zip(pareto::front(&points)) {
            rows[i].pareto = on;
        }
    }
}

fn write(
    args: &SweepArgs,
    setup: &SceneSetup,
    rows: &[SweepRow],
    truth: Option<&TruthRun>,
) -> Result<PathBuf> {
    let staged = StagedDir::new(&args.out)?;
    staged.write("sweep.csv", csv(rows).as_bytes())?;
    let (width, height) = setup.size();
    let record = SweepRecord {
        portloss_version: env!("CARGO_PKG_VERSION"),
        scene: &setup.scene.name,
        size: [width, height],
        method: args.ao,
        tiers: args.tier.iter().map(|t| t.name.as_str()).collect(),
        base_params: args.ao_params,
        timing: serde_json::json!({
            "clock": timing::CLOCK,
            "warmup_frames": args.frames.warmup,
            "measured_frames": args.frames.frames,
            "statistic": "median over measured frames of linearize-depth + method + blur + composite (the geometry pass is drawn once, not timed)",
        }),
        truth: truth.map(|t| t.truth.summary()),
        truth_mesh: truth.map(|t| t.mesh_note.clone()),
        pareto: "per profile and tier: no other row has ao_time_ms <= and mae_vs_truth_onscreen <= with one strictly smaller",
        comparison: "each row's AO before the blur against the full and the on-screen truth and the method's converged estimate (gl4); bias, mae: occlusion = (1 - AO) / intensity, over covered pixels; share_found_agree: sum of occlusion over the on-screen truth's where the truths agree within 0.005",
        rows,
    };
    let json = serde_json::to_string_pretty(&record).context("cannot serialize sweep.json")?;
    staged.write("sweep.json", json.as_bytes())?;
    staged.commit()
}

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) => format!("{x:.digits$}"),
        None => String::new(),
    }
}

/// The tier as the CSV and the table print it ("-" for gl4).
fn tier_cell(tier: &Option<String>) -> &str {
    tier.as_deref().unwrap_or("-")
}

/// The rows as CSV (header line first).
pub fn csv(rows: &[SweepRow]) -> String {
    let mut s = String::from(
        "method,profile,tier,params,ssao_samples,hbao_directions,hbao_steps,ao_time_ms,\
         method_pass_ms,flip_vs_gl4,flip_p99_vs_gl4,psnr_vs_gl4,flip_vs_truth,flip_p99_vs_truth,\
         psnr_vs_truth,ssim_vs_truth,max_abs_vs_truth,nonfinite,pareto,flip_vs_truth_onscreen,\
         psnr_vs_truth_onscreen,bias_vs_truth_onscreen,mae_vs_truth_onscreen,share_found_agree,\
         mae_vs_converged\n",
    );
    let u = |v: Option<u32>| v.map(|x| x.to_string()).unwrap_or_default();
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{:.4},{:.4},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.method,
            r.profile,
            tier_cell(&r.tier),
            r.params,
            u(r.ssao_samples),
            u(r.hbao_directions),
            u(r.hbao_steps),
            r.ao_time_ms,
            r.method_pass_ms,
            opt(r.flip_vs_gl4, 6),
            opt(r.flip_p99_vs_gl4, 6),
            opt(r.psnr_vs_gl4, 3),
            opt(r.flip_vs_truth, 6),
            opt(r.flip_p99_vs_truth, 6),
            opt(r.psnr_vs_truth, 3),
            opt(r.ssim_vs_truth, 6),
            opt(r.max_abs_vs_truth, 6),
            r.nonfinite,
            r.pareto,
            opt(r.flip_vs_truth_onscreen, 6),
            opt(r.psnr_vs_truth_onscreen, 3),
            opt(r.bias_vs_truth_onscreen, 6),
            opt(r.mae_vs_truth_onscreen, 6),
            opt(r.share_found_agree, 4),
            opt(r.mae_vs_converged, 6),
        ));
    }
    s
}

/// The rows as a printed table: FLIP against gl4 and the full truth, and in units of
/// occlusion against the on-screen truth (bias, MAE, share found where the truths agree) and
/// the converged estimate (MAE).
pub fn format_table(rows: &[SweepRow]) -> String {
    let mut s = format!(
        "{:<6} {:<7} {:<8} {:<18} {:>9} {:>9} {:>10} {:>12} {:>9} {:>9} {:>9} {:>9} {:>6}\n",
        "method",
        "profile",
        "tier",
        "params",
        "ao ms",
        "pass ms",
        "FLIP v gl4",
        "FLIP v truth",
        "bias scr",
        "MAE scr",
        "found %",
        "MAE conv",
        "pareto"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<6} {:<7} {:<8} {:<18} {:>9.2} {:>9.2} {:>10} {:>12} {:>9} {:>9} {:>9} {:>9} {:>6}\n",
            r.method,
            r.profile,
            tier_cell(&r.tier),
            r.params,
            r.ao_time_ms,
            r.method_pass_ms,
            opt(r.flip_vs_gl4, 4),
            opt(r.flip_vs_truth, 4),
            opt(r.bias_vs_truth_onscreen, 4),
            opt(r.mae_vs_truth_onscreen, 4),
            opt(r.share_found_agree.map(|x| 100.0 * x), 1),
            opt(r.mae_vs_converged, 4),
            if r.pareto { "*" } else { "" }
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(profile: ProfileKind, t: f64, f: Option<f64>) -> SweepRow {
        SweepRow {
            method: AoMethod::Hbao,
            profile,
            tier: None,
            params: String::new(),
            ssao_samples: None,
            hbao_directions: None,
            hbao_steps: None,
            ao_time_ms: t,
            method_pass_ms: t,
            flip_vs_gl4: None,
            flip_p99_vs_gl4: None,
            psnr_vs_gl4: None,
            flip_vs_truth: None,
            flip_p99_vs_truth: None,
            psnr_vs_truth: None,
            ssim_vs_truth: None,
            max_abs_vs_truth: None,
            nonfinite: 0,
            pareto: false,
            flip_vs_truth_onscreen: None,
            psnr_vs_truth_onscreen: None,
            bias_vs_truth_onscreen: None,
            mae_vs_truth_onscreen: f,
            share_found_agree: None,
            mae_vs_converged: None,
            times: vec![],
        }
    }

    #[test]
    fn pareto_front_per_profile() {
        use ProfileKind::{Gl4, Webgl1};
        let mut rows = vec![
            row(Gl4, 1.0, Some(0.3)),
            row(Gl4, 2.0, Some(0.2)),
            row(Gl4, 3.0, Some(0.25)), // dominated by (2, 0.2)
            row(Gl4, 4.0, Some(0.1)),
            row(Webgl1, 10.0, Some(0.5)), // alone in its group
            row(Webgl1, 11.0, None),
        ];
        mark_pareto(&mut rows);
        let p: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
        assert_eq!(p, vec![true, true, false, true, true, false]);
    }

    #[test]
    fn configurations_match_the_issue() {
        let b = AoParams::default();
        let s: Vec<u32> = configurations(AoMethod::Ssao, &b)
            .iter()
            .map(|p| p.ssao_samples)
            .collect();
        assert_eq!(s, vec![8, 16, 32, 64]);
        let h: Vec<(u32, u32)> = configurations(AoMethod::HbaoPlus, &b)
            .iter()
            .map(|p| (p.hbao_directions, p.hbao_steps))
            .collect();
        assert_eq!(h, vec![(4, 4), (8, 4), (8, 8), (16, 8)]);
    }

    #[test]
    fn gl4_rows_have_no_tier_in_json_and_a_dash_in_the_tables() {
        let r = row(ProfileKind::Gl4, 1.0, None);
        let json = serde_json::to_value(&r).unwrap();
        assert!(json["tier"].is_null());
        assert_eq!(json["profile"], "gl4");
        assert_eq!(json["method"], "hbao");
        let line = csv(std::slice::from_ref(&r))
            .lines()
            .nth(1)
            .unwrap()
            .to_string();
        assert!(line.starts_with("hbao,gl4,-,"), "{line}");
        assert!(format_table(&[r])
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("hbao   gl4     -  "));
    }
}
