//! `portloss bench ao`: per-pass times of SSAO, HBAO and HBAO+ at the default parameters under
//! gl4 and webgl1 (each tier asked for), with the ratios HBAO+/HBAO and webgl1/gl4.
//!
//! Every profile's context, G-buffer and mesh are set up once; then the measurement runs in
//! `rounds` rounds, each timing every (profile, method) pair for `frames` frames after
//! `warmup` untimed ones. A row's figures are medians over all its frames of all rounds. The
//! rounds are there because this machine is shared: a slow minute then lands on every row
//! rather than on whichever ran during it, so the ratios stay comparable.

use crate::context::{GlContext, Headless};
use crate::measure::timing::{self, PassTime};
use crate::passes::ao::{AoParams, Method};
use crate::passes::geometry::{GeometryPass, Surface};
use crate::passes::FrameParams;
use crate::profile::{ProfileKind, Tier};
use crate::render::gl4::Gl4Gpu;
use crate::render::webgl1::Webgl1Gpu;
use crate::render::{Gpu, GpuMesh};
use crate::run::{self, Tessellation};
use crate::sweep::{frame_median, scene_and_level, time_ao};
use anyhow::{bail, Context, Result};
use serde::Serialize;

#[derive(Debug, Clone)]
pub struct BenchAoOptions {
    pub scene: String,
    pub size: Option<(u32, u32)>,
    /// webgl1 tiers; each gives its own webgl1 rows.
    pub tiers: Vec<String>,
    /// Untimed frames before each (profile, method) block.
    pub warmup_frames: usize,
    /// Timed frames per block and round.
    pub frames: usize,
    pub rounds: usize,
    pub progress: bool,
    pub ao_params: AoParams,
}

impl Default for BenchAoOptions {
    fn default() -> Self {
        BenchAoOptions {
            scene: "hall".into(),
            size: Some((1920, 1080)),
            tiers: vec!["desktop".into(), "min".into()],
            warmup_frames: 1,
            frames: 3,
            rounds: 3,
            progress: true,
            ao_params: AoParams::default(),
        }
    }
}

/// One method under one profile (and tier): per-pass medians over every timed frame.
#[derive(Debug, Clone, Serialize)]
pub struct BenchAoRow {
    pub method: String,
    pub profile: String,
    /// The webgl1 tier; "-" for gl4.
    pub tier: String,
    /// Median over frames of linearize-depth + method + blur + composite.
    pub ao_ms: f64,
    pub passes: Vec<PassTime>,
}

/// A ratio of two rows' `ao_ms`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchAoRatio {
    /// "hbao+/hbao" (same profile and tier) or "webgl1/gl4" (same method).
    pub ratio: String,
    pub method: String,
    pub profile: String,
    pub tier: String,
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
    pub ao_params: AoParams,
    pub rows: Vec<BenchAoRow>,
    pub ratios: Vec<BenchAoRatio>,
}

const METHODS: [Method; 3] = [Method::Ssao, Method::Hbao, Method::HbaoPlus];

/// One profile (and tier) set up for timing: its context, the scene drawn into its G-buffer.
struct Subject {
    profile: &'static str,
    tier: String,
    ctx: GlContext,
    gpu: Box<dyn Gpu>,
    geometry: GeometryPass,
    mesh: GpuMesh,
    /// Per method, the per-round pass times.
    times: Vec<Vec<Vec<PassTime>>>,
}

impl Subject {
    /// Draws `mesh` (tessellated as `tess` says) into a new G-buffer on `gpu`.
    fn new(
        profile: &'static str,
        tier: String,
        ctx: GlContext,
        mut gpu: Box<dyn Gpu>,
        tess: Option<&Tessellation>,
        mesh: &crate::scene::Mesh,
        frame: &FrameParams,
    ) -> Result<Subject> {
        let (mesh, surface) = match tess {
            Some(t) => (&t.mesh, &t.surface),
            None => (mesh, &Surface::Triangles),
        };
        let geometry = GeometryPass::new(gpu.as_mut(), frame.width, frame.height)?;
        let gpu_mesh = gpu.upload_mesh(mesh)?;
        geometry.draw_surface(gpu.as_mut(), &gpu_mesh, frame, surface)?;
        gpu.finish();
        Ok(Subject {
            profile,
            tier,
            ctx,
            gpu,
            geometry,
            mesh: gpu_mesh,
            times: vec![Vec::new(); METHODS.len()],
        })
    }

    fn label(&self) -> String {
        match self.profile {
            "gl4" => "gl4".into(),
            p => format!("{p} ({})", self.tier),
        }
    }
}

pub fn bench_ao(opts: &BenchAoOptions) -> Result<BenchAoReport> {
    if opts.frames == 0 || opts.rounds == 0 {
        bail!("--frames and --rounds must be at least 1");
    }
    opts.ao_params.validate()?;
    let tiers: Vec<Tier> = opts
        .tiers
        .iter()
        .map(|t| Tier::resolve(t))
        .collect::<Result<_>>()?;
    let (scene, tess_level) = scene_and_level(&opts.scene, opts.size)?;
    let (width, height) = scene.size;
    let prepared = scene.load_mesh()?;
    let frame = FrameParams::from_camera(&prepared.camera, width, height);
    let say = |msg: String| {
        if opts.progress {
            eprintln!("portloss: {msg}");
        }
    };

    let headless = Headless::open()?;
    let mut subjects = Vec::new();
    {
        let ctx = headless.create(ProfileKind::Gl4)?;
        ctx.make_current()?;
        let mut gpu = Gl4Gpu::new(ctx.gl.clone())?;
        let tess = tess_level
            .map(|l| run::gl4_tessellation(&mut gpu, &prepared.mesh, l))
            .transpose()?;
        let gpu: Box<dyn Gpu> = Box::new(gpu);
        let s = Subject::new(
            "gl4",
            "-".into(),
            ctx,
            gpu,
            tess.as_ref(),
            &prepared.mesh,
            &frame,
        )?;
        subjects.push(s);
    }
    let webgl1_tess = tess_level
        .map(|l| run::webgl1_tessellation(&prepared.mesh, l, 1))
        .transpose()?;
    for tier in &tiers {
        let ctx = headless.create(ProfileKind::Webgl1)?;
        ctx.make_current()?;
        let gpu: Box<dyn Gpu> = Box::new(Webgl1Gpu::new(ctx.gl.clone(), tier.clone())?);
        let s = Subject::new(
            "webgl1",
            tier.name.clone(),
            ctx,
            gpu,
            webgl1_tess.as_ref(),
            &prepared.mesh,
            &frame,
        )
        .with_context(|| format!("webgl1 profile, tier `{}`", tier.name))?;
        subjects.push(s);
    }

    for round in 0..opts.rounds {
        for s in &mut subjects {
            s.ctx.make_current()?;
            for (i, &m) in METHODS.iter().enumerate() {
                let (_, t) = time_ao(
                    s.gpu.as_mut(),
                    &s.geometry,
                    &frame,
                    m,
                    &opts.ao_params,
                    opts.warmup_frames,
                    opts.frames,
                    false,
                )
                .with_context(|| format!("{}: {}", s.label(), m.name()))?;
                say(format!(
                    "round {}/{}: {} {}: {:.2} ms",
                    round + 1,
                    opts.rounds,
                    s.label(),
                    m.name(),
                    frame_median(&t)
                ));
                s.times[i].push(t);
            }
        }
    }

    let mut rows = Vec::new();
    for mut s in subjects {
        for (i, m) in METHODS.iter().enumerate() {
            let passes = merge_rounds(&s.times[i]);
            rows.push(BenchAoRow {
                method: m.name().into(),
                profile: s.profile.into(),
                tier: s.tier.clone(),
                ao_ms: frame_median(&passes),
                passes,
            });
        }
        s.ctx.make_current()?;
        s.gpu.delete_mesh(s.mesh);
        s.geometry.delete(s.gpu.as_mut());
    }
    let ratios = ratios(&rows, &tiers);
    Ok(BenchAoReport {
        scene: scene.name.clone(),
        size: [width, height],
        clock: timing::CLOCK,
        warmup_frames: opts.warmup_frames,
        frames: opts.frames,
        rounds: opts.rounds,
        ao_params: opts.ao_params,
        rows,
        ratios,
    })
}

/// One row's rounds as one set of samples per pass (frames stay aligned across passes, which
/// [`frame_median`] relies on), medians recomputed.
fn merge_rounds(rounds: &[Vec<PassTime>]) -> Vec<PassTime> {
    let mut merged: Vec<PassTime> = Vec::new();
    for round in rounds {
        for t in round {
            match merged.iter_mut().find(|m| m.pass == t.pass) {
                Some(m) => m.samples_ms.extend(&t.samples_ms),
                None => merged.push(t.clone()),
            }
        }
    }
    for m in &mut merged {
        m.median_ms = timing::median(&m.samples_ms);
    }
    merged
}

/// HBAO+/HBAO per profile and tier; webgl1/gl4 per tier and method.
fn ratios(rows: &[BenchAoRow], tiers: &[Tier]) -> Vec<BenchAoRatio> {
    let find = |m: &str, p: &str, t: &str| {
        rows.iter()
            .find(|r| r.method == m && r.profile == p && r.tier == t)
            .map(|r| r.ao_ms)
    };
    let mut out = Vec::new();
    let mut groups: Vec<(String, String)> = vec![("gl4".into(), "-".into())];
    groups.extend(tiers.iter().map(|t| ("webgl1".to_string(), t.name.clone())));
    for (p, t) in &groups {
        if let (Some(a), Some(b)) = (find("hbao+", p, t), find("hbao", p, t)) {
            out.push(BenchAoRatio {
                ratio: "hbao+/hbao".into(),
                method: "hbao+".into(),
                profile: p.clone(),
                tier: t.clone(),
                value: a / b,
            });
        }
    }
    for t in tiers {
        for m in METHODS {
            if let (Some(a), Some(b)) = (
                find(m.name(), "webgl1", &t.name),
                find(m.name(), "gl4", "-"),
            ) {
                out.push(BenchAoRatio {
                    ratio: "webgl1/gl4".into(),
                    method: m.name().into(),
                    profile: "webgl1".into(),
                    tier: t.name.clone(),
                    value: a / b,
                });
            }
        }
    }
    out
}

/// [`bench_ao`]'s report as a printed table.
pub fn format_bench_ao(report: &BenchAoReport) -> String {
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
    s.push_str(&format!(
        "{:<6} {:<7} {:<8} {:>9} {:>10} {:>9} {:>9} {:>10}\n",
        "method", "profile", "tier", "AO ms", "linearize", "method", "blur", "composite"
    ));
    for r in &report.rows {
        let pass = |name: &str| {
            r.passes
                .iter()
                .find(|t| t.pass == name)
                .map(|t| format!("{:.2}", t.median_ms))
                .unwrap_or_default()
        };
        s.push_str(&format!(
            "{:<6} {:<7} {:<8} {:>9.2} {:>10} {:>9} {:>9} {:>10}\n",
            r.method,
            r.profile,
            r.tier,
            r.ao_ms,
            pass("linearize-depth"),
            pass(&r.method),
            pass("blur"),
            pass("composite")
        ));
    }
    for q in &report.ratios {
        s.push_str(&format!(
            "{:<11} {:<6} {:<7} {:<8} {:.2}\n",
            q.ratio, q.method, q.profile, q.tier, q.value
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(pass: &str, samples: &[f64]) -> PassTime {
        PassTime {
            pass: pass.into(),
            median_ms: timing::median(samples),
            samples_ms: samples.to_vec(),
        }
    }

    #[test]
    fn rounds_merge_per_pass_keeping_frames_aligned() {
        let merged = merge_rounds(&[
            vec![pt("a", &[1.0, 2.0]), pt("b", &[10.0, 20.0])],
            vec![pt("a", &[9.0]), pt("b", &[90.0])],
        ]);
        assert_eq!(merged.len(), 2);
        assert_eq!(merged[0].samples_ms, vec![1.0, 2.0, 9.0]);
        assert_eq!(merged[0].median_ms, 2.0);
        assert_eq!(merged[1].samples_ms, vec![10.0, 20.0, 90.0]);
        // Per frame sums 11, 22, 99: median 22.
        assert_eq!(frame_median(&merged), 22.0);
    }
}
