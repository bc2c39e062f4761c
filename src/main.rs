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
        /// Tessellation level L (webgl1 CPU lattice, 0-8); gl4 renders the hardware level of
        /// nearest triangle count. Default: the scene's highest level.
        #[arg(long)]
        tess: Option<u32>,
        /// AO methods, comma-separated (ssao, hbao, hbao+). Default: the scene's [needs] ao.
        #[arg(long, value_delimiter = ',')]
        ao: Option<Vec<String>>,
        #[command(flatten)]
        truth: TruthArgs,
    },
    /// Sweep an AO method's quality parameter under gl4 and webgl1: sweep.csv and sweep.json,
    /// one row per configuration and profile, AO time against error with the Pareto front.
    Sweep {
        /// ssao (samples 8/16/32/64), hbao or hbao+ (directions x steps 4x4, 8x4, 8x8, 16x8).
        #[arg(long)]
        ao: String,
        /// WebGL 1 tier (repeatable): min, desktop, mobile, or a tier TOML file.
        #[arg(long = "tier")]
        tier: Vec<String>,
        /// A built-in scene or a scene TOML file.
        #[arg(long, default_value = "hall")]
        scene: String,
        /// Output size WxH (default: the scene's).
        #[arg(long)]
        size: Option<String>,
        /// Output folder; replaced whole only when the sweep succeeds.
        #[arg(long, default_value = "portloss-sweep")]
        out: PathBuf,
        #[arg(long, default_value_t = 5)]
        frames: usize,
        #[arg(long, default_value_t = 2)]
        warmup: usize,
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        truth: TruthArgs,
    },
    /// PN tessellation accuracy against cost: one row per profile, mode and level.
    Tess {
        /// A built-in scene or scene TOML file (its mesh and camera).
        #[arg(long, conflicts_with = "mesh")]
        scene: Option<String>,
        /// An OBJ file, welded and given area-weighted normals as PN needs.
        #[arg(long)]
        mesh: Option<PathBuf>,
        /// Levels (repeatable). Default: webgl1 0-3, gl4 1,2,3,4,6,8,16.
        #[arg(long = "level")]
        level: Vec<f32>,
        #[arg(long, default_value = "both")]
        profile: String,
        /// webgl1 path: oneshot (CPU, the original patch; default), recursive (CPU, the thesis'
        /// re-fit) or vertex-shader (the original patch evaluated in the WebGL 1 vertex shader).
        #[arg(long = "tess-mode", default_value = "oneshot")]
        tess_mode: String,
        /// gl4 spacing: equal, fractional-odd, fractional-even.
        #[arg(long, default_value = "equal")]
        spacing: String,
        #[arg(long, default_value = "desktop")]
        tier: String,
        #[arg(long, default_value = "1280x720")]
        size: String,
        #[arg(long, default_value_t = 5)]
        frames: usize,
        /// Print the rows as a JSON array instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Benchmarks. `bench tess`: CPU PN tessellation (blob, and suzanne and sibenik from
    /// --assets when present) at levels 1-3, single-threaded and on all cores, against the time
    /// to write the same bytes (the memory-write floor). `bench ao`: per-pass times of SSAO, HBAO
    /// and HBAO+ at the default parameters under gl4 and webgl1 (tiers desktop and min unless
    /// --tier), on `hall` at 1920x1080 unless --scene / --size, with the ratios HBAO+/HBAO and
    /// webgl1/gl4; also writes bench-ao.json to --out.
    Bench {
        /// What to benchmark: tess or ao.
        #[arg(value_parser = ["tess", "ao"])]
        what: String,
        /// tess: folder with suzanne.obj and sibenik.obj (skipped with a message when absent).
        #[arg(long, default_value = "../shared/assets")]
        assets: PathBuf,
        /// tess: levels (repeatable; default 1, 2, 3).
        #[arg(long = "level")]
        level: Vec<u32>,
        /// tess: timed runs per row (the median is reported).
        #[arg(long, default_value_t = 21)]
        runs: usize,
        /// Untimed runs (tess, default 3) or frames per block (ao, default 1) before timing.
        #[arg(long)]
        warmup: Option<usize>,
        /// tess: print the rows as a JSON array instead of a table.
        #[arg(long)]
        json: bool,
        /// ao: a built-in scene or a scene TOML file.
        #[arg(long, default_value = "hall")]
        scene: String,
        /// ao: output size WxH.
        #[arg(long, default_value = "1920x1080")]
        size: String,
        /// ao: WebGL 1 tier (repeatable; default desktop and min).
        #[arg(long = "tier")]
        tier: Vec<String>,
        /// ao: timed frames per (profile, method) and round.
        #[arg(long, default_value_t = 3)]
        frames: usize,
        /// ao: rounds over every (profile, method); medians are over all rounds' frames.
        #[arg(long, default_value_t = 3)]
        rounds: usize,
        /// ao: folder for bench-ao.json; replaced whole only when the benchmark succeeds.
        #[arg(long, default_value = "portloss-bench")]
        out: PathBuf,
        /// ao: no progress lines on stderr.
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

/// The AO ground truth's options, shared by run and sweep.
#[derive(clap::Args)]
struct TruthArgs {
    /// Rays per pixel of the AO ground truth.
    #[arg(long = "truth-rays", default_value_t = portloss::truth::DEFAULT_RAYS_PER_PIXEL)]
    truth_rays: u32,
    /// Skip the AO ground truth (no metrics against it).
    #[arg(long = "no-truth")]
    no_truth: bool,
    /// Ground-truth cache folder. Default: $XDG_CACHE_HOME/portloss if set, else
    /// .portloss-cache beside the output folder.
    #[arg(long = "cache-dir")]
    cache_dir: Option<PathBuf>,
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
            tess,
            ao,
            truth,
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
                tess_level: tess,
                ao,
                truth_rays: truth.truth_rays,
                truth: !truth.no_truth,
                cache_dir: truth.cache_dir,
                ..RunOptions::default()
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
                for m in &p.ao {
                    let passes: Vec<String> = m
                        .times
                        .iter()
                        .map(|t| format!("{} {:.2} ms", t.pass, t.median_ms))
                        .collect();
                    println!(
                        "  {:<6} {:>9.2} ms AO (medians: {})",
                        m.method,
                        m.ao_median_ms(),
                        passes.join(", ")
                    );
                }
            }
            if let Some(t) = &summary.truth {
                println!(
                    "AO ground truth: {} rays/pixel, std error mean {:.4}, p99 {:.4}{} (metrics in run.json)",
                    t.rays_per_pixel,
                    t.std_error_mean,
                    t.std_error_p99,
                    if t.from_cache { ", from the cache" } else { "" }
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
        Command::Sweep {
            ao,
            tier,
            scene,
            size,
            out,
            frames,
            warmup,
            quiet,
            truth,
        } => {
            let opts = portloss::sweep::SweepOptions {
                scene,
                method: ao,
                tiers: if tier.is_empty() {
                    vec!["desktop".into()]
                } else {
                    tier
                },
                size: size.as_deref().map(parse_size).transpose()?,
                out,
                warmup_frames: warmup,
                frames,
                truth_rays: truth.truth_rays,
                truth: !truth.no_truth,
                cache_dir: truth.cache_dir,
                progress: !quiet,
                ..portloss::sweep::SweepOptions::default()
            };
            let summary = portloss::sweep::sweep(&opts)?;
            print!("{}", portloss::sweep::format_table(&summary.rows));
            println!("wrote {}", summary.out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Tess {
            scene,
            mesh,
            level,
            profile,
            tess_mode,
            spacing,
            tier,
            size,
            frames,
            json,
        } => {
            let scene = match (scene, mesh) {
                (_, Some(path)) => portloss::scene::Scene::for_tessellating_obj(&path)?,
                (Some(name), None) => portloss::scene::Scene::resolve(&name)?,
                (None, None) => portloss::scene::Scene::resolve(DEFAULT_SCENE)?,
            };
            let prepared = scene.load_mesh()?;
            let (mode, vertex_shader) = match tess_mode.as_str() {
                "oneshot" => (portloss::tess::TessMode::OneShot, false),
                "recursive" => (portloss::tess::TessMode::Recursive, false),
                "vertex-shader" => (portloss::tess::TessMode::OneShot, true),
                other => bail!("--tess-mode '{other}': use oneshot, recursive or vertex-shader"),
            };
            let spacing = match spacing.as_str() {
                "equal" => portloss::render::Spacing::EqualSpacing,
                "fractional-odd" => portloss::render::Spacing::FractionalOdd,
                "fractional-even" => portloss::render::Spacing::FractionalEven,
                other => bail!("--spacing '{other}': use equal, fractional-odd or fractional-even"),
            };
            let opts = portloss::tess_table::TessTableOptions {
                profiles: parse_profiles(&profile)?,
                mode,
                vertex_shader,
                levels: (!level.is_empty()).then_some(level),
                spacing,
                tier: portloss::profile::Tier::resolve(&tier)?,
                size: parse_size(&size)?,
                frames,
            };
            let rows = portloss::tess_table::tess_table(&prepared.mesh, &prepared.camera, &opts)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&rows)?);
            } else {
                eprintln!(
                    "portloss: {} ({} triangles); errors relative to the bounding-box diagonal; times are medians of {frames} frames at {size}",
                    prepared.source,
                    prepared.mesh.triangle_count()
                );
                print!("{}", portloss::tess_table::format_table(&rows));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
            what,
            assets,
            level,
            runs,
            warmup,
            json,
            scene,
            size,
            tier,
            frames,
            rounds,
            out,
            quiet,
        } => {
            if what == "ao" {
                let opts = portloss::ao_bench::BenchAoOptions {
                    scene,
                    size: Some(parse_size(&size)?),
                    tiers: if tier.is_empty() {
                        vec!["desktop".into(), "min".into()]
                    } else {
                        tier
                    },
                    warmup_frames: warmup.unwrap_or(1),
                    frames,
                    rounds,
                    progress: !quiet,
                    ..Default::default()
                };
                let report = portloss::ao_bench::bench_ao(&opts)?;
                print!("{}", portloss::ao_bench::format_bench_ao(&report));
                let staged = portloss::output::StagedDir::new(&out)?;
                staged.write(
                    "bench-ao.json",
                    serde_json::to_string_pretty(&report)?.as_bytes(),
                )?;
                println!("wrote {}", staged.commit()?.display());
                return Ok(ExitCode::SUCCESS);
            }
            let warmup = warmup.unwrap_or(3);
            use portloss::tess::bench;
            let (meshes, skipped) = bench::standard_meshes(&assets);
            for s in &skipped {
                eprintln!("portloss: {s}");
            }
            let cfg = bench::BenchConfig {
                levels: if level.is_empty() {
                    vec![1, 2, 3]
                } else {
                    level
                },
                threads: vec![1, 0],
                runs,
                warmup,
                mode: portloss::tess::TessMode::OneShot,
            };
            let refs: Vec<(&str, &portloss::scene::Mesh)> =
                meshes.iter().map(|(l, m)| (l.as_str(), m)).collect();
            let rows = bench::bench_tess(&refs, &cfg)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&rows)?);
            } else {
                eprintln!(
                    "portloss: one-shot CPU tessellation, medians of {runs} runs after {warmup} warm-up; \
                     time = whole job from the mesh, eval = evaluation of a prepared mesh, floor = \
                     writing the same bytes with the same threads interleaved with the job, ratio = time / floor, \
                     hot = the fill repeated on its own (cache-resident when it fits); {} cores",
                    portloss::tess::cpu::resolve_threads(0)
                );
                print!("{}", bench::format_bench_table(&rows));
                for line in bench::target_lines(&rows) {
                    println!("{line}");
                }
            }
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
