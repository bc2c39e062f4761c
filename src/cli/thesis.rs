//! `portloss thesis [--out DIR]`: the 2017 thesis' Chapter 5 reproduced into one folder
//! ([`crate::thesis`] does the work): `thesis.html` (one self-contained page), `thesis.json`,
//! the grid's images and every scene's runs with their own reports.

use super::args;
use crate::rig::frames::FrameOptions;
use crate::rig::Progress;
use crate::scene::Size;
use crate::thesis::{self, ThesisOptions, ThesisRecord};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct ThesisArgs {
    /// Output folder; replaced whole only when the reproduction succeeds.
    #[arg(long, default_value = "portloss-thesis")]
    pub out: PathBuf,
    /// The folder of the thesis' scene files (suzanne.toml, suzanne-tess.toml, sibenik.toml;
    /// without sibenik.obj there the built-in hall stands in for the church).
    #[arg(long, default_value = "assets")]
    pub assets: PathBuf,
    /// The grid's size (the thesis': 1920x1080).
    #[arg(long, value_name = "WxH", default_value = "1920x1080")]
    pub size: Size,
    /// Size of the copies search (Tables 4/6; each count needs a dozen timed frames).
    #[arg(long, value_name = "WxH", default_value = "960x540")]
    pub budget_size: Size,
    /// Size of the fault runs (11 fault sets a scene, webgl1 at the min tier, whose emulated fp16 is
    /// slow on a CPU rasterizer).
    #[arg(long, value_name = "WxH", default_value = "480x270")]
    pub fault_size: Size,
    #[command(flatten)]
    pub frames: args::FrameArgs,
    /// Measured frames of each copies measurement (after one warm-up frame).
    #[arg(long, default_value_t = 2)]
    pub budget_frames: usize,
    #[command(flatten)]
    pub truth: args::TruthArgs,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Print thesis.json to stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
}

pub fn execute(args: &ThesisArgs) -> Result<ExitCode> {
    args.frames.options().validate()?;
    let budget_frames = FrameOptions {
        frames: args.budget_frames,
        warmup: 1,
    };
    budget_frames.validate()?;
    let (out, record) = thesis::reproduce(&ThesisOptions {
        out: args.out.clone(),
        assets: args.assets.clone(),
        size: args.size,
        budget_size: args.budget_size,
        fault_size: args.fault_size,
        frames: args.frames.options(),
        budget_frames,
        truth: args.truth.options(),
        progress: Progress { on: !args.quiet },
    })?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&record)?);
    } else {
        print_summary(&record);
    }
    println!("wrote {}", thesis::page_path(&out).display());
    Ok(ExitCode::SUCCESS)
}

fn print_summary(record: &ThesisRecord) {
    println!(
        "{:<14} {:<18} {:<6} {:>9} {:>8} {:>10} {:>10} {:>10}",
        "scene", "profile", "method", "frame ms", "AO ms", "FLIP/truth", "occ MAE", "FLIP/gl4"
    );
    let n = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |x| format!("{x:.d$}"));
    for c in &record.cells {
        println!(
            "{:<14} {:<18} {:<6} {:>9.1} {:>8.1} {:>10} {:>10} {:>10}",
            c.scene,
            c.profile,
            c.method.name(),
            c.frame_ms,
            c.ao_ms,
            n(c.flip_vs_truth, 4),
            n(c.occlusion_mae, 4),
            n(c.flip_vs_gl4, 4)
        );
    }
    for claim in &record.claims {
        println!("claim: {} — {}", claim.claim, claim.verdict);
    }
}
