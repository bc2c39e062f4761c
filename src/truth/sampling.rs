//! Cosine-weighted hemisphere directions from a low-discrepancy point set.
//!
//! One pixel's rays are K independent *replicates*, each the M-point Hammersley set
//! (i/M, φ₂(i)) shifted by its own uniform random offset modulo 1 (Cranley–Patterson rotation),
//! mapped to the disk by Shirley–Chiu's concentric map and lifted to the hemisphere (Malley's
//! method: the lifted direction has density cosθ/π). Each replicate's mean of W is an unbiased
//! estimate of the occlusion; the spread of the K replicate means gives an unbiased estimate of
//! the combined estimate's variance, stratification gain included.

use glam::Vec3;

/// Van der Corput radical inverse in base 2 of `i`, in [0, 1).
pub fn radical_inverse2(i: u32) -> f32 {
    (i.reverse_bits() as f64 / 4_294_967_296.0) as f32
}

/// The `i`-th of `m` Hammersley points in [0, 1)².
pub fn hammersley(i: u32, m: u32) -> (f32, f32) {
    (i as f32 / m as f32, radical_inverse2(i))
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
            let (u, v) = hammersley(i, m);
            let d = cosine_hemisphere(wrap01(u + 0.37), wrap01(v + 0.81));
            assert!((d.length() - 1.0).abs() < 1e-5 && d.z >= 0.0);
            s1 += d.z as f64;
            s2 += (d.z * d.z) as f64;
        }
        assert!((s1 / m as f64 - 2.0 / 3.0).abs() < 1e-3);
        assert!((s2 / m as f64 - 0.5).abs() < 1e-3);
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
