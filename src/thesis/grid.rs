//! The thesis' Chapter 5 grid (Table 1): its three scenes through SSAO, HBAO and HBAO+ under
//! gl4 and webgl1 (tiers `desktop` and `min`), each cell's image, its error against the
//! ray-traced truth (in place of Table 2's survey scores) and its times (Tables 3/5). Each scene
//! is one run of both tiers ([`run::run_tiers`]: gl4, the truth and gl4's references rendered
//! once), written whole into the thesis folder as one run folder per tier
//! (`runs/<scene>-<tier>/`, with its own report.html; both hold the same gl4), so every figure
//! here can be looked up there.

use crate::measure::ao::find;
use crate::measure::image_diff::Image;
use crate::measure::metrics;
use crate::measure::timing::{frame_median, OutsideFrame};
use crate::output::{png_bytes, StagedDir};
use crate::profile::{ProfileChoice, Tier};
use crate::rig::run::{self, RigRenders, RunOptions, RunSummary, TierOut};
use crate::rig::truth::TruthOptions;
use crate::rig::{frames::FrameOptions, Progress};
use crate::scene::{AoMethod, Scene, SceneError, Size};
use anyhow::{Context, Result};
use serde::Serialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One scene of the grid: the thesis' row and the portloss scene standing for it.
#[derive(Debug, Clone, Serialize)]
pub struct GridScene {
    /// The thesis' row name ("Church", "Monkey + tessellation", "Monkey no tessellation").
    pub thesis_row: &'static str,
    pub name: String,
    /// Where the scene came from, and (for the church) whether a stand-in replaced Sibenik.
    pub source: String,
    #[serde(skip)]
    pub scene: Scene,
}

/// The thesis' scenes from `assets`: `suzanne-tess.toml`, `suzanne.toml`, and `sibenik.toml`
/// when `sibenik.obj` is beside it (portloss does not ship it: assets/README.md), else the
/// built-in `hall`, the AO scene of the same kind (floor, columns with bases, arches), said so.
pub fn scenes(assets: &Path) -> Result<Vec<GridScene>> {
    let file = |name: &str| -> Result<Scene> {
        let path = assets.join(format!("{name}.toml"));
        Scene::resolve(&path.to_string_lossy())
            .map_err(|e: SceneError| anyhow::anyhow!(e))
            .with_context(|| {
                format!(
                    "the thesis scene {} (--assets names the folder of the thesis' scene files)",
                    path.display()
                )
            })
    };
    let church = if assets.join("sibenik.obj").is_file() {
        GridScene {
            thesis_row: "Church",
            name: "sibenik".into(),
            source: format!(
                "{} (the thesis' Sibenik cathedral)",
                assets.join("sibenik.toml").display()
            ),
            scene: file("sibenik")?,
        }
    } else {
        GridScene {
            thesis_row: "Church",
            name: "hall".into(),
            source: format!(
                "built-in `hall`, standing in for Sibenik: {} is not there (portloss does not \
                 ship it; assets/sibenik.toml says where to get it)",
                assets.join("sibenik.obj").display()
            ),
            scene: Scene::builtin("hall").context("hall is built in")?,
        }
    };
    let suzanne = |row: &'static str, name: &str| -> Result<GridScene> {
        Ok(GridScene {
            thesis_row: row,
            name: name.into(),
            source: assets.join(format!("{name}.toml")).display().to_string(),
            scene: file(name)?,
        })
    };
    Ok(vec![
        church,
        suzanne("Monkey + tessellation", "suzanne-tess")?,
        suzanne("Monkey no tessellation", "suzanne")?,
    ])
}

/// The tiers the grid runs webgl1 at.
pub fn tiers() -> Result<Vec<Tier>> {
    ["desktop", "min"]
        .iter()
        .map(|t| crate::profile::Tier::resolve(t))
        .collect()
}

/// One cell: a scene through one method under one profile.
#[derive(Debug, Clone, Serialize)]
pub struct GridCell {
    pub thesis_row: &'static str,
    pub scene: String,
    /// "gl4", "webgl1 (desktop)", "webgl1 (min)".
    pub profile: String,
    pub method: AoMethod,
    /// The final image, shrunk for the grid (path inside the thesis folder).
    pub image: String,
    /// The run folder the cell comes from (inside the thesis folder).
    pub run: String,
    /// Median frame time: the geometry pass and this method's AO passes, ms.
    pub frame_ms: f64,
    /// Median of the method's AO passes (linearize-depth to composite), ms.
    pub ao_ms: f64,
    /// webgl1's CPU PN tessellation, once per level change (ms; tessellated scenes on webgl1).
    pub cpu_tessellation_ms: Option<f64>,
    /// The final image against the composite of the blurred truth: FLIP mean.
    pub flip_vs_truth: Option<f64>,
    /// The occlusion before the blur against the on-screen truth, covered pixels: mean signed
    /// bias and mean absolute error; and the share of the truth's occlusion found where the
    /// truths agree.
    pub occlusion_bias: Option<f64>,
    pub occlusion_mae: Option<f64>,
    pub occlusion_found: Option<f64>,
    /// webgl1: the final image against gl4's of the same method (FLIP mean): the port loss.
    pub flip_vs_gl4: Option<f64>,
}

/// What the grid needs from the thesis command's options.
pub struct GridOptions<'a> {
    pub size: Size,
    pub frames: FrameOptions,
    pub truth: &'a TruthOptions,
    pub progress: Progress,
}

/// Width of a grid image.
pub const THUMB_WIDTH: u32 = 480;

/// What rendered one scene of the grid: each rig's [`crate::rig::Renders`] over the scene's runs (gl4 once,
/// for both tiers).
#[derive(Debug, Clone, Serialize)]
pub struct SceneRenders {
    pub scene: String,
    pub rigs: Vec<RigRenders>,
}

/// Run every scene at every tier into `staged` (per scene one [`run::run_tiers`]: gl4 and its
/// references rendered once, a run folder per tier), and the cells they give.
pub fn run_grid(
    scenes: &[GridScene],
    opts: &GridOptions<'_>,
    staged: &StagedDir,
) -> Result<(Vec<GridCell>, Vec<SceneRenders>)> {
    let mut cells = Vec::new();
    let mut renders = Vec::new();
    let tiers = tiers()?;
    for s in scenes {
        let names: Vec<&str> = tiers.iter().map(|t| t.name.as_str()).collect();
        opts.progress.say(format!(
            "thesis grid: {} ({}) under gl4 and webgl1 at tiers {}",
            s.name,
            s.thesis_row,
            names.join(" and ")
        ));
        let rels: Vec<String> = names
            .iter()
            .map(|t| format!("runs/{}-{t}", s.name))
            .collect();
        let outs = tiers
            .iter()
            .zip(&rels)
            .map(|(tier, rel)| {
                Ok(TierOut {
                    tier: tier.clone(),
                    out: staged.path(rel)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let args = RunOptions {
            scene: Some(s.scene.clone()),
            profile: ProfileChoice::Both,
            size: Some(opts.size),
            frames: opts.frames,
            quiet: !opts.progress.on,
            truth: opts.truth.clone(),
            ..RunOptions::default()
        };
        let run = run::run_tiers(&args, &outs)
            .with_context(|| format!("thesis grid, {}", rels.join(" and ")))?;
        let flips = flips_vs_gl4(&run.runs)?;
        for (i, (summary, rel)) in run.runs.iter().zip(&rels).enumerate() {
            // Every tier's run holds the one gl4 rendering; its cells are taken from the first.
            let profiles: Vec<usize> = (0..summary.profiles.len())
                .filter(|&p| i == 0 || !summary.profiles[p].under.profile().is_reference())
                .collect();
            for p in profiles {
                let flip_of = |m: usize| flips.get(&(i, p, m)).copied();
                cells.extend(cells_of(s, summary, p, rel, staged, flip_of)?);
            }
        }
        renders.push(SceneRenders {
            scene: s.name.clone(),
            rigs: run.renders,
        });
    }
    Ok((cells, renders))
}

/// Every profile's final images but gl4's against gl4's of the same method (FLIP mean), by
/// (run, profile, method) index: the port loss of each webgl1 cell, computed side by side on
/// the cores (FLIP is single-threaded, and a 1920×1080 pair takes seconds).
fn flips_vs_gl4(runs: &[RunSummary]) -> Result<HashMap<(usize, usize, usize), f64>> {
    let mut pairs: Vec<(&Image, &Image)> = Vec::new();
    let mut keys = Vec::new();
    for (i, summary) in runs.iter().enumerate() {
        let Some(gl4) = summary
            .profiles
            .iter()
            .find(|r| r.under.profile().is_reference())
        else {
            continue;
        };
        for (p, profile) in summary.profiles.iter().enumerate() {
            if profile.under.profile().is_reference() {
                continue;
            }
            for (m, ao) in profile.ao.iter().enumerate() {
                if let Some(x) = gl4.ao.iter().find(|x| x.method == ao.method) {
                    pairs.push((&x.final_image, &ao.final_image));
                    keys.push((i, p, m));
                }
            }
        }
    }
    Ok(keys.into_iter().zip(metrics::flip_means(&pairs)?).collect())
}

fn cells_of(
    s: &GridScene,
    summary: &RunSummary,
    p: usize,
    run: &str,
    staged: &StagedDir,
    flip_vs_gl4: impl Fn(usize) -> Option<f64>,
) -> Result<Vec<GridCell>> {
    let profile = &summary.profiles[p];
    let cpu_tessellation_ms = profile
        .outside_frame
        .iter()
        .find(|t| t.pass == OutsideFrame::CpuTessellation)
        .map(|t| t.median_ms);
    let mut cells = Vec::new();
    for (m, ao) in profile.ao.iter().enumerate() {
        let label = profile.under.label();
        let image = format!(
            "grid/{}-{}-{}.png",
            s.name,
            label.replace([' ', '(', ')'], ""),
            ao.method.name().replace('+', "plus")
        );
        staged.write(&image, &thumbnail(&ao.final_image)?)?;
        let comparison = &summary.ao[p][m];
        let occ = comparison.occlusion.as_ref();
        let onscreen = |pixels: &str| occ.and_then(|o| find(&o.vs_truth_onscreen, pixels));
        cells.push(GridCell {
            thesis_row: s.thesis_row,
            scene: s.name.clone(),
            profile: label,
            method: ao.method,
            image,
            run: run.to_string(),
            frame_ms: frame_median(profile.times.iter().chain(ao.times.iter())),
            ao_ms: ao.ao_median_ms(),
            cpu_tessellation_ms,
            flip_vs_truth: comparison.final_vs_truth.as_ref().map(|e| e.flip_mean),
            occlusion_bias: onscreen("all").map(|e| e.bias),
            occlusion_mae: onscreen("all").map(|e| e.mae),
            occlusion_found: onscreen("agree").and_then(|e| e.share_found),
            flip_vs_gl4: flip_vs_gl4(m),
        });
    }
    Ok(cells)
}

/// The image shrunk to [`THUMB_WIDTH`] (aspect kept) as PNG bytes.
fn thumbnail(img: &Image) -> Result<Vec<u8>> {
    let full = image::RgbaImage::from_raw(img.width, img.height, img.to_rgba8())
        .context("an image's pixels do not fill it")?;
    let w = THUMB_WIDTH.min(img.width);
    let h = ((img.height as u64 * w as u64) / img.width as u64).max(1) as u32;
    let small = image::imageops::resize(&full, w, h, image::imageops::FilterType::Triangle);
    png_bytes(w, h, small.as_raw())
}

/// The folder a cell's run wrote, for links (relative to the thesis folder).
pub fn run_link(cell: &GridCell) -> PathBuf {
    PathBuf::from(&cell.run).join(crate::report::REPORT_HTML)
}
