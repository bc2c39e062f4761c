//! `portloss run`: one scene through the same pipeline under each profile, then the difference
//! ([`crate::rig::run`] does the work); this file prints what the run found.

use crate::measure::ao::{find, OcclusionFigures};
use crate::measure::timing::PassTime;
pub use crate::rig::run::{compare, plan, run, RunArgs, RunComparison, RunPlan, RunSummary};
use anyhow::{Context, Result};
use std::process::ExitCode;

pub fn execute(args: &RunArgs) -> Result<ExitCode> {
    let summary = run(args)?;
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
