//! Pass timing with the CPU clock around `glFinish` (docs/DESIGN.md §4): on llvmpipe GL timer queries
//! do not measure a pass, so every pass is fenced by a finish before and after.

use crate::render::Gpu;
use crate::scene::PassId;
use anyhow::{bail, Result};
use serde::Serialize;
use std::sync::OnceLock;
use std::time::Instant;

/// The clock named in every run record.
pub const CLOCK: &str = "cpu-wall (std::time::Instant) around glFinish before and after each pass";

/// Samples of one timed thing (a pass, or a cost outside the frame) and their median.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timed<K> {
    pub pass: K,
    pub median_ms: f64,
    pub samples_ms: Vec<f64>,
}

impl<K> Timed<K> {
    pub fn from_samples(pass: K, samples_ms: Vec<f64>) -> Timed<K> {
        Timed {
            pass,
            median_ms: median(&samples_ms),
            samples_ms,
        }
    }
}

/// A pass's times over the measured frames.
pub type PassTime = Timed<PassId>;

/// Costs paid outside the frame, when the scene or its tessellation level changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum OutsideFrame {
    /// Uploading the mesh the geometry pass draws.
    #[serde(rename = "upload")]
    Upload,
    /// webgl1's CPU PN tessellation, once per level change.
    #[serde(rename = "tessellate (cpu, per level change)")]
    CpuTessellation,
}

pub type OutsideFrameTime = Timed<OutsideFrame>;

/// Per-pass samples of one profile's frames.
#[derive(Debug, Default)]
pub struct PassTimer {
    /// Milliseconds per pass, one sample a measured frame, passes in the order they first ran.
    samples: Vec<(PassId, Vec<f64>)>,
    /// Whether this frame is recorded (false during warm-up).
    pub recording: bool,
}

impl PassTimer {
    pub fn new() -> PassTimer {
        PassTimer::default()
    }

    /// Run `pass` fenced by glFinish and record its wall time under `id`.
    pub fn time<T>(
        &mut self,
        gpu: &mut dyn Gpu,
        id: PassId,
        pass: impl FnOnce(&mut dyn Gpu) -> Result<T>,
    ) -> Result<T> {
        gpu.finish();
        let start = Instant::now();
        let out = pass(gpu)?;
        if fault_after(id) {
            gpu.provoke_gl_error();
        }
        gpu.finish();
        let ms = start.elapsed().as_secs_f64() * 1e3;
        if let Some(code) = gpu.gl_error() {
            bail!(
                "the driver raised {} during the {} pass: it refused a call the pass made, so \
                 the pass's output cannot be trusted; stopped before writing anything",
                gl_error_name(code),
                id.name()
            );
        }
        if self.recording {
            match self.samples.iter_mut().find(|(p, _)| *p == id) {
                Some((_, s)) => s.push(ms),
                None => self.samples.push((id, vec![ms])),
            }
        }
        // Outside the timed span: a traced run's read-back at the pass's mark costs no pass time.
        gpu.pass_end(id)?;
        Ok(out)
    }

    pub fn summary(&self) -> Vec<PassTime> {
        self.samples
            .iter()
            .map(|(id, s)| PassTime::from_samples(*id, s.clone()))
            .collect()
    }
}

/// Whether `PORTLOSS_FAULT=gl-error:PASS` names this pass: the test hook that makes the driver
/// raise a GL error after it (read once; unset in normal use).
fn fault_after(id: PassId) -> bool {
    static FAULT: OnceLock<Option<String>> = OnceLock::new();
    let fault = FAULT.get_or_init(|| std::env::var("PORTLOSS_FAULT").ok());
    fault.as_deref().and_then(|f| f.strip_prefix("gl-error:")) == Some(id.name())
}

/// A GL error code by its name.
fn gl_error_name(code: u32) -> String {
    let name = match code {
        glow::INVALID_ENUM => "GL_INVALID_ENUM",
        glow::INVALID_VALUE => "GL_INVALID_VALUE",
        glow::INVALID_OPERATION => "GL_INVALID_OPERATION",
        glow::INVALID_FRAMEBUFFER_OPERATION => "GL_INVALID_FRAMEBUFFER_OPERATION",
        glow::OUT_OF_MEMORY => "GL_OUT_OF_MEMORY",
        _ => "a GL error",
    };
    format!("{name} (0x{code:04X})")
}

/// Median of a sample (mean of the middle two for even counts); NaN for an empty one.
pub fn median(samples: &[f64]) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    let mut v = samples.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let mid = v.len() / 2;
    if v.len() % 2 == 1 {
        v[mid]
    } else {
        (v[mid - 1] + v[mid]) / 2.0
    }
}

/// Median over frames of the sum of the passes' times in each frame. The frames are the first
/// pass's; a pass with fewer samples adds nothing to the frames it lacks.
pub fn frame_median<'a>(passes: impl IntoIterator<Item = &'a PassTime>) -> f64 {
    let passes: Vec<&PassTime> = passes.into_iter().collect();
    let frames = passes.first().map(|t| t.samples_ms.len()).unwrap_or(0);
    let per_frame: Vec<f64> = (0..frames)
        .map(|i| {
            passes
                .iter()
                .map(|t| t.samples_ms.get(i).copied().unwrap_or(0.0))
                .sum()
        })
        .collect();
    median(&per_frame)
}

/// Several rounds of one pass list as one set of samples per pass (frames stay aligned across
/// passes, which [`frame_median`] relies on), medians recomputed.
pub fn merge_rounds(rounds: &[Vec<PassTime>]) -> Vec<PassTime> {
    let mut merged: Vec<(PassId, Vec<f64>)> = Vec::new();
    for round in rounds {
        for t in round {
            match merged.iter_mut().find(|(p, _)| *p == t.pass) {
                Some((_, s)) => s.extend(&t.samples_ms),
                None => merged.push((t.pass, t.samples_ms.clone())),
            }
        }
    }
    merged
        .into_iter()
        .map(|(p, s)| PassTime::from_samples(p, s))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_even_and_unsorted_samples() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    fn pt(pass: PassId, samples: &[f64]) -> PassTime {
        PassTime::from_samples(pass, samples.to_vec())
    }

    #[test]
    fn rounds_merge_per_pass_keeping_frames_aligned() {
        let merged = merge_rounds(&[
            vec![
                pt(PassId::Hbao, &[1.0, 2.0]),
                pt(PassId::Blur, &[10.0, 20.0]),
            ],
            vec![pt(PassId::Hbao, &[9.0]), pt(PassId::Blur, &[90.0])],
        ]);
        assert_eq!(merged.len(), 2);
        assert_eq!(merged[0].samples_ms, vec![1.0, 2.0, 9.0]);
        assert_eq!(merged[0].median_ms, 2.0);
        assert_eq!(merged[1].samples_ms, vec![10.0, 20.0, 90.0]);
        // Per frame sums 11, 22, 99: median 22.
        assert_eq!(frame_median(&merged), 22.0);
    }

    #[test]
    fn outside_frame_costs_keep_their_record_names() {
        let t = OutsideFrameTime::from_samples(OutsideFrame::CpuTessellation, vec![1.0]);
        let v = serde_json::to_value(&t).unwrap();
        assert_eq!(v["pass"], "tessellate (cpu, per level change)");
        assert_eq!(
            serde_json::to_value(OutsideFrame::Upload).unwrap(),
            "upload"
        );
    }
}
