//! Coverage apart from shading: the pixels where two renderings of one frame show different
//! surfaces, from their G-buffers, and how far such a pixel reaches through passes that read
//! neighbourhoods ([`Mask::within`], [`Mask::dilate_square`]).
//!
//! # The rule
//!
//! A pixel shows *different surfaces* in `a` and `b` when
//! - it is covered (depth > 0) in one and background in the other, or
//! - a value (depth or a normal component) is not finite in either, or
//! - the depths differ by more than `slope + precision.depth_rel · depth`, or
//! - a normal component differs by more than `slope + precision.normal`,
//!
//! where `slope` is the value's change across one pixel on the pixel's own surface: per axis the
//! smaller of the two one-sided differences to the neighbours (background neighbours left out),
//! summed over x and y, and the smaller of the two images' slopes. Why: two rasterizers that
//! place a triangle's edges or its vertices a fraction of a pixel apart show the same surface at a
//! pixel centre with values at most one pixel's change apart; a different surface (a silhouette
//! over another depth, the other side of a crease) differs by more. The smaller one-sided
//! difference is the surface's own change, not the jump to a surface beside it. `precision` is
//! what the storage and arithmetic explain where the surface does not change ([`FLOAT_GBUFFER`],
//! [`PACKED_GBUFFER`]).

use anyhow::{bail, Result};

/// One pixel of a G-buffer: view-space normal and linear view depth (0 = background).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    pub normal: [f32; 3],
    pub depth: f32,
}

/// What storage and arithmetic explain of a difference where the surface does not change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Precision {
    /// Depth difference relative to the depth.
    pub depth_rel: f32,
    /// Difference of a normal component.
    pub normal: f32,
}

/// A float G-buffer: two binary16 roundings (2^-10, relative), the coarsest arithmetic a tier
/// computes the G-buffer at (mediump); fp32 tiers are well inside it.
pub const FLOAT_GBUFFER: Precision = Precision {
    depth_rel: 1.0 / 1024.0,
    normal: 1.0 / 1024.0,
};

/// The RGBA8 G-buffer: normals stored as n·0.5+0.5 in 8 bits (one step each side: 2 · 2/255 in
/// n); packed depth holds 24 bits of depth/far, inside the binary16 term.
pub const PACKED_GBUFFER: Precision = Precision {
    depth_rel: 1.0 / 1024.0,
    normal: 4.0 / 255.0,
};

/// A set of pixels of a `width`×`height` image, rows in the order of the images it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Mask {
    pub width: u32,
    pub height: u32,
    pub set: Vec<bool>,
}

impl Mask {
    pub fn empty(width: u32, height: u32) -> Mask {
        Mask {
            width,
            height,
            set: vec![false; width as usize * height as usize],
        }
    }

    pub fn count(&self) -> usize {
        self.set.iter().filter(|s| **s).count()
    }

    /// Share of the image's pixels in the set, in [0, 1].
    pub fn share(&self) -> f64 {
        self.count() as f64 / self.set.len().max(1) as f64
    }

    /// Every pixel with a pixel of the set within Euclidean distance `radius(x, y)` pixels
    /// (inclusive; infinite: any pixel of the set at all). The set itself is in it.
    pub fn within(&self, radius: impl Fn(usize, usize) -> f32) -> Mask {
        let (w, h) = (self.width as usize, self.height as usize);
        let d2 = squared_distances(self);
        let any = self.set.iter().any(|s| *s);
        let mut out = Mask::empty(self.width, self.height);
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let r = radius(x, y);
                out.set[i] = self.set[i] || (any && (r.is_infinite() || d2[i] <= (r * r) as f64));
            }
        }
        out
    }

    /// Every pixel with a pixel of the set in the (2r+1)² square around it.
    pub fn dilate_square(&self, r: usize) -> Mask {
        let (w, h) = (self.width as usize, self.height as usize);
        let run = |get: &dyn Fn(usize) -> bool, n: usize| -> Vec<bool> {
            // Prefix counts: any set within ±r.
            let mut prefix = vec![0usize; n + 1];
            for k in 0..n {
                prefix[k + 1] = prefix[k] + usize::from(get(k));
            }
            (0..n)
                .map(|k| prefix[(k + r + 1).min(n)] > prefix[k.saturating_sub(r)])
                .collect()
        };
        let mut rows = vec![false; w * h];
        for y in 0..h {
            let row = run(&|x| self.set[y * w + x], w);
            rows[y * w..(y + 1) * w].copy_from_slice(&row);
        }
        let mut out = Mask::empty(self.width, self.height);
        for x in 0..w {
            let col = run(&|y| rows[y * w + x], h);
            for (y, v) in col.into_iter().enumerate() {
                out.set[y * w + x] = v;
            }
        }
        out
    }
}

/// The pixels where `a` and `b` (`width`×`height`, same row order) show different surfaces, by
/// the rule of the module documentation.
pub fn surfaces_differ(
    width: u32,
    height: u32,
    a: &[Surface],
    b: &[Surface],
    precision: Precision,
) -> Result<Mask> {
    let (w, h) = (width as usize, height as usize);
    if a.len() != w * h || b.len() != w * h {
        bail!(
            "coverage of a {width}x{height} image needs {} pixels each, got {} and {}",
            w * h,
            a.len(),
            b.len()
        );
    }
    let value = |s: &Surface, c: usize| if c < 3 { s.normal[c] } else { s.depth };
    // The value's change across one pixel on the surface at (x, y) of `img`.
    let slope = |img: &[Surface], x: usize, y: usize, c: usize| -> f32 {
        let here = value(&img[y * w + x], c);
        let mut sum = 0.0f32;
        for (dx, dy) in [(1isize, 0isize), (0, 1)] {
            let mut least = f32::INFINITY;
            for sign in [1isize, -1] {
                let (nx, ny) = (x as isize + sign * dx, y as isize + sign * dy);
                if nx < 0 || ny < 0 || nx >= w as isize || ny >= h as isize {
                    continue;
                }
                let n = &img[ny as usize * w + nx as usize];
                if n.depth > 0.0 {
                    least = least.min((value(n, c) - here).abs());
                }
            }
            if least.is_finite() {
                sum += least;
            }
        }
        sum
    };
    let mut mask = Mask::empty(width, height);
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let (pa, pb) = (&a[i], &b[i]);
            let finite =
                |s: &Surface| s.depth.is_finite() && s.normal.iter().all(|n| n.is_finite());
            mask.set[i] = if !(finite(pa) && finite(pb)) || (pa.depth > 0.0) != (pb.depth > 0.0) {
                true
            } else if pa.depth <= 0.0 {
                false
            } else {
                (0..4).any(|c| {
                    let floor = if c < 3 {
                        precision.normal
                    } else {
                        precision.depth_rel * pa.depth.max(pb.depth)
                    };
                    let tolerance = slope(a, x, y, c).min(slope(b, x, y, c)) + floor;
                    (value(pa, c) - value(pb, c)).abs() > tolerance
                })
            };
        }
    }
    Ok(mask)
}

/// Squared Euclidean distance from every pixel to the nearest pixel of the set (infinite when
/// the set is empty): the exact transform of Felzenszwalb and Huttenlocher (2012), columns then
/// rows.
fn squared_distances(mask: &Mask) -> Vec<f64> {
    let (w, h) = (mask.width as usize, mask.height as usize);
    let mut d: Vec<f64> = mask
        .set
        .iter()
        .map(|s| if *s { 0.0 } else { f64::INFINITY })
        .collect();
    let mut line = Vec::new();
    for x in 0..w {
        line.clear();
        line.extend((0..h).map(|y| d[y * w + x]));
        let out = lower_envelope(&line);
        for (y, v) in out.into_iter().enumerate() {
            d[y * w + x] = v;
        }
    }
    for y in 0..h {
        let out = lower_envelope(&d[y * w..(y + 1) * w]);
        d[y * w..(y + 1) * w].copy_from_slice(&out);
    }
    d
}

/// One dimension of the transform: min over q of (p − q)² + f(q), by the lower envelope of the
/// parabolas rooted at the finite f(q).
fn lower_envelope(f: &[f64]) -> Vec<f64> {
    let n = f.len();
    let roots: Vec<usize> = (0..n).filter(|&q| f[q].is_finite()).collect();
    if roots.is_empty() {
        return vec![f64::INFINITY; n];
    }
    let cross = |q: usize, p: usize| -> f64 {
        let (q, p) = (q as f64, p as f64);
        ((f[q as usize] + q * q) - (f[p as usize] + p * p)) / (2.0 * q - 2.0 * p)
    };
    // Parabolas of the envelope and where each starts to be lowest.
    let mut v: Vec<usize> = vec![roots[0]];
    let mut z: Vec<f64> = vec![f64::NEG_INFINITY];
    for &q in &roots[1..] {
        let mut s = cross(q, *v.last().unwrap());
        while s <= *z.last().unwrap() {
            v.pop();
            z.pop();
            s = cross(q, *v.last().unwrap());
        }
        v.push(q);
        z.push(s);
    }
    let mut out = vec![0.0; n];
    let mut k = 0;
    for (p, o) in out.iter_mut().enumerate() {
        while k + 1 < v.len() && z[k + 1] < p as f64 {
            k += 1;
        }
        let q = v[k];
        *o = (p as f64 - q as f64).powi(2) + f[q];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tilted plane (depth rising 0.5 a pixel in x, normal turning slowly) over `w`×`h`.
    fn plane(w: usize, h: usize) -> Vec<Surface> {
        (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                let nx = 0.3 + 0.001 * x;
                Surface {
                    normal: [nx, 0.1, (1.0 - nx * nx - 0.01).sqrt()],
                    depth: 10.0 + 0.5 * x + 0.1 * y,
                }
            })
            .collect()
    }

    #[test]
    fn a_sub_pixel_shift_of_one_surface_is_alike_and_another_surface_differs() {
        let (w, h) = (24, 16);
        let a = plane(w, h);
        // The same plane a third of a pixel to the side, with fp32-sized noise: alike everywhere.
        let mut b: Vec<Surface> = a
            .iter()
            .enumerate()
            .map(|(i, s)| Surface {
                normal: [s.normal[0] + 0.000_33, s.normal[1], s.normal[2] - 1e-6],
                depth: s.depth + 0.5 / 3.0 + if i % 2 == 0 { 1e-5 } else { -1e-5 },
            })
            .collect();
        let m = surfaces_differ(w as u32, h as u32, &a, &b, FLOAT_GBUFFER).unwrap();
        assert_eq!(m.count(), 0, "{:?}", m.set.iter().position(|s| *s));
        // Where b shows something else: background; a nearer surface facing the same way (a
        // depth jump alone); the other side of a crease at the same depth (a normal alone); a NaN.
        let (bg, near, crease, nan) = (3 * w + 4, 5 * w + 9, 8 * w + 12, 12 * w + 20);
        b[bg].depth = 0.0;
        b[bg].normal = [0.0; 3];
        b[near].depth -= 3.0;
        b[crease].normal = [-0.6, 0.1, 0.79];
        b[nan].depth = f32::NAN;
        let m = surfaces_differ(w as u32, h as u32, &a, &b, FLOAT_GBUFFER).unwrap();
        let set: Vec<usize> = (0..w * h).filter(|&i| m.set[i]).collect();
        assert_eq!(set, [bg, near, crease, nan]);
        assert_eq!(m.share(), 4.0 / (w * h) as f64);
        // Background in both is alike.
        let empty = vec![
            Surface {
                normal: [0.0; 3],
                depth: 0.0
            };
            w * h
        ];
        let m = surfaces_differ(w as u32, h as u32, &empty, &empty, FLOAT_GBUFFER).unwrap();
        assert_eq!(m.count(), 0);
        assert!(surfaces_differ(3, 3, &empty, &empty, FLOAT_GBUFFER).is_err());
    }

    #[test]
    fn a_steeper_surface_tolerates_more_and_a_silhouette_pixel_uses_its_own_side() {
        // One row: a flat run, then a jump to a far wall. At the last near pixel, the jump to its
        // right must not widen the tolerance: its left neighbour gives the surface's slope.
        let w = 8;
        let row: Vec<Surface> = (0..w)
            .map(|x| Surface {
                normal: [0.0, 0.0, 1.0],
                depth: if x < 4 { 5.0 + 0.01 * x as f32 } else { 50.0 },
            })
            .collect();
        let mut other = row.clone();
        other[3].depth += 0.5; // far less than the 45 jump beside it, far more than 0.01
        let m = surfaces_differ(w as u32, 1, &row, &other, FLOAT_GBUFFER).unwrap();
        assert_eq!(m.count(), 1);
        assert!(m.set[3]);
        other[3].depth = row[3].depth + 0.009; // under one pixel's change plus 2^-10 of 5
        let m = surfaces_differ(w as u32, 1, &row, &other, FLOAT_GBUFFER).unwrap();
        assert_eq!(m.count(), 0);
    }

    #[test]
    fn reach_is_euclidean_per_pixel_and_the_square_is_chebyshev() {
        let (w, h) = (21, 11);
        let mut m = Mask::empty(w, h);
        m.set[5 * 21 + 10] = true; // (10, 5)
        let r3 = m.within(|_, _| 3.0);
        for y in 0..11 {
            for x in 0..21 {
                let d2 = (x as i32 - 10).pow(2) + (y as i32 - 5).pow(2);
                assert_eq!(r3.set[y * 21 + x], d2 <= 9, "({x}, {y})");
            }
        }
        // A radius per pixel: 0 on the left half (only the set itself), unbounded on the right.
        let split = m.within(|x, _| if x < 10 { 0.0 } else { f32::INFINITY });
        assert_eq!(split.count(), 11 * 11);
        assert_eq!(Mask::empty(w, h).within(|_, _| f32::INFINITY).count(), 0);
        let sq = m.dilate_square(2);
        assert_eq!(sq.count(), 25);
        assert!(sq.set[3 * 21 + 8] && sq.set[7 * 21 + 12] && !sq.set[2 * 21 + 10]);
    }
}
