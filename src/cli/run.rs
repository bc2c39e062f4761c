//! `portloss run`: one scene through the same pipeline under each profile, then the difference
//! ([`crate::rig::run`] does the work); this file prints what the run found.

use super::args::{self, FrameArgs, TruthArgs};
use crate::faults::ThesisFaults;
use crate::measure::ao::{find, OcclusionFigures};
use crate::measure::timing::PassTime;
use crate::passes::ao::AoParams;
use crate::profile::{ProfileChoice, Tier};
pub use crate::rig::run::{plan, run, RunComparison, RunOptions, RunPlan, RunSummary};
use crate::scene::{AoMethod, Scene, Size};
use crate::webgl1::precision::PrecisionSwitch;
use crate::webgl2::tier::Webgl2Tier;
use crate::webgpu::tier::WebgpuTier;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// A built-in scene (showcase, blob, blob-ao, hall), a scene TOML file or an OBJ mesh
    /// (framed automatically; --tess and --ao give it its needs). Without it: showcase.
    #[arg(long, value_parser = Scene::resolve)]
    pub scene: Option<Scene>,
    /// The profiles to render under.
    #[arg(long, value_enum, default_value_t = RunOptions::default().profile)]
    pub profile: ProfileChoice,
    /// WebGL 1 tier: min, desktop, mobile, or a tier TOML file.
    #[arg(long, default_value = "desktop", value_parser = args::webgl1_tier)]
    pub tier: Tier,
    /// WebGL 2 tier (with --profile webgl2 or all): desktop, min, or a tier TOML file
    /// (tiers/webgl2/).
    #[arg(long, default_value = "desktop", value_parser = args::webgl2_tier)]
    pub webgl2_tier: Webgl2Tier,
    /// WebGPU tier (with --profile webgpu or all): default (the WebGPU specification's
    /// default limits), or a tier TOML file (tiers/webgpu/).
    #[arg(long, default_value = "default", value_parser = args::webgpu_tier)]
    pub webgpu_tier: WebgpuTier,
    /// Output size WxH (default: the scene's, 1920x1080 for built-ins).
    #[arg(long, value_name = "WxH")]
    pub size: Option<Size>,
    /// Output folder; replaced whole only when the run succeeds.
    #[arg(long, default_value = crate::rig::run::DEFAULT_OUT)]
    pub out: PathBuf,
    #[command(flatten)]
    pub frames: FrameArgs,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Tessellation level L (webgl1 CPU lattice, 0-8); gl4 renders the hardware level of
    /// nearest triangle count. Default: the scene's highest level.
    #[arg(long)]
    pub tess: Option<u32>,
    /// AO methods, comma-separated. Default: the scene's [needs] ao.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub ao: Option<Vec<AoMethod>>,
    #[command(flatten)]
    pub truth: TruthArgs,
    /// Print run.json to stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Record the WebGL calls of the webgl1 profile (through the WebGL 1 gate) or of the webgl2
    /// profile (set-up and the first frame, with the emulator's read-back at each pass's end) as
    /// <out>/trace/, for `portloss browser-check`; the run has one of them.
    #[arg(long)]
    pub trace: bool,
    /// How the webgl1 profile computes floats: `tier` (the tier's precision formats, fp16 where
    /// they say so) or `fp32` (every qualifier fp32, to compare the tier's API path alone).
    #[arg(long, value_enum, default_value_t = RunOptions::default().precision)]
    pub precision: PrecisionSwitch,
    /// Reproduce one of the thesis' faults (repeatable; `all` for every one): doubled-passes,
    /// radius-x4, flipped-view-ray, floor-for-round, reinterleave-off-by-two,
    /// linear-packed-depth, index-wrap, vvtvn-split, quadratic-edge-search (docs/DESIGN.md §5;
    /// each changes only what it names, on the profile the thesis had it on).
    #[arg(long = "thesis-fault", value_name = "NAME", value_parser = ThesisFaults::parse_arg)]
    pub thesis_faults: Vec<ThesisFaults>,
}

impl RunArgs {
    /// `run`'s flags as parsed from `argv` (flags only, no command name).
    pub fn parse_flags(argv: &[&str]) -> Result<RunArgs, clap::Error> {
        args::args_from(argv)
    }

    /// The run these flags ask for (the AO parameters are the library's defaults: they are not
    /// on the command line).
    pub fn options(&self) -> RunOptions {
        RunOptions {
            scene: self.scene.clone(),
            profile: self.profile,
            tier: self.tier.clone(),
            webgl2_tier: self.webgl2_tier.clone(),
            webgpu_tier: self.webgpu_tier.clone(),
            size: self.size,
            out: self.out.clone(),
            frames: self.frames.options(),
            quiet: self.quiet,
            tess: self.tess,
            ao: self.ao.clone(),
            truth: self.truth.options(),
            trace: self.trace,
            precision: self.precision,
            thesis_faults: self.thesis_faults.clone(),
            ao_params: AoParams::default(),
        }
    }
}

pub fn execute(args: &RunArgs) -> Result<ExitCode> {
    let summary = run(&args.options())?;
    if args.json {
        let record = summary.out.join("run.json");
        let text = std::fs::read_to_string(&record)
            .with_context(|| format!("cannot read {}", record.display()))?;
        println!("{}", text.trim_end());
        eprintln!("portloss: wrote {}", summary.out.display());
    } else {
        print_summary(&summary);
    }
    Ok(ExitCode::SUCCESS)
}

/// The occlusion figures of one method against the on-screen truth, on one line.
fn occlusion_line(o: &OcclusionFigures) -> Option<String> {
    let all = find(&o.vs_truth_onscreen, "all")?;
    let agree = find(&o.vs_truth_onscreen, "agree")?;
    let sampling = o
        .vs_converged
        .as_deref()
        .and_then(|v| find(v, "all"))
        .map(|e| format!("; vs its converged estimate MAE {:.4}", e.mae))
        .unwrap_or_default();
    Some(format!(
        "occlusion before the blur vs on-screen truth: bias {:+.4}, MAE {:.4}; {} % found where \
         the truths agree{sampling}",
        all.bias,
        all.mae,
        agree.share_percent()
    ))
}

fn print_summary(summary: &RunSummary) {
    let medians = |times: &[PassTime]| {
        times
            .iter()
            .map(|t| format!("{} {:.2} ms", t.pass, t.median_ms))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (pi, p) in summary.profiles.iter().enumerate() {
        let total: f64 = p.times.iter().map(|t| t.median_ms).sum();
        println!(
            "{:<7} {:>9.2} ms/frame (medians: {})",
            p.under.profile(),
            total,
            medians(&p.times)
        );
        for (mi, m) in p.ao.iter().enumerate() {
            println!(
                "  {:<6} {:>9.2} ms AO (medians: {})",
                m.method,
                m.ao_median_ms(),
                medians(&m.times)
            );
            if let Some(line) = summary.ao[pi][mi]
                .occlusion
                .as_ref()
                .and_then(occlusion_line)
            {
                println!("         {line}");
            }
        }
    }
    if let Some(t) = &summary.truth {
        println!(
            "AO ground truth: {:.0} rays/pixel on average ({} pixels at the cap of {}), std error mean {:.4}, p99 {:.4}{} (metrics in run.json)",
            t.rays_mean,
            t.pixels_at_cap,
            t.max_rays,
            t.std_error_mean,
            t.std_error_p99,
            if t.from_cache { ", from the cache" } else { "" }
        );
    }
    for (profile, d) in &summary.final_diffs {
        let psnr = d
            .psnr_db
            .map(|p| format!("{p:.2} dB"))
            .unwrap_or_else(|| "identical".into());
        println!(
            "final image {profile} vs gl4: RMSE {:.5}, PSNR {psnr}, max abs {:.4} ({} of {} pixels differ), NaN/Inf {} / {}",
            d.rmse, d.max_abs, d.pixels_differing, d.pixels, d.nonfinite_a, d.nonfinite_b
        );
    }
    println!("wrote {}", summary.out.display());
}
