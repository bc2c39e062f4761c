//! Cosine-weighted hemisphere directions from a low-discrepancy point sequence.
//!
//! One pixel's rays are K independent *replicates*, each the Sobol' (0, 2)-sequence
//! (φ₂(i), σ₂(i)) (van der Corput in base 2 and Sobol's second dimension) randomized by its
//! own uniform random digital shift (an XOR of both coordinates' bits), mapped to the disk by
//! Shirley–Chiu's concentric map and lifted to the hemisphere (Malley's method: the lifted
//! direction has density cosθ/π). A sequence rather than a fixed-size set (the Hammersley set
//! served before) because the adaptive truth extends every replicate until the pixel's error is
//! small enough: every prefix of the sequence is well spread, and each prefix of 2^m points is a
//! (0, m, 2)-net, as stratified as an 2^m-point Hammersley set. The digital shift keeps that net
//! property and makes every point uniform on [0, 1)², so each replicate's mean of W is an
//! unbiased estimate of the occlusion at any length, and the spread of the K replicate means an
//! unbiased estimate of the combined estimate's variance, stratification gain included.

use glam::Vec3;

/// Van der Corput radical inverse in base 2 of `i`, in [0, 1).
pub fn radical_inverse2(i: u32) -> f32 {
    (i.reverse_bits() as f64 / 4_294_967_296.0) as f32
}

/// Sobol's second dimension of point `i` as 32 fraction bits (generator matrix: Pascal's
/// triangle mod 2, i.e. direction numbers v₁ = 1/2, v_{k+1} = v_k ⊕ v_k/2).
pub fn sobol2_bits(mut i: u32) -> u32 {
    let mut r = 0u32;
    let mut v = 1u32 << 31;
    while i != 0 {
        if i & 1 != 0 {
            r ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    r
}

/// 32 fraction bits as an f32 in [0, 1) (the top 24 bits: an f32 holds no more, and rounding
/// the rest could give 1.0).
fn unit(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The `i`-th point of the (0, 2)-sequence with the digital shift `shift` (one random u32 per
/// coordinate), in [0, 1)².
pub fn sobol02(i: u32, shift: [u32; 2]) -> (f32, f32) {
    Sobol02Point::new(i).shifted(shift)
}

/// The `i`-th point of the (0, 2)-sequence before any shift, as fraction bits: computed once
/// and shifted for every replicate (the replicates differ only in their shifts).
#[derive(Clone, Copy)]
pub struct Sobol02Point([u32; 2]);

impl Sobol02Point {
    pub fn new(i: u32) -> Sobol02Point {
        Sobol02Point([i.reverse_bits(), sobol2_bits(i)])
    }

    /// The point under the digital shift `shift`, in [0, 1)².
    #[inline]
    pub fn shifted(self, shift: [u32; 2]) -> (f32, f32) {
        (unit(self.0[0] ^ shift[0]), unit(self.0[1] ^ shift[1]))
    }
}

/// Shirley–Chiu concentric map of [0, 1)² onto the unit disk (area preserving).
pub fn concentric_disk(u: f32, v: f32) -> (f32, f32) {
    let a = 2.0 * u - 1.0;
    let b = 2.0 * v - 1.0;
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let (r, phi) = if a.abs() > b.abs() {
        (a, std::f32::consts::FRAC_PI_4 * (b / a))
    } else {
        (
            b,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (a / b),
        )
    };
    (r * phi.cos(), r * phi.sin())
}

/// A cosine-distributed direction about +Z (local frame) from a point of [0, 1)².
pub fn cosine_hemisphere(u: f32, v: f32) -> Vec3 {
    let (x, y) = concentric_disk(u, v);
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    Vec3::new(x, y, z)
}

/// An orthonormal basis (t, b) with t × b = n for a unit `n` (Duff et al. 2017, branchless).
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// `x` modulo 1, in [0, 1).
pub fn wrap01(x: f32) -> f32 {
    let f = x - x.floor();
    if f >= 1.0 {
        0.0
    } else {
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_basis_is_orthonormal_for_awkward_normals() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.0, 0.0, -0.999_999),
            Vec3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let n = n.normalize();
            let (t, b) = orthonormal_basis(n);
            assert!((t.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
            assert!(t.dot(b).abs() < 1e-5 && t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5);
            assert!((t.cross(b) - n).length() < 1e-4);
        }
    }

    #[test]
    fn cosine_sampling_has_the_right_moments() {
        // E[cosθ] = 2/3 and E[cos²θ] = 1/2 under the density cosθ/π.
        let m = 4096;
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for i in 0..m {
            let (u, v) = sobol02(i, [0x5eed_1234, 0x0bad_cafe]);
            let d = cosine_hemisphere(u, v);
            assert!((d.length() - 1.0).abs() < 1e-5 && d.z >= 0.0);
            s1 += d.z as f64;
            s2 += (d.z * d.z) as f64;
        }
        assert!((s1 / m as f64 - 2.0 / 3.0).abs() < 1e-3);
        assert!((s2 / m as f64 - 0.5).abs() < 1e-3);
    }

    #[test]
    fn every_power_of_two_prefix_is_a_0_m_2_net() {
        // Each elementary interval [a/2^j, (a+1)/2^j) × [b/2^(m−j), (b+1)/2^(m−j)) holds
        // exactly one of the first 2^m points, with or without a digital shift.
        for shift in [[0, 0], [0x9e37_79b9, 0x7f4a_7c15]] {
            for m in 1..=8u32 {
                let n = 1u32 << m;
                for j in 0..=m {
                    let mut seen = vec![0u32; n as usize];
                    for i in 0..n {
                        let (u, v) = sobol02(i, shift);
                        let a = (u * (1u32 << j) as f32) as u32;
                        let b = (v * (1u32 << (m - j)) as f32) as u32;
                        seen[(a * (1u32 << (m - j)) + b) as usize] += 1;
                    }
                    assert!(seen.iter().all(|&c| c == 1), "m {m}, j {j}: {seen:?}");
                }
            }
        }
        // The first Sobol' values: 0, 1/2, 3/4, 1/4.
        let v: Vec<u32> = (0..4).map(sobol2_bits).collect();
        assert_eq!(v, [0, 1 << 31, 3 << 30, 1 << 30]);
    }

    #[test]
    fn radical_inverse_values() {
        assert_eq!(radical_inverse2(0), 0.0);
        assert_eq!(radical_inverse2(1), 0.5);
        assert_eq!(radical_inverse2(2), 0.25);
        assert_eq!(radical_inverse2(3), 0.75);
        assert_eq!(wrap01(1.25), 0.25);
        assert_eq!(wrap01(-0.25), 0.75);
        assert!(wrap01(-1e-9) < 1.0);
    }
}
