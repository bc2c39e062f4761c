//! The AO ground truth as `run` and `sweep` compute it: the options (`--truth-error`,
//! `--truth-rays`, `--no-truth`, `--cache-dir`), the cache folder, and the traced (or cached)
//! truth of a set-up scene from a rendered G-buffer, with a progress bar and ETA while it runs
//! (on a terminal; plain progress lines otherwise).

use super::scene::SceneSetup;
use super::{Progress, Rig};
use crate::passes::ao::AoParams;
use crate::passes::geometry::{GBufferData, GeometryPass};
use crate::profile::ProfileKind;
use crate::truth::{Truth, TruthProgress, TruthRequest};
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::borrow::Cow;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The AO ground truth's options, shared by `run` and `sweep`; the defaults are the command
/// line's.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthOptions {
    /// Most rays a pixel gets (the cap; pixels that reach it before `truth_error` are counted
    /// and reported).
    pub truth_rays: u32,
    /// Target standard error of each pixel's shaded AO: rays are added until it is reached (at
    /// least 256 a pixel, at most `truth_rays`). 0: `truth_rays` rays at every pixel.
    pub truth_error: f32,
    /// Skip the AO ground truth (no metrics against it).
    pub no_truth: bool,
    /// Ground-truth cache folder; None: [`TruthOptions::cache_dir_for`]'s default.
    pub cache_dir: Option<PathBuf>,
}

impl Default for TruthOptions {
    fn default() -> Self {
        TruthOptions {
            truth_rays: crate::truth::DEFAULT_MAX_RAYS,
            truth_error: crate::truth::DEFAULT_TARGET_ERROR,
            no_truth: false,
            cache_dir: None,
        }
    }
}

impl TruthOptions {
    /// The cache folder for a command writing to `out`: `--cache-dir`, else
    /// `$XDG_CACHE_HOME/portloss` when XDG_CACHE_HOME is set (and not empty), else
    /// `.portloss-cache` beside the output folder (`<out>/../.portloss-cache`).
    pub fn cache_dir_for(&self, out: &Path) -> PathBuf {
        if let Some(d) = &self.cache_dir {
            return d.clone();
        }
        match std::env::var_os("XDG_CACHE_HOME") {
            Some(x) if !x.is_empty() => PathBuf::from(x).join("portloss"),
            _ => {
                let parent = match out.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                parent.join(".portloss-cache")
            }
        }
    }
}

/// What a truth is computed from.
pub struct TruthInput<'a> {
    pub setup: &'a SceneSetup,
    /// The G-buffer it starts from, and what drew it ([`start_gbuffer`]).
    pub gbuffer: &'a GBufferData,
    pub gbuffer_from: String,
    pub params: &'a AoParams,
    pub cache_dir: &'a Path,
}

/// A computed truth with what the records say about it.
pub struct TruthRun {
    pub truth: Truth,
    /// The mesh it traced ([`SceneSetup::truth_mesh`]).
    pub mesh_note: String,
    pub gbuffer_from: String,
    pub cache_dir: PathBuf,
    /// The AO parameters it was traced with (radius, falloff, intensity).
    pub params: AoParams,
}

/// The truth of `input` with `args`' target and cap through the cache, with progress.
pub fn compute(
    input: &TruthInput<'_>,
    args: &TruthOptions,
    progress: Progress,
) -> Result<TruthRun> {
    let (mesh, mesh_note) = input.setup.truth_mesh()?;
    let (width, height) = input.setup.size();
    let req = TruthRequest {
        mesh: mesh.as_ref().unwrap_or(input.setup.mesh()),
        camera: &input.setup.prepared.camera,
        width,
        height,
        gbuffer: input.gbuffer,
        params: input.params,
        max_rays: args.truth_rays,
        target_error: args.truth_error,
    };
    let truth = traced_with_progress(&req, input.cache_dir, progress)?;
    Ok(TruthRun {
        truth,
        mesh_note,
        gbuffer_from: input.gbuffer_from.clone(),
        cache_dir: input.cache_dir.to_path_buf(),
        params: *input.params,
    })
}

/// A progress bar over the image's pixels with rays/s and an ETA, drawn on stderr.
fn progress_bar(pixels: u64) -> ProgressBar {
    let bar = ProgressBar::new(pixels);
    let style = ProgressStyle::with_template(
        "portloss: AO ground truth {bar:32} {percent:>3}% {msg} elapsed {elapsed_precise} ETA {eta_precise}",
    )
    .expect("a valid progress template");
    bar.set_style(style);
    bar
}

fn traced_with_progress(
    req: &TruthRequest<'_>,
    cache_dir: &Path,
    progress: Progress,
) -> Result<Truth> {
    let key = crate::truth::cache_key(req);
    let cached = crate::truth::cache_path(cache_dir, key).exists();
    let covered = req.gbuffer.depth.iter().filter(|d| **d > 0.0).count();
    let plan = crate::truth::RayPlan::new(req.max_rays, req.target_error, req.params.intensity);
    let target = if plan.occlusion_target > 0.0 {
        format!(
            "to a standard error of {} a pixel, {} to {} rays/pixel",
            req.target_error,
            plan.min_rays(),
            plan.max_rays()
        )
    } else {
        format!("{} rays/pixel", plan.max_rays())
    };
    progress.say(format!(
        "AO ground truth: {target} over {covered} covered pixels of {}x{}{}",
        req.width,
        req.height,
        if cached { ", cache file present" } else { "" },
    ));
    let counters = TruthProgress::default();
    let pixels = req.width as u64 * req.height as u64;
    let bar = (progress.on && std::io::stderr().is_terminal()).then(|| progress_bar(pixels));
    let done = AtomicBool::new(false);
    let start = Instant::now();
    let truth = std::thread::scope(|s| {
        s.spawn(|| {
            let mut last = 0u64;
            while !done.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(200));
                let (px, rays) = (
                    counters.pixels.load(Ordering::Relaxed),
                    counters.rays.load(Ordering::Relaxed),
                );
                let secs = start.elapsed().as_secs_f64();
                let rate = rays as f64 / secs.max(1e-9) / 1e6;
                if let Some(bar) = &bar {
                    bar.set_position(px);
                    bar.set_message(format!("{rate:.1} M rays/s"));
                } else if secs as u64 >= last + 15 {
                    last = secs as u64;
                    progress.say(format!(
                        "AO ground truth: {:.0} s, {:.0} % of the pixels, {rate:.1} M rays/s",
                        secs,
                        100.0 * px as f64 / pixels.max(1) as f64
                    ));
                }
            }
        });
        let t = crate::truth::ground_truth_cached_with_progress(req, cache_dir, &counters);
        done.store(true, Ordering::Relaxed);
        t
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let truth = truth?;
    progress.say(format!(
        "AO ground truth: {} in {:.1} s: rays/pixel mean {:.0}, p99 {:.0}, max {}; {} pixels at \
         the cap; std error mean {:.4}, p99 {:.4}, max {:.4}; mean AO {:.4}, on-screen {:.4}; \
         cache {}",
        if truth.from_cache {
            "read from the cache"
        } else {
            "traced"
        },
        start.elapsed().as_secs_f64(),
        truth.rays_mean,
        truth.rays_p99,
        truth.rays_max,
        truth.pixels_at_cap,
        truth.std_error_mean,
        truth.std_error_p99,
        truth.std_error_max,
        truth.ao_mean,
        truth.ao_onscreen_mean,
        cache_dir.display()
    ));
    if let Some(w) = &truth.cache_warning {
        progress.say(format!("warning: {w}"));
    }
    Ok(truth)
}

/// The G-buffer a truth starts from, and what drew it (for the record). A scene that is not
/// tessellated: gl4's, from `drawn` (else the first profile's). A tessellated one: the truth's
/// own mesh, the CPU PN lattice ([`SceneSetup::truth_mesh`]), drawn as triangles on the gl4 rig
/// of `rigs`. gl4's hardware tessellation puts its surface slightly elsewhere (rays started from
/// it would begin below the traced surface and hit it at once: a moiré of false occlusion), and
/// webgl1's G-buffer, though of the same mesh, is the tier's (at tiers without float targets the
/// surface packed into RGBA8, its depth decoded in mediump), and the thesis faults can change it.
/// Without a gl4 rig: the first profile's.
pub fn start_gbuffer<'a>(
    setup: &SceneSetup,
    rigs: &mut [Rig],
    drawn: &[(ProfileKind, &'a GBufferData)],
) -> Result<(Cow<'a, GBufferData>, String)> {
    let Some(&(first_profile, first)) = drawn.first() else {
        anyhow::bail!("no profile rendered a G-buffer to start the AO truth from");
    };
    let gl4_rig = rigs.iter_mut().find(|r| r.profile().is_reference());
    match (setup.tess_level, gl4_rig) {
        (Some(_), Some(rig)) => Ok((
            Cow::Owned(lattice_gbuffer(rig, setup)?),
            "the CPU PN lattice (the traced mesh) drawn as triangles by gl4's geometry pass".into(),
        )),
        _ => {
            let (p, g) = drawn
                .iter()
                .find(|(p, _)| p.is_reference())
                .copied()
                .unwrap_or((first_profile, first));
            Ok((Cow::Borrowed(g), format!("the {p} geometry pass")))
        }
    }
}

/// The truth mesh of a tessellated `setup` drawn as triangles by `rig`'s geometry pass, read back.
fn lattice_gbuffer(rig: &mut Rig, setup: &SceneSetup) -> Result<GBufferData> {
    rig.make_current()?;
    let (mesh, _) = setup.truth_mesh()?;
    let mesh = mesh.as_ref().unwrap_or(setup.mesh());
    let (w, h) = setup.size();
    let frame = setup.frame();
    let gpu = rig.gpu();
    let uploaded = gpu.upload_mesh(mesh)?;
    let geometry = GeometryPass::new(gpu, w, h)?;
    let drawn = geometry
        .draw(gpu, &uploaded, &frame)
        .and_then(|_| geometry.read(gpu, frame.far));
    geometry.delete(gpu);
    gpu.delete_mesh(uploaded);
    drawn
}
