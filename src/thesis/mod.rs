//! The thesis reproduced (`portloss thesis`): its Chapter 5 grid — Suzanne with and without
//! tessellation and the Sibenik cathedral, through SSAO, HBAO and HBAO+, under gl4 and webgl1
//! (`desktop` and `min`) at its settings (1920×1080, FOV 45°, near 1, far 2000: the scene files
//! in `assets/`) — into one report: the image grid (Table 1), each cell's error against the
//! ray-traced truth (in place of Table 2's survey scores), frame and AO times (Tables 3/5), the
//! copies a frame budget holds (Tables 4/6), the thesis' figures beside portloss's, its claims
//! with portloss's verdicts, and how much of its GL-vs-WebGL difference each of its faults
//! accounts for.
//!
//! One more run, webgl2's HBAO+ on the church (texture arrays), answers the thesis' WebGL 2
//! claim against the grid's gl4 image.
//!
//! [`grid`] runs the scenes, [`budget`] counts copies, [`attribution`] runs the faults,
//! [`claims`] judges the claims, [`figures`] holds the thesis' own numbers, [`page`] writes
//! thesis.html; [`faults`] is the switches themselves (used by `run --thesis-fault` too).

pub mod attribution;
pub mod budget;
pub mod claims;
// The faults are switches every layer reads; they live at the bottom (crate::faults).
pub use crate::faults;
pub mod figures;
pub mod grid;
pub mod page;

use crate::measure::image_diff::Image;
use crate::measure::metrics;
use crate::measure::timing::{self, median};
use crate::output::StagedDir;
use crate::passes::ao::AoParams;
use crate::passes::port::PortChange;
use crate::profile::ProfileChoice;
use crate::rig::frames::{time_ao, AoTiming, FrameOptions};
use crate::rig::run::{self, RunOptions};
use crate::rig::run_folder;
use crate::rig::scene::{DrawnScene, SceneSetup};
use crate::rig::truth::TruthOptions;
use crate::rig::{Progress, Rig, Under};
use crate::scene::{AoMethod, Size};
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The thesis record's file name, and the page's.
pub const THESIS_JSON: &str = "thesis.json";
pub const THESIS_HTML: &str = "thesis.html";

/// What `portloss thesis` was asked for.
pub struct ThesisOptions {
    pub out: PathBuf,
    /// The folder of the thesis' scene files (`suzanne.toml`, …; `sibenik.obj` if present).
    pub assets: PathBuf,
    /// The grid's size (the thesis': 1920×1080).
    pub size: Size,
    /// The size of the copies search and of the fault runs.
    pub budget_size: Size,
    pub fault_size: Size,
    pub frames: FrameOptions,
    /// Frames of each copies measurement.
    pub budget_frames: FrameOptions,
    pub truth: TruthOptions,
    pub progress: Progress,
}

/// SSAO's pass at 16 and at 64 samples on gl4 (the thesis found 64 faster).
#[derive(Debug, Clone, Serialize)]
pub struct SsaoSamples {
    pub scene: String,
    pub ms_16: f64,
    pub ms_64: f64,
}

/// The webgl1 CPU lattice of Suzanne at one level.
#[derive(Debug, Clone, Serialize)]
pub struct TessLevel {
    pub level: u32,
    pub triangles: usize,
    pub vertices: usize,
    /// One-shot, one thread, median of 3.
    pub cpu_ms: f64,
}

/// webgl2's HBAO+ on the church at the grid's size, against gl4's of the grid: the WebGL 2
/// array claim's figures ([`claims::webgl2_arrays`]).
#[derive(Debug, Clone, Serialize)]
pub struct Webgl2HbaoPlus {
    pub scene: String,
    /// Its run folder (inside the thesis folder).
    pub run: String,
    /// Whether HBAO+ ran on texture arrays: its pass record has no
    /// [`PortChange::ArrayToTexturesAndIfChain`] (webgl1's 16 separate textures).
    pub texture_arrays: bool,
    /// The fallbacks it needed (their details), where it needed any.
    pub fallback: Option<String>,
    /// Its final image against gl4's HBAO+ final image of the grid (same scene and size): FLIP
    /// mean.
    pub flip_vs_gl4: f64,
}

/// Everything the reproduction measured (thesis.json), and what the page shows.
#[derive(Debug, Clone, Serialize)]
pub struct ThesisRecord {
    pub portloss_version: &'static str,
    pub clock: &'static str,
    pub size: [u32; 2],
    pub budget_size: [u32; 2],
    pub measured_frames: usize,
    pub warmup_frames: usize,
    pub scenes: Vec<grid::GridScene>,
    pub cells: Vec<grid::GridCell>,
    /// Per scene of the grid, what each rig rendered: gl4's frames and references once for
    /// both tiers.
    pub grid_renders: Vec<grid::SceneRenders>,
    pub budgets: Vec<budget::Budget>,
    pub ssao_samples: Option<SsaoSamples>,
    /// Suzanne's triangles before tessellation.
    pub input_triangles: usize,
    pub tess_levels: Vec<TessLevel>,
    pub webgl2_hbao_plus: Option<Webgl2HbaoPlus>,
    pub attribution: attribution::Attribution,
    pub claims: Vec<claims::Claim>,
    /// Each context's version, renderer and vendor.
    pub contexts: Vec<(String, String)>,
    /// Wall time of the whole reproduction, seconds.
    pub wall_s: f64,
}

/// Highest lattice level the tessellation table measures (level 6: 4 M triangles of Suzanne).
pub const TESS_TABLE_MAX_LEVEL: u32 = 6;

/// Run the reproduction into `opts.out` (replaced whole only when everything is written).
pub fn reproduce(opts: &ThesisOptions) -> Result<(PathBuf, ThesisRecord)> {
    let start = Instant::now();
    let scenes = grid::scenes(&opts.assets)?;
    let staged = StagedDir::new(&opts.out)?;
    // The runs write inside the staging folder; the truth cache belongs beside the final one.
    let mut truth = opts.truth.clone();
    truth.cache_dir = Some(opts.truth.cache_dir_for(&opts.out));
    let (cells, grid_renders) = grid::run_grid(
        &scenes,
        &grid::GridOptions {
            size: opts.size,
            frames: opts.frames,
            truth: &truth,
            progress: opts.progress,
        },
        &staged,
    )?;
    // The copies are counted under gl4 and webgl1 at the desktop tier (the thesis counted them
    // on desktop browsers); the min tier's emulated fp16 makes its frames measure the emulation.
    let desktop = crate::profile::Tier::desktop();
    let mut rigs = Rig::open_all([Under::Gl4, Under::Webgl1(desktop)])?;
    let contexts = rigs.iter().map(|r| (r.label(), r.describe())).collect();
    let params = AoParams::default();
    let mut budgets = Vec::new();
    for s in scenes.iter().filter(|s| s.name.starts_with("suzanne")) {
        let mut scene = s.scene.clone();
        scene.size = opts.budget_size.into();
        let setup = SceneSetup::new(scene)?;
        for rig in rigs.iter_mut() {
            budgets.push(budget::search(
                rig,
                &setup,
                &AoMethod::ALL,
                &params,
                opts.budget_frames,
                opts.progress,
            )?);
        }
    }
    let church = &scenes[0];
    let webgl2_hbao_plus = Some(webgl2_hbao_plus(church, &cells, opts, &truth, &staged)?);
    let ssao_samples = Some(ssao_samples(&mut rigs[0], church, opts)?);
    drop(rigs);
    let suzanne = scenes
        .iter()
        .find(|s| s.name == "suzanne-tess")
        .context("the grid has suzanne-tess")?;
    let (input_triangles, tess_levels) = tess_levels(suzanne, opts.progress)?;
    let attribution = attribution::attribute(&scenes, opts.fault_size, opts.frames, opts.progress)?;
    let mut record = ThesisRecord {
        portloss_version: env!("CARGO_PKG_VERSION"),
        clock: timing::CLOCK,
        size: [opts.size.width, opts.size.height],
        budget_size: [opts.budget_size.width, opts.budget_size.height],
        measured_frames: opts.frames.frames,
        warmup_frames: opts.frames.warmup,
        scenes,
        cells,
        grid_renders,
        budgets,
        ssao_samples,
        input_triangles,
        tess_levels,
        webgl2_hbao_plus,
        attribution,
        claims: Vec::new(),
        contexts,
        wall_s: 0.0,
    };
    record.claims = claims::claims(&record);
    record.wall_s = start.elapsed().as_secs_f64();
    staged.write(THESIS_JSON, &serde_json::to_vec_pretty(&record)?)?;
    staged.write(THESIS_HTML, page::render(&record, staged.dir())?.as_bytes())?;
    Ok((staged.commit()?, record))
}

/// gl4's SSAO pass at 16 and 64 samples over the church's G-buffer, at the grid's size.
fn ssao_samples(
    rig: &mut Rig,
    church: &grid::GridScene,
    opts: &ThesisOptions,
) -> Result<SsaoSamples> {
    opts.progress.say(format!(
        "thesis: gl4 SSAO at 16 and 64 samples on `{}`",
        church.name
    ));
    let mut scene = church.scene.clone();
    scene.size = opts.size.into();
    let setup = SceneSetup::new(scene)?;
    let drawn = DrawnScene::new(rig, &setup)?;
    let frame = setup.frame();
    let mut ms = Vec::new();
    for samples in [16, 64] {
        let params = AoParams {
            ssao_samples: samples,
            ..AoParams::default()
        };
        let (_, times) = time_ao(
            rig.gpu(),
            &drawn.geometry,
            &frame,
            &AoTiming {
                method: AoMethod::Ssao,
                params: &params,
                frames: opts.frames,
                read: false,
            },
        )?;
        let pass = times
            .iter()
            .find(|t| t.pass == crate::passes::PassId::Ssao)
            .context("the SSAO pipeline times its pass")?;
        ms.push(pass.median_ms);
    }
    drawn.delete(rig.gpu());
    Ok(SsaoSamples {
        scene: church.name.clone(),
        ms_16: ms[0],
        ms_64: ms[1],
    })
}

/// webgl2's HBAO+ on the church at the grid's size and WebGL 2 tier `desktop` (one run,
/// `runs/<church>-webgl2/`; no truth, whose references would render gl4 again: the claim asks
/// about gl4's image), its final image against the grid's gl4 HBAO+ final image as that run
/// wrote it (8-bit PNG, as read back).
fn webgl2_hbao_plus(
    church: &grid::GridScene,
    cells: &[grid::GridCell],
    opts: &ThesisOptions,
    truth: &TruthOptions,
    staged: &StagedDir,
) -> Result<Webgl2HbaoPlus> {
    let method = AoMethod::HbaoPlus;
    let gl4 = cells
        .iter()
        .find(|c| {
            c.scene == church.name
                && c.profile == crate::profile::REFERENCE.name()
                && c.method == method
        })
        .context("the grid has gl4's HBAO+ of the church")?;
    let gl4_png = staged
        .path(&gl4.run)?
        .join(run_folder::final_png(crate::profile::REFERENCE, method));
    let gl4_image = Image::read_png(&gl4_png)?;
    let rel = format!("runs/{}-webgl2", church.name);
    opts.progress.say(format!(
        "thesis: webgl2 HBAO+ on `{}` (texture arrays)",
        church.name
    ));
    let args = RunOptions {
        scene: Some(church.scene.clone()),
        profile: ProfileChoice::Webgl2,
        ao: Some(vec![method]),
        size: Some(opts.size),
        out: staged.path(&rel)?,
        frames: opts.frames,
        quiet: !opts.progress.on,
        truth: TruthOptions {
            no_truth: true,
            ..truth.clone()
        },
        ..RunOptions::default()
    };
    let summary = run::run(&args).with_context(|| format!("thesis, {rel}"))?;
    let ao = summary
        .profiles
        .first()
        .and_then(|p| p.ao.iter().find(|a| a.method == method))
        .context("the webgl2 run has HBAO+")?;
    let pass = ao
        .passes
        .iter()
        .find(|p| p.pass == crate::passes::PassId::HbaoPlus)
        .context("the HBAO+ pipeline records its pass")?;
    Ok(Webgl2HbaoPlus {
        scene: church.name.clone(),
        run: rel,
        texture_arrays: !pass
            .fallbacks
            .iter()
            .any(|f| f.kind == PortChange::ArrayToTexturesAndIfChain),
        fallback: (!pass.fallbacks.is_empty()).then(|| {
            let details: Vec<&str> = pass.fallbacks.iter().map(|f| f.detail.as_str()).collect();
            details.join("; ")
        }),
        flip_vs_gl4: metrics::flip_mean(&gl4_image, &ao.final_image)?,
    })
}

/// Suzanne's CPU lattice at levels 0 to [`TESS_TABLE_MAX_LEVEL`], timed.
fn tess_levels(suzanne: &grid::GridScene, progress: Progress) -> Result<(usize, Vec<TessLevel>)> {
    let setup = SceneSetup::new(suzanne.scene.clone())?;
    let mesh = setup.mesh();
    let mut out = Vec::new();
    for level in 0..=TESS_TABLE_MAX_LEVEL {
        progress.say(format!("thesis: CPU lattice of Suzanne at level {level}"));
        let mut samples = Vec::new();
        let mut made = None;
        for _ in 0..3 {
            let t = Instant::now();
            let m = crate::tess::tessellate_one_shot(mesh, level, Default::default())?;
            samples.push(t.elapsed().as_secs_f64() * 1e3);
            made = Some(m);
        }
        let m = made.context("tessellated")?;
        out.push(TessLevel {
            level,
            triangles: m.triangle_count(),
            vertices: m.vertex_count(),
            cpu_ms: median(&samples),
        });
    }
    Ok((mesh.triangle_count(), out))
}

/// The thesis folder's page, for tests and `--json` readers: `<dir>/thesis.html`.
pub fn page_path(dir: &Path) -> PathBuf {
    dir.join(THESIS_HTML)
}
