//! The `portloss` command line.

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};
use portloss::profile::ProfileKind;
use portloss::run::{RunOptions, DEFAULT_SCENE};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "portloss",
    version,
    about = "Render one pipeline under desktop GL 4.5 and an emulated WebGL 1, and report what the port costs"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene under both profiles and write images, a side-by-side and run.json.
    Run {
        /// A built-in scene (blob, blob-ao, hall) or a scene TOML file.
        #[arg(long, default_value = DEFAULT_SCENE)]
        scene: String,
        /// gl4, webgl1 or both.
        #[arg(long, default_value = "both")]
        profile: String,
        /// WebGL 1 tier: min, desktop, mobile, or a tier TOML file.
        #[arg(long, default_value = "desktop")]
        tier: String,
        /// Output size WxH (default: the scene's, 1920x1080 for built-ins).
        #[arg(long)]
        size: Option<String>,
        /// Output folder; replaced whole only when the run succeeds.
        #[arg(long, default_value = "portloss-out")]
        out: PathBuf,
        /// Measured frames (the median is reported).
        #[arg(long, default_value_t = 5)]
        frames: usize,
        /// Frames rendered before measuring.
        #[arg(long, default_value_t = 2)]
        warmup: usize,
        /// No progress lines on stderr.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate GLSL ES 1.00 shaders as a WebGL 1 page would (exit 1 if any is rejected).
    Check {
        /// Shader files; the stage comes from .vert / .frag unless --stage is given.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        #[arg(long)]
        stage: Option<String>,
        #[arg(long, default_value = "min")]
        tier: String,
        /// Grant and enable an extension, as getExtension(NAME) would. Repeatable.
        #[arg(long = "ext")]
        ext: Vec<String>,
    },
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let Some((w, h)) = s.split_once(['x', 'X']) else {
        bail!("--size '{s}': expected WxH, e.g. 1920x1080");
    };
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| anyhow::anyhow!("--size '{s}': '{v}' is not a whole number"))
    };
    Ok((parse(w)?, parse(h)?))
}

fn parse_profiles(s: &str) -> Result<Vec<ProfileKind>> {
    Ok(match s {
        "both" => vec![ProfileKind::Gl4, ProfileKind::Webgl1],
        "gl4" => vec![ProfileKind::Gl4],
        "webgl1" => vec![ProfileKind::Webgl1],
        other => bail!("--profile '{other}': use gl4, webgl1 or both"),
    })
}

fn real_main() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            profile,
            tier,
            size,
            out,
            frames,
            warmup,
            quiet,
        } => {
            let opts = RunOptions {
                scene,
                profiles: parse_profiles(&profile)?,
                tier,
                size: size.as_deref().map(parse_size).transpose()?,
                out,
                warmup_frames: warmup,
                frames,
                progress: !quiet,
            };
            let summary = portloss::run::run(&opts)?;
            for p in &summary.profiles {
                let total: f64 = p.times.iter().map(|t| t.median_ms).sum();
                let passes: Vec<String> = p
                    .times
                    .iter()
                    .map(|t| format!("{} {:.2} ms", t.pass, t.median_ms))
                    .collect();
                println!(
                    "{:<7} {:>9.2} ms/frame (medians: {})",
                    p.profile.name(),
                    total,
                    passes.join(", ")
                );
            }
            if let Some(d) = &summary.final_diff {
                let psnr = d
                    .psnr_db
                    .map(|p| format!("{p:.2} dB"))
                    .unwrap_or_else(|| "identical".into());
                println!(
                    "final image webgl1 vs gl4: RMSE {:.5}, PSNR {psnr}, max abs {:.4} ({} of {} pixels differ), NaN/Inf {} / {}",
                    d.rmse, d.max_abs, d.pixels_differing, d.pixels, d.nonfinite_a, d.nonfinite_b
                );
            }
            println!("wrote {}", summary.out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Check {
            files,
            stage,
            tier,
            ext,
        } => {
            let stage = stage
                .as_deref()
                .map(portloss::check::parse_stage)
                .transpose()?;
            let tier = portloss::check::parse_tier(&tier)?;
            let exts = ext
                .iter()
                .map(|e| portloss::check::parse_extension(e))
                .collect::<Result<Vec<_>>>()?;
            let all_ok =
                portloss::check::check_files(&files, stage, &tier, &exts, &mut std::io::stdout())?;
            Ok(if all_ok {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
    }
}

fn main() -> ExitCode {
    match real_main() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("portloss: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
