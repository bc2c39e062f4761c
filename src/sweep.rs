//! `portloss sweep`: one AO method's quality parameter swept under gl4 and webgl1 (each tier),
//! giving points (AO time, error against the ground truth) per profile with the Pareto front
//! marked (DESIGN.md §4, "error against run time").
//!
//! Configurations: SSAO samples 8, 16, 32, 64; HBAO and HBAO+ directions × steps 4×4, 8×4, 8×8,
//! 16×8. Every other parameter is the run's [`AoParams`]. The ground truth does not depend on
//! samples, directions or steps, so one truth (from gl4's G-buffer) serves every row.

use crate::context::Headless;
use crate::measure::metrics;
use crate::measure::timing::{self, PassTime, PassTimer};
use crate::output::StagedDir;
use crate::passes::ao::{AoParams, AoPipeline, Method};
use crate::passes::geometry::{GBufferData, GeometryPass, Surface};
use crate::passes::FrameParams;
use crate::profile::{ProfileKind, Tier};
use crate::render::gl4::Gl4Gpu;
use crate::render::webgl1::Webgl1Gpu;
use crate::render::Gpu;
use crate::run::{self, Tessellation};
use crate::scene::{Mesh, Scene};
use crate::truth::{Truth, TruthRequest, TruthSummary};
use anyhow::{bail, Context, Result};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// A built-in scene name or a scene TOML file.
    pub scene: String,
    /// "ssao", "hbao" or "hbao+".
    pub method: String,
    /// webgl1 tiers (built-in names or TOML files); each gives its own webgl1 rows.
    pub tiers: Vec<String>,
    pub size: Option<(u32, u32)>,
    pub out: PathBuf,
    pub warmup_frames: usize,
    pub frames: usize,
    pub truth_rays: u32,
    pub truth: bool,
    pub cache_dir: Option<PathBuf>,
    pub progress: bool,
    /// Every parameter but the swept ones.
    pub ao_params: AoParams,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            scene: "hall".into(),
            method: "hbao".into(),
            tiers: vec!["desktop".into()],
            size: None,
            out: PathBuf::from("portloss-sweep"),
            warmup_frames: 2,
            frames: 5,
            truth_rays: crate::truth::DEFAULT_RAYS_PER_PIXEL,
            truth: true,
            cache_dir: None,
            progress: true,
            ao_params: AoParams::default(),
        }
    }
}

/// The swept configurations of `method`, as full parameter sets over `base`.
pub fn configurations(method: Method, base: &AoParams) -> Vec<AoParams> {
    match method {
        Method::Ssao => [8, 16, 32, 64]
            .iter()
            .map(|&n| AoParams {
                ssao_samples: n,
                ..*base
            })
            .collect(),
        Method::Hbao | Method::HbaoPlus => [(4, 4), (8, 4), (8, 8), (16, 8)]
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
pub fn config_label(method: Method, p: &AoParams) -> String {
    match method {
        Method::Ssao => format!("samples={}", p.ssao_samples),
        Method::Hbao | Method::HbaoPlus => {
            format!("dirs={} steps={}", p.hbao_directions, p.hbao_steps)
        }
    }
}

/// One configuration under one profile (and tier).
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    pub method: String,
    pub profile: String,
    /// The webgl1 tier; "-" for gl4.
    pub tier: String,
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
    /// Against the ray-traced ground truth.
    pub flip_vs_truth: Option<f64>,
    pub flip_p99_vs_truth: Option<f64>,
    pub psnr_vs_truth: Option<f64>,
    pub ssim_vs_truth: Option<f64>,
    pub max_abs_vs_truth: Option<f64>,
    /// Non-finite pixels of the AO image.
    pub nonfinite: usize,
    /// On its profile's (and tier's) Pareto front of (ao_time_ms, flip_vs_truth).
    pub pareto: bool,
    /// Against the screen-visible ground truth (hits the G-buffer shows only).
    pub flip_vs_truth_visible: Option<f64>,
    pub psnr_vs_truth_visible: Option<f64>,
    /// Per-pass medians.
    #[serde(skip)]
    pub times: Vec<PassTime>,
}

#[derive(Serialize)]
struct SweepRecord<'a> {
    portloss_version: &'static str,
    scene: &'a str,
    size: [u32; 2],
    method: &'a str,
    tiers: &'a [String],
    base_params: AoParams,
    timing: serde_json::Value,
    truth: Option<TruthSummary>,
    truth_mesh: Option<String>,
    pareto: &'static str,
    rows: &'a [SweepRow],
}

pub struct SweepSummary {
    pub out: PathBuf,
    pub rows: Vec<SweepRow>,
    pub truth: Option<Truth>,
}

/// What one profile's sweep gives back: the G-buffer and, per configuration, AO and times.
pub(crate) struct ProfileSweep {
    pub(crate) gbuffer: GBufferData,
    pub(crate) results: Vec<(Vec<f32>, Vec<PassTime>)>,
}

/// Geometry once, then each configuration's AO pipeline for warm-up + measured frames.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep_profile(
    gpu: &mut dyn Gpu,
    mesh: &Mesh,
    surface: &Surface,
    frame: &FrameParams,
    method: Method,
    configs: &[AoParams],
    warmup: usize,
    frames: usize,
    say: &dyn Fn(String),
) -> Result<ProfileSweep> {
    let (w, h) = (frame.width, frame.height);
    let geometry = GeometryPass::new(gpu, w, h)?;
    let gpu_mesh = gpu.upload_mesh(mesh)?;
    geometry.draw_surface(gpu, &gpu_mesh, frame, surface)?;
    gpu.finish();
    let gbuffer = geometry.read(gpu, frame.far)?;
    let mut results = Vec::new();
    for p in configs {
        let (ao, times) = time_ao(gpu, &geometry, frame, method, p, warmup, frames, true)?;
        say(format!(
            "{}: {} {}: {:.2} ms",
            gpu.profile().name(),
            method.name(),
            config_label(method, p),
            frame_median(&times)
        ));
        results.push((ao.unwrap_or_default(), times));
    }
    gpu.delete_mesh(gpu_mesh);
    geometry.delete(gpu);
    Ok(ProfileSweep { gbuffer, results })
}

/// One AO configuration on a drawn G-buffer: `warmup` untimed frames, then `frames` timed ones
/// (per pass, CPU clock around glFinish); the AO image when `read`. Frees the pipeline's targets
/// before returning (HBAO+ at 1080p holds ~230 MB), so many configurations fit one context.
#[allow(clippy::too_many_arguments)]
pub(crate) fn time_ao(
    gpu: &mut dyn Gpu,
    geometry: &GeometryPass,
    frame: &FrameParams,
    method: Method,
    params: &AoParams,
    warmup: usize,
    frames: usize,
    read: bool,
) -> Result<(Option<Vec<f32>>, Vec<PassTime>)> {
    let ao = AoPipeline::new(
        gpu,
        method.name(),
        params,
        frame.width,
        frame.height,
        geometry,
    )
    .with_context(|| config_label(method, params))?;
    let mut timer = PassTimer::new();
    for i in 0..warmup + frames {
        timer.recording = i >= warmup;
        ao.draw(gpu, geometry, frame, &mut timer)?;
    }
    let image = if read { Some(ao.read_ao(gpu)?) } else { None };
    ao.delete(gpu);
    Ok((image, timer.summary()))
}

/// Median over frames of the sum of the passes.
pub fn frame_median(times: &[PassTime]) -> f64 {
    let frames = times.first().map(|t| t.samples_ms.len()).unwrap_or(0);
    let per_frame: Vec<f64> = (0..frames)
        .map(|i| times.iter().map(|t| t.samples_ms[i]).sum())
        .collect();
    timing::median(&per_frame)
}

/// Mark each group's Pareto front of (ao_time_ms, flip_vs_truth): a row is on it when no row of
/// its group is at least as good in both and better in one. Rows without flip_vs_truth are off.
/// Groups: profile and tier.
pub fn mark_pareto(rows: &mut [SweepRow]) {
    let keys: Vec<(String, String, f64, Option<f64>)> = rows
        .iter()
        .map(|r| {
            (
                r.profile.clone(),
                r.tier.clone(),
                r.ao_time_ms,
                r.flip_vs_truth,
            )
        })
        .collect();
    for (i, row) in rows.iter_mut().enumerate() {
        let (ref pi, ref ti, time_i, flip_i) = keys[i];
        row.pareto = match flip_i {
            Some(fi) if fi.is_finite() && time_i.is_finite() => {
                !keys
                    .iter()
                    .enumerate()
                    .any(|(j, (pj, tj, time_j, flip_j))| {
                        j != i
                            && pj == pi
                            && tj == ti
                            && matches!(flip_j, Some(fj) if
                            *time_j <= time_i && *fj <= fi && (*time_j < time_i || *fj < fi))
                    })
            }
            _ => false,
        };
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) => format!("{x:.digits$}"),
        None => String::new(),
    }
}

/// The rows as CSV (header line first).
pub fn csv(rows: &[SweepRow]) -> String {
    let mut s = String::from(
        "method,profile,tier,params,ssao_samples,hbao_directions,hbao_steps,ao_time_ms,\
         method_pass_ms,flip_vs_gl4,flip_p99_vs_gl4,psnr_vs_gl4,flip_vs_truth,flip_p99_vs_truth,\
         psnr_vs_truth,ssim_vs_truth,max_abs_vs_truth,nonfinite,pareto,flip_vs_truth_visible,\
         psnr_vs_truth_visible\n",
    );
    let u = |v: Option<u32>| v.map(|x| x.to_string()).unwrap_or_default();
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{:.4},{:.4},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.method,
            r.profile,
            r.tier,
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
            opt(r.flip_vs_truth_visible, 6),
            opt(r.psnr_vs_truth_visible, 3),
        ));
    }
    s
}

/// The rows as a printed table.
pub fn format_table(rows: &[SweepRow]) -> String {
    let mut s = format!(
        "{:<6} {:<7} {:<8} {:<18} {:>9} {:>9} {:>11} {:>12} {:>11} {:>10} {:>9} {:>6}\n",
        "method",
        "profile",
        "tier",
        "params",
        "ao ms",
        "pass ms",
        "FLIP v gl4",
        "FLIP v truth",
        "PSNR truth",
        "FLIP v vis",
        "PSNR vis",
        "pareto"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<6} {:<7} {:<8} {:<18} {:>9.2} {:>9.2} {:>11} {:>12} {:>11} {:>10} {:>9} {:>6}\n",
            r.method,
            r.profile,
            r.tier,
            r.params,
            r.ao_time_ms,
            r.method_pass_ms,
            opt(r.flip_vs_gl4, 4),
            opt(r.flip_vs_truth, 4),
            opt(r.psnr_vs_truth, 2),
            opt(r.flip_vs_truth_visible, 4),
            opt(r.psnr_vs_truth_visible, 2),
            if r.pareto { "*" } else { "" }
        ));
    }
    s
}

/// The scene's mesh and tessellation level as `portloss run` resolves them.
pub(crate) fn scene_and_level(
    opts_scene: &str,
    size: Option<(u32, u32)>,
) -> Result<(Scene, Option<u32>)> {
    let mut scene = Scene::resolve(opts_scene)?;
    if let Some(size) = size {
        scene.size = size;
    }
    if scene.size.0 == 0 || scene.size.1 == 0 {
        bail!(
            "--size {}x{}: width and height must be at least 1",
            scene.size.0,
            scene.size.1
        );
    }
    let level = run::scene_tess_level(&scene)?;
    Ok((scene, level))
}

pub fn sweep(opts: &SweepOptions) -> Result<SweepSummary> {
    if opts.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let method = Method::parse(&opts.method)?;
    opts.ao_params.validate()?;
    let tiers: Vec<Tier> = if opts.tiers.is_empty() {
        vec![Tier::resolve("desktop")?]
    } else {
        opts.tiers
            .iter()
            .map(|t| Tier::resolve(t))
            .collect::<Result<_>>()?
    };
    let (scene, tess_level) = scene_and_level(&opts.scene, opts.size)?;
    let (width, height) = scene.size;
    let prepared = scene.load_mesh()?;
    let frame = FrameParams::from_camera(&prepared.camera, width, height);
    let configs = configurations(method, &opts.ao_params);
    let say = |msg: String| {
        if opts.progress {
            eprintln!("portloss: {msg}");
        }
    };
    say(format!(
        "sweep {} on `{}` at {width}x{height}: {} configurations under gl4 and webgl1 ({})",
        method.name(),
        scene.name,
        configs.len(),
        tiers
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    ));

    let headless = Headless::open()?;
    // gl4.
    let gl4 = {
        let ctx = headless.create(ProfileKind::Gl4)?;
        ctx.make_current()?;
        let mut gpu = Gl4Gpu::new(ctx.gl.clone())?;
        let tess: Option<Tessellation> = tess_level
            .map(|l| run::gl4_tessellation(&mut gpu, &prepared.mesh, l))
            .transpose()?;
        let (mesh, surface) = match &tess {
            Some(t) => (&t.mesh, &t.surface),
            None => (&prepared.mesh, &Surface::Triangles),
        };
        sweep_profile(
            &mut gpu,
            mesh,
            surface,
            &frame,
            method,
            &configs,
            opts.warmup_frames,
            opts.frames,
            &say,
        )
        .context("gl4 profile")?
    };
    // webgl1, per tier: one context each (tiers never share a gate).
    let mut webgl1 = Vec::new();
    for tier in &tiers {
        let ctx = headless.create(ProfileKind::Webgl1)?;
        ctx.make_current()?;
        let mut gpu = Webgl1Gpu::new(ctx.gl.clone(), tier.clone())?;
        let tess = tess_level
            .map(|l| run::webgl1_tessellation(&prepared.mesh, l, 1))
            .transpose()?;
        let (mesh, surface) = match &tess {
            Some(t) => (&t.mesh, &t.surface),
            None => (&prepared.mesh, &Surface::Triangles),
        };
        let s = sweep_profile(
            &mut gpu,
            mesh,
            surface,
            &frame,
            method,
            &configs,
            opts.warmup_frames,
            opts.frames,
            &say,
        )
        .with_context(|| format!("webgl1 profile, tier `{}`", tier.name))?;
        webgl1.push((tier.name.clone(), s));
    }

    // One truth for every row.
    let mut truth_mesh_note = None;
    let truth = if opts.truth {
        let (m, note) = run::truth_mesh(&prepared.mesh, tess_level)?;
        truth_mesh_note = Some(note);
        let cache_dir = opts
            .cache_dir
            .clone()
            .unwrap_or_else(|| run::default_cache_dir(&opts.out));
        Some(run::compute_truth(
            &TruthRequest {
                mesh: m.as_ref().unwrap_or(&prepared.mesh),
                camera: &prepared.camera,
                width,
                height,
                gbuffer: &gl4.gbuffer,
                params: &opts.ao_params,
                rays_per_pixel: opts.truth_rays,
            },
            &cache_dir,
            &say,
        )?)
    } else {
        None
    };

    let mut rows = Vec::new();
    let mut push =
        |profile: &str, tier: &str, ci: usize, ao: &[f32], times: &[PassTime]| -> Result<()> {
            let p = &configs[ci];
            let vs_gl4 = if profile == "gl4" {
                None
            } else {
                Some(metrics::compare_grey(
                    width,
                    height,
                    &gl4.results[ci].0,
                    ao,
                )?)
            };
            let vs_truth = truth
                .as_ref()
                .map(|t| metrics::compare_grey(width, height, &t.ao, ao))
                .transpose()?;
            let vs_visible = truth
                .as_ref()
                .map(|t| metrics::compare_grey(width, height, &t.ao_visible, ao))
                .transpose()?;
            rows.push(SweepRow {
                method: method.name().into(),
                profile: profile.into(),
                tier: tier.into(),
                params: config_label(method, p),
                ssao_samples: (method == Method::Ssao).then_some(p.ssao_samples),
                hbao_directions: (method != Method::Ssao).then_some(p.hbao_directions),
                hbao_steps: (method != Method::Ssao).then_some(p.hbao_steps),
                ao_time_ms: frame_median(times),
                method_pass_ms: times
                    .iter()
                    .find(|t| t.pass == method.name())
                    .map(|t| t.median_ms)
                    .unwrap_or(f64::NAN),
                flip_vs_gl4: vs_gl4.as_ref().map(|m| m.flip_mean),
                flip_p99_vs_gl4: vs_gl4.as_ref().map(|m| m.flip_p99),
                psnr_vs_gl4: vs_gl4.as_ref().and_then(|m| m.psnr_db),
                flip_vs_truth: vs_truth.as_ref().map(|m| m.flip_mean),
                flip_p99_vs_truth: vs_truth.as_ref().map(|m| m.flip_p99),
                psnr_vs_truth: vs_truth.as_ref().and_then(|m| m.psnr_db),
                ssim_vs_truth: vs_truth.as_ref().map(|m| m.ssim),
                max_abs_vs_truth: vs_truth.as_ref().map(|m| m.max_abs),
                nonfinite: ao.iter().filter(|v| !v.is_finite()).count(),
                pareto: false,
                flip_vs_truth_visible: vs_visible.as_ref().map(|m| m.flip_mean),
                psnr_vs_truth_visible: vs_visible.as_ref().and_then(|m| m.psnr_db),
                times: times.to_vec(),
            });
            Ok(())
        };
    for (ci, (ao, times)) in gl4.results.iter().enumerate() {
        push("gl4", "-", ci, ao, times)?;
    }
    for (tier, s) in &webgl1 {
        for (ci, (ao, times)) in s.results.iter().enumerate() {
            push("webgl1", tier, ci, ao, times)?;
        }
    }
    mark_pareto(&mut rows);

    let staged = StagedDir::new(&opts.out)?;
    staged.write("sweep.csv", csv(&rows).as_bytes())?;
    let record = SweepRecord {
        portloss_version: env!("CARGO_PKG_VERSION"),
        scene: &scene.name,
        size: [width, height],
        method: method.name(),
        tiers: &opts.tiers,
        base_params: opts.ao_params,
        timing: serde_json::json!({
            "clock": timing::CLOCK,
            "warmup_frames": opts.warmup_frames,
            "measured_frames": opts.frames,
            "statistic": "median over measured frames of linearize-depth + method + blur + composite (the geometry pass is drawn once, not timed)",
        }),
        truth: truth.as_ref().map(|t| t.summary()),
        truth_mesh: truth_mesh_note,
        pareto: "per profile and tier: no other row has ao_time_ms <= and flip_vs_truth <= with one strictly smaller",
        rows: &rows,
    };
    let json = serde_json::to_string_pretty(&record).context("cannot serialize sweep.json")?;
    staged.write("sweep.json", json.as_bytes())?;
    let out = staged.commit()?;
    Ok(SweepSummary { out, rows, truth })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(profile: &str, t: f64, f: Option<f64>) -> SweepRow {
        SweepRow {
            method: "hbao".into(),
            profile: profile.into(),
            tier: "-".into(),
            params: String::new(),
            ssao_samples: None,
            hbao_directions: None,
            hbao_steps: None,
            ao_time_ms: t,
            method_pass_ms: t,
            flip_vs_gl4: None,
            flip_p99_vs_gl4: None,
            psnr_vs_gl4: None,
            flip_vs_truth: f,
            flip_p99_vs_truth: None,
            psnr_vs_truth: None,
            ssim_vs_truth: None,
            max_abs_vs_truth: None,
            nonfinite: 0,
            pareto: false,
            flip_vs_truth_visible: None,
            psnr_vs_truth_visible: None,
            times: vec![],
        }
    }

    #[test]
    fn pareto_front_per_profile() {
        let mut rows = vec![
            row("gl4", 1.0, Some(0.3)),
            row("gl4", 2.0, Some(0.2)),
            row("gl4", 3.0, Some(0.25)), // dominated by (2, 0.2)
            row("gl4", 4.0, Some(0.1)),
            row("webgl1", 10.0, Some(0.5)), // alone in its group
            row("webgl1", 11.0, None),
        ];
        mark_pareto(&mut rows);
        let p: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
        assert_eq!(p, vec![true, true, false, true, true, false]);
    }

    #[test]
    fn configurations_match_the_issue() {
        let b = AoParams::default();
        let s: Vec<u32> = configurations(Method::Ssao, &b)
            .iter()
            .map(|p| p.ssao_samples)
            .collect();
        assert_eq!(s, vec![8, 16, 32, 64]);
        let h: Vec<(u32, u32)> = configurations(Method::HbaoPlus, &b)
            .iter()
            .map(|p| (p.hbao_directions, p.hbao_steps))
            .collect();
        assert_eq!(h, vec![(4, 4), (8, 4), (8, 8), (16, 8)]);
    }
}
