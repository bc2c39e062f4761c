//! Pass timing with the CPU clock around `glFinish` (DESIGN.md §4): on llvmpipe GL timer queries
//! do not measure a pass, so every pass is fenced by a finish before and after.

use crate::render::Gpu;
use anyhow::Result;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// The clock named in every run record.
pub const CLOCK: &str = "cpu-wall (std::time::Instant) around glFinish before and after each pass";

/// Per-pass samples of one profile's frames.
#[derive(Debug, Default)]
pub struct PassTimer {
    /// Pass name -> milliseconds, one sample a measured frame.
    samples: BTreeMap<String, Vec<f64>>,
    /// Pass names in the order they first ran.
    order: Vec<String>,
    /// Whether this frame is recorded (false during warm-up).
    pub recording: bool,
}

impl PassTimer {
    pub fn new() -> PassTimer {
        PassTimer::default()
    }

    /// Run `pass` fenced by glFinish and record its wall time under `name`.
    pub fn time<T>(
        &mut self,
        gpu: &mut dyn Gpu,
        name: &str,
        pass: impl FnOnce(&mut dyn Gpu) -> Result<T>,
    ) -> Result<T> {
        gpu.finish();
        let start = Instant::now();
        let out = pass(gpu)?;
        gpu.finish();
        let ms = start.elapsed().as_secs_f64() * 1e3;
        if self.recording {
            if !self.samples.contains_key(name) {
                self.order.push(name.to_string());
            }
            self.samples.entry(name.to_string()).or_default().push(ms);
        }
        Ok(out)
    }

    pub fn summary(&self) -> Vec<PassTime> {
        self.order
            .iter()
            .map(|name| {
                let s = &self.samples[name];
                PassTime {
                    pass: name.clone(),
                    median_ms: median(s),
                    samples_ms: s.clone(),
                }
            })
            .collect()
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct PassTime {
    pub pass: String,
    pub median_ms: f64,
    pub samples_ms: Vec<f64>,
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

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn median_of_odd_even_and_unsorted_samples() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }
}
