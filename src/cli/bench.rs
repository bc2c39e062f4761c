//! `portloss bench`, a group of benchmarks: `bench tess` (CPU PN tessellation throughput against
//! the memory-write floor, [`crate::tess::bench`]), `bench ao` (per-pass times of SSAO, HBAO
//! and HBAO+ at the default parameters under gl4 and webgl1, each tier asked for (webgl2 and
//! webgpu with their tier flags), with the ratios HBAO+/HBAO and profile/gl4, and each web
//! profile's AO image's port loss against gl4's) and
//! `bench exec` (the gate's cost per call and per frame, [`crate::exec::bench`]) and
//! `bench truth` (the AO ground truth's rays through obvhs, Embree and the whole estimator,
//! [`crate::truth::bench`]).
//!
//! `bench ao` sets every profile's context, G-buffer and mesh up once; then it runs `rounds`
//! rounds, each timing every (profile, method) pair for `frames` frames after `warmup` untimed
//! ones. A row's figures are medians over all its frames of all rounds. The rounds are there
//! because this machine is shared: a slow minute then lands on every row rather than on
//! whichever ran during it, so the ratios stay comparable.

use super::args;
use crate::measure::metrics::ErrorMetrics;
use crate::measure::timing::{self, frame_median, merge_rounds, PassTime};
use crate::measure::{AoComparison, AoOutputs, AoReferences};
use crate::output::StagedDir;
use crate::passes::ao::AoParams;
use crate::passes::PassId;
use crate::profile::{ProfileKind, Tier};
use crate::rig::frames::{self, AoTiming, FrameOptions};
use crate::rig::scene::{DrawnScene, SceneSetup};
use crate::rig::{OpenOptions, Progress, Rig, Under};
use crate::scene::{AoMethod, Scene, Size};
use crate::tess::bench;
use crate::webgl1::precision::PrecisionSwitch;
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchCommand,
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum BenchCommand {
    /// CPU PN tessellation (blob, and suzanne and sibenik from --assets when present) at levels
    /// 1-3, single-threaded and on all cores, against the time to write the same bytes (the
    /// memory-write floor).
    Tess(BenchTessArgs),
    /// Per-pass times of SSAO, HBAO and HBAO+ at the default parameters under gl4 and webgl1
    /// (tiers desktop and min unless --tier; webgl2, webgpu with --webgl2-tier, --webgpu-tier),
    /// on `hall` at 1920x1080 unless --scene / --size, with the ratios HBAO+/HBAO and
    /// profile/gl4 and the port loss against gl4; also writes bench-ao.json to --out.
    Ao(Box<BenchAoArgs>),
    /// The AO ground truth's rays (from the CPU G-buffer of --scene at --size) traced through
    /// obvhs's CWBVH, through Embree 3 and through the whole truth estimator, interleaved round
    /// by round: medians of rays/s, the ratios, and whether obvhs and Embree found the same hits.
    Truth(BenchTruthArgs),
    /// What `portloss exec`'s gate costs: ns per call of state calls, uniforms, vertex set-up,
    /// draws and glGetError (a small GLES 2 program of portloss's, compiled with cc, timing
    /// itself natively and under exec), and es2gears_x11's frame time natively and under exec,
    /// in alternating rounds.
    Exec(BenchExecArgs),
}

#[derive(Debug, Clone, clap::Args)]
pub struct BenchExecArgs {
    /// WebGL 1 tier of the gated runs.
    #[arg(long, default_value = "desktop", value_parser = crate::cli::exec::tier_name)]
    pub tier: String,
    /// Rounds, each native then gated.
    #[arg(long, default_value_t = 3)]
    pub rounds: usize,
    /// es2gears' 5-second rate windows per run, after its first (start-up) one.
    #[arg(long, default_value_t = 2)]
    pub windows: usize,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, clap::Args)]
pub struct BenchTruthArgs {
    /// A built-in scene, a scene TOML file or an OBJ mesh.
    #[arg(long, default_value = "hall", value_parser = Scene::resolve)]
    pub scene: Scene,
    /// G-buffer size WxH.
    #[arg(long, default_value = "640x360", value_name = "WxH")]
    pub size: Size,
    /// Rays per covered pixel (a multiple of 16). Default: the least an adaptive truth pixel
    /// gets (256, `MIN_RAYS`); fewer would weigh the per-pixel set-up more than any truth does.
    #[arg(long, default_value_t = crate::truth::MIN_RAYS)]
    pub rays: u32,
    /// Rounds over the three; medians are over rounds.
    #[arg(long, default_value_t = 5)]
    pub rounds: usize,
    /// Threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, clap::Args)]
pub struct BenchTessArgs {
    /// Folder with suzanne.obj and sibenik.obj (skipped with a message when absent; Suzanne
    /// ships in assets/, Sibenik does not: assets/README.md).
    #[arg(long, default_value = "assets")]
    pub assets: PathBuf,
    /// Levels (repeatable).
    #[arg(long = "level", default_values_t = [1, 2, 3])]
    pub level: Vec<u32>,
    /// Timed runs per row (the median is reported).
    #[arg(long, default_value_t = 21)]
    pub runs: usize,
    /// Untimed runs before timing.
    #[arg(long, default_value_t = 3)]
    pub warmup: usize,
    /// Print the rows as a JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, clap::Args)]
pub struct BenchAoArgs {
    /// A built-in scene, a scene TOML file or an OBJ mesh.
    #[arg(long, default_value = "hall", value_parser = Scene::resolve)]
    pub scene: Scene,
    /// Output size WxH.
    #[arg(long, default_value = "1920x1080", value_name = "WxH")]
    pub size: Size,
    /// WebGL 1 tier (repeatable): min, desktop, mobile, or a tier TOML file.
    #[arg(long, default_values = ["desktop", "min"], value_parser = args::webgl1_tier)]
    pub tier: Vec<Tier>,
    /// WebGL 2 tier (repeatable): desktop, or a tier TOML file. Adds webgl2 rows; none by default.
    #[arg(long, value_parser = args::webgl2_tier)]
    pub webgl2_tier: Vec<crate::webgl2::Webgl2Tier>,
    /// Time webgpu too, at this WebGPU tier (repeatable; `default`, or a tier TOML file).
    #[arg(long, value_parser = args::webgpu_tier)]
    pub webgpu_tier: Vec<crate::webgpu::tier::WebgpuTier>,
    /// How the webgl1 rows compute floats: `tier` (the tier's formats, fp16 where they say so)
    /// or `fp32` (every qualifier fp32: the tier's API path alone, without the emulated fp16).
    #[arg(long, value_enum, default_value_t = PrecisionSwitch::Tier)]
    pub precision: PrecisionSwitch,
    /// Timed frames per (profile, method) and round.
    #[arg(long, default_value_t = 3)]
    pub frames: usize,
    /// Rounds over every (profile, method); medians are over all rounds' frames.
    #[arg(long, default_value_t = 3)]
    pub rounds: usize,
    /// Untimed frames before each (profile, method) block.
    #[arg(long, default_value_t = 1)]
    pub warmup: usize,
    /// Folder for bench-ao.json; replaced whole only when the benchmark succeeds.
    #[arg(long, default_value = "portloss-bench")]
    pub out: PathBuf,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Print the report as JSON (as bench-ao.json has it) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The AO parameters of every method (not on the command line).
    #[arg(skip)]
    pub ao_params: AoParams,
}

impl Default for BenchAoArgs {
    /// The command line's defaults (`portloss bench ao` with no flags).
    fn default() -> Self {
        super::args::args_from(&[]).expect("bench ao's defaults parse")
    }
}

/// One method under one profile (and tier): per-pass medians over every timed frame.
#[derive(Debug, Clone, Serialize)]
pub struct BenchAoRow {
    pub method: AoMethod,
    pub profile: ProfileKind,
    /// The webgl1 tier; None (JSON null, "-" in the table) for gl4.
    pub tier: Option<String>,
    /// Median over frames of linearize-depth + method + blur + composite.
    pub ao_ms: f64,
    /// The AO image against gl4's of the same method (the port loss; webgl1 rows).
    pub vs_gl4: Option<ErrorMetrics>,
    pub passes: Vec<PassTime>,
}

/// A ratio of two rows' `ao_ms`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchAoRatio {
    /// "hbao+/hbao" (same profile and tier) or "PROFILE/gl4", e.g. "webgl1/gl4" (same method).
    pub ratio: String,
    pub method: AoMethod,
    pub profile: ProfileKind,
    pub tier: Option<String>,
    pub value: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct BenchAoReport {
    pub scene: String,
    pub size: [u32; 2],
    pub clock: &'static str,
    pub warmup_frames: usize,
    pub frames: usize,
    pub rounds: usize,
    /// The webgl1 rows' float model (`--precision`).
    pub precision: PrecisionSwitch,
    pub ao_params: AoParams,
    pub rows: Vec<BenchAoRow>,
    pub ratios: Vec<BenchAoRatio>,
}

pub fn execute(args: &BenchArgs) -> Result<ExitCode> {
    match &args.what {
        BenchCommand::Tess(a) => execute_tess(a),
        BenchCommand::Truth(a) => execute_truth(a),
        BenchCommand::Exec(a) => {
            let gears = crate::exec::bench::find_gears();
            let report = crate::exec::bench::bench_exec(&crate::exec::bench::BenchExecOptions {
                tier: a.tier.clone(),
                rounds: a.rounds,
                windows: a.windows,
                gears,
            })?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print!("{}", crate::exec::bench::format_report(&report));
            }
            Ok(ExitCode::SUCCESS)
        }
        BenchCommand::Ao(a) => {
            let report = bench_ao(a)?;
            let json = serde_json::to_string_pretty(&report)?;
            let staged = StagedDir::new(&a.out)?;
            staged.write("bench-ao.json", json.as_bytes())?;
            let out = staged.commit()?;
            if a.json {
                println!("{json}");
                eprintln!("portloss: wrote {}", out.display());
            } else {
                print!("{}", format_bench_ao(&report));
                println!("wrote {}", out.display());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn execute_tess(args: &BenchTessArgs) -> Result<ExitCode> {
    let (meshes, skipped) = bench::standard_meshes(&args.assets);
    for s in &skipped {
        eprintln!("portloss: {s}");
    }
    let cfg = bench::BenchConfig {
        levels: args.level.clone(),
        threads: vec![1, 0],
        runs: args.runs,
        warmup: args.warmup,
        mode: crate::tess::TessMode::OneShot,
    };
    let refs: Vec<(&str, &crate::scene::Mesh)> =
        meshes.iter().map(|(l, m)| (l.as_str(), m)).collect();
    let rows = bench::bench_tess(&refs, &cfg)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        eprintln!(
            "portloss: one-shot CPU tessellation, medians of {} runs after {} warm-up; \
             time = whole job from the mesh, eval = evaluation of a prepared mesh, floor = \
             writing the same bytes with the same threads interleaved with the job, ratio = time / floor, \
             hot = the fill repeated on its own (cache-resident when it fits); {} cores",
            args.runs,
            args.warmup,
            crate::tess::cpu::resolve_threads(0)
        );
        print!("{}", bench::format_bench_table(&rows));
        for line in bench::target_lines(&rows) {
            println!("{line}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn execute_truth(args: &BenchTruthArgs) -> Result<ExitCode> {
    let mut scene = args.scene.clone();
    scene.size = args.size.into();
    let setup = SceneSetup::new(scene)?;
    let (mesh, note) = setup.truth_mesh()?;
    let cfg = crate::truth::bench::TruthBenchConfig {
        rays_per_pixel: args.rays,
        rounds: args.rounds,
        threads: if args.threads == 0 {
            crate::truth::default_threads()
        } else {
            args.threads
        },
    };
    eprintln!("portloss: bench truth on `{}`: {note}", setup.scene.name);
    let report = crate::truth::bench::bench_truth(
        mesh.as_ref().unwrap_or(setup.mesh()),
        &setup.prepared.camera,
        setup.size(),
        &AoParams::default(),
        &cfg,
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", crate::truth::bench::format_report(&report));
    }
    Ok(ExitCode::SUCCESS)
}

/// One rig set up for timing: the scene drawn into its G-buffer; per method the per-round pass
/// times and the AO image (read in the first round).
struct Subject {
    rig: Rig,
    drawn: DrawnScene,
    times: Vec<Vec<Vec<PassTime>>>,
    ao: Vec<Vec<f32>>,
}

pub fn bench_ao(args: &BenchAoArgs) -> Result<BenchAoReport> {
    if args.frames == 0 || args.rounds == 0 {
        bail!("--frames and --rounds must be at least 1");
    }
    args.ao_params.validate()?;
    let progress = Progress { on: !args.quiet };
    let mut scene = args.scene.clone();
    scene.size = args.size.into();
    let setup = SceneSetup::new(scene)?;
    let mut subjects = Vec::new();
    let options = OpenOptions {
        precision: args.precision,
        ..OpenOptions::default()
    };
    for mut rig in Rig::open_all_with(
        Under::each(
            &ProfileKind::ALL,
            &args.tier,
            &args.webgl2_tier,
            &args.webgpu_tier,
        ),
        options,
    )? {
        let drawn = DrawnScene::new(&mut rig, &setup).with_context(|| rig.label())?;
        subjects.push(Subject {
            rig,
            drawn,
            times: vec![Vec::new(); AoMethod::ALL.len()],
            ao: vec![Vec::new(); AoMethod::ALL.len()],
        });
    }
    for round in 0..args.rounds {
        for s in &mut subjects {
            time_round(s, &setup, args, round, progress)?;
        }
    }
    let rows = rows(&setup, &args.ao_params, subjects)?;
    let ratios = ratios(&rows);
    let (width, height) = setup.size();
    Ok(BenchAoReport {
        scene: setup.scene.name.clone(),
        size: [width, height],
        clock: timing::CLOCK,
        warmup_frames: args.warmup,
        frames: args.frames,
        rounds: args.rounds,
        precision: args.precision,
        ao_params: args.ao_params,
        rows,
        ratios,
    })
}

/// One round on one subject: every method timed, its AO read back in the first round.
fn time_round(
    s: &mut Subject,
    setup: &SceneSetup,
    args: &BenchAoArgs,
    round: usize,
    progress: Progress,
) -> Result<()> {
    s.rig.make_current()?;
    let label = s.rig.label();
    let frame = setup.frame();
    for (i, &method) in AoMethod::ALL.iter().enumerate() {
        let timing = AoTiming {
            method,
            params: &args.ao_params,
            frames: FrameOptions {
                frames: args.frames,
                warmup: args.warmup,
            },
            read: round == 0,
        };
        let (ao, t) = frames::time_ao(s.rig.gpu(), &s.drawn.geometry, &frame, &timing)
            .with_context(|| format!("{label}: {method}"))?;
        progress.say(format!(
            "round {}/{}: {label} {method}: {:.2} ms",
            round + 1,
            args.rounds,
            frame_median(&t)
        ));
        s.times[i].push(t);
        if let Some(ao) = ao {
            s.ao[i] = ao.blurred;
        }
    }
    Ok(())
}

/// One row per subject and method, rounds merged; webgl1 rows compared with gl4's AO.
fn rows(setup: &SceneSetup, params: &AoParams, subjects: Vec<Subject>) -> Result<Vec<BenchAoRow>> {
    let (width, height) = setup.size();
    let gl4_ao = subjects
        .iter()
        .find(|s| s.rig.profile().is_reference())
        .map(|s| s.ao.clone());
    let mut rows = Vec::new();
    for mut s in subjects {
        for (i, &method) in AoMethod::ALL.iter().enumerate() {
            let passes = merge_rounds(&s.times[i]);
            let is_gl4 = s.rig.profile().is_reference();
            let refs = AoReferences {
                width,
                height,
                intensity: params.intensity,
                gl4: gl4_ao.as_ref().filter(|_| !is_gl4).map(|g| g[i].as_slice()),
                truth: None,
                converged: None,
            };
            let outputs = AoOutputs {
                raw: &s.ao[i],
                blurred: &s.ao[i],
                final_image: None,
            };
            rows.push(BenchAoRow {
                method,
                profile: s.rig.profile(),
                tier: s.rig.under().tier_name(),
                ao_ms: frame_median(&passes),
                vs_gl4: AoComparison::new(&outputs, &refs)?.vs_gl4,
                passes,
            });
        }
        s.rig.make_current()?;
        s.drawn.delete(s.rig.gpu());
    }
    Ok(rows)
}

/// HBAO+/HBAO per profile and tier; PROFILE/gl4 (webgl1/gl4, webgl2/gl4) per tier and method.
fn ratios(rows: &[BenchAoRow]) -> Vec<BenchAoRatio> {
    let find = |m: AoMethod, p: ProfileKind, t: &Option<String>| {
        rows.iter()
            .find(|r| r.method == m && r.profile == p && &r.tier == t)
            .map(|r| r.ao_ms)
    };
    let mut groups: Vec<(ProfileKind, Option<String>)> = Vec::new();
    for r in rows {
        if !groups.contains(&(r.profile, r.tier.clone())) {
            groups.push((r.profile, r.tier.clone()));
        }
    }
    let mut out = Vec::new();
    for (p, t) in &groups {
        if let (Some(a), Some(b)) = (find(AoMethod::HbaoPlus, *p, t), find(AoMethod::Hbao, *p, t)) {
            out.push(BenchAoRatio {
                ratio: "hbao+/hbao".into(),
                method: AoMethod::HbaoPlus,
                profile: *p,
                tier: t.clone(),
                value: a / b,
            });
        }
    }
    for (p, t) in groups.iter().filter(|(p, _)| !p.is_reference()) {
        for m in AoMethod::ALL {
            if let (Some(a), Some(b)) = (find(m, *p, t), find(m, crate::profile::REFERENCE, &None))
            {
                out.push(BenchAoRatio {
                    ratio: format!("{p}/gl4"),
                    method: m,
                    profile: *p,
                    tier: t.clone(),
                    value: a / b,
                });
            }
        }
    }
    out
}

/// [`bench_ao`]'s report as a printed table.
pub fn format_bench_ao(report: &BenchAoReport) -> String {
    let tier = |t: &Option<String>| t.clone().unwrap_or_else(|| "-".into());
    let mut s = format!(
        "AO passes on `{}` at {}x{}: medians of {} frames ({} rounds of {}, each after {} warm-up)\n",
        report.scene,
        report.size[0],
        report.size[1],
        report.rounds * report.frames,
        report.rounds,
        report.frames,
        report.warmup_frames
    );
    if report.precision == PrecisionSwitch::Fp32 {
        s.push_str(
            "webgl1 rows at --precision fp32: every qualifier fp32, the tier's fp16 not emulated\n",
        );
    }
    s.push_str(&format!(
        "{:<6} {:<7} {:<8} {:>9} {:>10} {:>9} {:>9} {:>10} {:>11}\n",
        "method",
        "profile",
        "tier",
        "AO ms",
        "linearize",
        "method",
        "blur",
        "composite",
        "FLIP v gl4"
    ));
    for r in &report.rows {
        let pass = |id: PassId| {
            r.passes
                .iter()
                .find(|t| t.pass == id)
                .map(|t| format!("{:.2}", t.median_ms))
                .unwrap_or_default()
        };
        s.push_str(&format!(
            "{:<6} {:<7} {:<8} {:>9.2} {:>10} {:>9} {:>9} {:>10} {:>11}\n",
            r.method,
            r.profile,
            tier(&r.tier),
            r.ao_ms,
            pass(PassId::LinearizeDepth),
            pass(PassId::from(r.method)),
            pass(PassId::Blur),
            pass(PassId::Composite),
            r.vs_gl4
                .as_ref()
                .map(|m| format!("{:.4}", m.flip_mean))
                .unwrap_or_default()
        ));
    }
    for q in &report.ratios {
        s.push_str(&format!(
            "{:<11} {:<6} {:<7} {:<8} {:.2}\n",
            q.ratio,
            q.method,
            q.profile,
            tier(&q.tier),
            q.value
        ));
    }
    s
}
