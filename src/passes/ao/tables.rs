//! The fixed-seed random tables of the AO passes, built once on the CPU and handed unchanged to
//! both profiles: the SSAO hemisphere kernel and 4×4 rotation noise, the HBAO / HBAO+ 4×4
//! jitter.
//!
//! Every value is quantized to 16-bit fixed point on [-1, 1] (`q / 65535 · 2 − 1`) *before* it
//! reaches any profile, so that a float texture (gl4, webgl1 with OES_texture_float) and the
//! RGBA8 fallback (two bytes a value, hi then lo; tiers without float textures) hold the same
//! numbers. The RGBA8 decode `((hi + lo/256) · 256/65535) · 2 − 1` is exact to float rounding
//! with highp / fp32; where mediump really is fp16 only about 11 of the 16 bits survive it.
//!
//! Tables and layouts (texel coordinates in GL order, y = 0 at the bottom):
//! - SSAO kernel: `ssao_samples` points in the unit hemisphere around +Z (tangent space).
//!   Direction cosine-weighted, length `sqrt(u)` (u, the polar and the azimuth variable each
//!   stratified over the samples: a seeded Latin hypercube), so that a
//!   sample at distance t·R is behind a surface at distance d with probability
//!   `1 − d²/R² = W(d)`: the fraction of occluded samples estimates the obscurance of
//!   [`super::AoParams`]. Float: `N×1`, texel i = (x, y, z, 0). RGBA8: `2N×1`, texel 2i =
//!   (x, y), 2i+1 = (z, 0), two bytes each.
//! - SSAO noise: 4×4 rotations about the normal, texel (x, y) = (cos a, sin a, 0, 0), a uniform
//!   in [0, 2π). RGBA8: 4×4, (cos, sin) two bytes each. Read at `gl_FragCoord mod 4`.
//! - HBAO jitter: 4×4, texel (x, y) = (cos a, sin a, r, 0) with a uniform in
//!   [0, 2π / directions) (rotation of the direction set) and r uniform in [0, 1) (start of the
//!   ray within the first step), as nvpro-samples gl_ssao. RGBA8: 8×4, texel (2x, y) =
//!   (cos, sin), (2x + 1, y) = (2r − 1, 0). HBAO reads it at `gl_FragCoord mod 4`; HBAO+ slice
//!   `4·(y mod 4) + (x mod 4)` gets entry (x mod 4, y mod 4) as a per-draw constant, so every
//!   pixel has the same jitter under both methods.

use super::{AoParams, SplitMix64};
use serde_json::{json, Value};
use std::f32::consts::TAU;

/// Stream separators: each table has its own generator, so changing the kernel size does not
/// change the noise or the jitter.
const KERNEL_STREAM: u64 = 0x55A0_0000_0000_0001;
const NOISE_STREAM: u64 = 0x401E_0000_0000_0002;
const JITTER_STREAM: u64 = 0x7177_0000_0000_0003;

/// 16-bit fixed point on [-1, 1]: the stored integer.
pub fn quantize_q(v: f32) -> u16 {
    (((v.clamp(-1.0, 1.0) as f64 + 1.0) * 0.5 * 65535.0).round()) as u16
}

/// The value a 16-bit code stands for.
pub fn dequantize(q: u16) -> f32 {
    (q as f64 / 65535.0 * 2.0 - 1.0) as f32
}

/// `v` rounded to the 16-bit grid every profile sees.
pub fn quantize(v: f32) -> f32 {
    dequantize(quantize_q(v))
}

fn push16(out: &mut Vec<u8>, v: f32) {
    let q = quantize_q(v);
    out.push((q >> 8) as u8);
    out.push((q & 0xFF) as u8);
}

/// 0..n in a seeded random order (Fisher–Yates).
fn shuffled(n: usize, rng: &mut SplitMix64) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
    v
}

#[derive(Debug, Clone, PartialEq)]
pub struct AoTables {
    /// Tangent-space kernel points, |k| ≤ 1, k.z ≥ 0 (quantized).
    pub ssao_kernel: Vec<[f32; 3]>,
    /// (cos, sin) of 16 rotations, entry x + 4y (quantized).
    pub ssao_noise: Vec<[f32; 2]>,
    /// (cos, sin, r) of 16 jitters, entry x + 4y (quantized; r = (q + 1) / 2 of the stored q).
    pub hbao_jitter: Vec<[f32; 3]>,
}

impl AoTables {
    pub fn new(params: &AoParams) -> AoTables {
        let n = params.ssao_samples.max(1) as usize;
        let mut rng = SplitMix64(params.seed ^ KERNEL_STREAM);
        // A Latin hypercube: length², polar and azimuth each stratified over the samples (the
        // strata of the last two shuffled), so that a 16-sample kernel is not one lucky or
        // unlucky draw.
        let polar = shuffled(n, &mut rng);
        let azimuth = shuffled(n, &mut rng);
        let mut ssao_kernel = Vec::with_capacity(n);
        for i in 0..n {
            let u_len = (i as f32 + rng.next_f32()) / n as f32;
            let u1 = (polar[i] as f32 + rng.next_f32()) / n as f32;
            let u2 = (azimuth[i] as f32 + rng.next_f32()) / n as f32;
            let r = u1.sqrt();
            let phi = TAU * u2;
            let dir = [r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt()];
            let len = u_len.sqrt();
            ssao_kernel.push(dir.map(|c| quantize(c * len)));
        }
        let mut rng = SplitMix64(params.seed ^ NOISE_STREAM);
        let ssao_noise = (0..16)
            .map(|_| {
                let a = TAU * rng.next_f32();
                [quantize(a.cos()), quantize(a.sin())]
            })
            .collect();
        let dirs = params.hbao_directions.max(1) as f32;
        let mut rng = SplitMix64(params.seed ^ JITTER_STREAM);
        let hbao_jitter = (0..16)
            .map(|_| {
                let a = TAU * rng.next_f32() / dirs;
                let r = rng.next_f32();
                [
                    quantize(a.cos()),
                    quantize(a.sin()),
                    (quantize(r * 2.0 - 1.0) + 1.0) * 0.5,
                ]
            })
            .collect();
        AoTables {
            ssao_kernel,
            ssao_noise,
            hbao_jitter,
        }
    }

    /// Kernel as float texels: (width, height, RGBA values).
    pub fn kernel_f32(&self) -> (u32, u32, Vec<f32>) {
        let v = self
            .ssao_kernel
            .iter()
            .flat_map(|k| [k[0], k[1], k[2], 0.0])
            .collect();
        (self.ssao_kernel.len() as u32, 1, v)
    }

    /// Kernel as RGBA8 texels, two bytes a value.
    pub fn kernel_rgba8(&self) -> (u32, u32, Vec<u8>) {
        let mut v = Vec::new();
        for k in &self.ssao_kernel {
            push16(&mut v, k[0]);
            push16(&mut v, k[1]);
            push16(&mut v, k[2]);
            push16(&mut v, 0.0);
        }
        (self.ssao_kernel.len() as u32 * 2, 1, v)
    }

    pub fn noise_f32(&self) -> (u32, u32, Vec<f32>) {
        let v = self
            .ssao_noise
            .iter()
            .flat_map(|r| [r[0], r[1], 0.0, 0.0])
            .collect();
        (4, 4, v)
    }

    pub fn noise_rgba8(&self) -> (u32, u32, Vec<u8>) {
        let mut v = Vec::new();
        for r in &self.ssao_noise {
            push16(&mut v, r[0]);
            push16(&mut v, r[1]);
        }
        (4, 4, v)
    }

    pub fn jitter_f32(&self) -> (u32, u32, Vec<f32>) {
        let v = self
            .hbao_jitter
            .iter()
            .flat_map(|j| [j[0], j[1], j[2], 0.0])
            .collect();
        (4, 4, v)
    }

    pub fn jitter_rgba8(&self) -> (u32, u32, Vec<u8>) {
        let mut v = Vec::new();
        for row in self.hbao_jitter.chunks_exact(4) {
            for j in row {
                push16(&mut v, j[0]);
                push16(&mut v, j[1]);
                push16(&mut v, j[2] * 2.0 - 1.0);
                push16(&mut v, 0.0);
            }
        }
        (8, 4, v)
    }

    /// The SSAO tables for the run record.
    pub fn ssao_json(&self) -> Value {
        json!({
            "kernel_tangent_space": self.ssao_kernel,
            "noise_cos_sin_4x4": self.ssao_noise,
            "quantization": "16-bit fixed point on [-1, 1], the same numbers on every profile",
        })
    }

    pub fn jitter_json(&self) -> Value {
        json!({
            "jitter_cos_sin_r_4x4": self.hbao_jitter,
            "quantization": "16-bit fixed point on [-1, 1] (r stored as 2r - 1), the same numbers on every profile",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_deterministic_and_in_range() {
        let p = AoParams::default();
        let (a, b) = (AoTables::new(&p), AoTables::new(&p));
        assert_eq!(a, b);
        assert_eq!(a.ssao_kernel.len(), 16);
        for k in &a.ssao_kernel {
            let len = (k[0] * k[0] + k[1] * k[1] + k[2] * k[2]).sqrt();
            assert!(len <= 1.0 + 1e-4 && k[2] >= 0.0, "{k:?}");
        }
        for j in &a.hbao_jitter {
            assert!((j[0] * j[0] + j[1] * j[1] - 1.0).abs() < 1e-3);
            assert!((0.0..=1.0).contains(&j[2]));
        }
        let other = AoTables::new(&AoParams {
            seed: 1,
            ..AoParams::default()
        });
        assert_ne!(a.ssao_kernel, other.ssao_kernel);
    }

    #[test]
    fn rgba8_encoding_decodes_to_the_float_table() {
        let t = AoTables::new(&AoParams::default());
        let (_, _, f) = t.kernel_f32();
        let (_, _, b) = t.kernel_rgba8();
        // Two bytes a value, four values a kernel sample (x, y, z, 0): the decode of the shader.
        for (i, v) in f.iter().enumerate() {
            let (hi, lo) = (b[2 * i] as f64, b[2 * i + 1] as f64);
            let d = ((hi + lo / 256.0) * 256.0 / 65535.0) * 2.0 - 1.0;
            let want = if i % 4 == 3 { quantize(0.0) } else { *v };
            assert!((d as f32 - want).abs() < 1e-6, "{i}: {d} vs {want}");
        }
    }

    #[test]
    fn kernel_lengths_follow_the_falloff() {
        // P(|k| > d) = 1 - d² for the stratified lengths: the mean of |k|² is about 1/2.
        let t = AoTables::new(&AoParams {
            ssao_samples: 256,
            ..AoParams::default()
        });
        let mean: f32 = t
            .ssao_kernel
            .iter()
            .map(|k| k[0] * k[0] + k[1] * k[1] + k[2] * k[2])
            .sum::<f32>()
            / 256.0;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }
}
