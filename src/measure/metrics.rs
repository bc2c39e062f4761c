//! Error metrics between a reference and a test image (docs/DESIGN.md §4): FLIP (mean and 99th
//! percentile), SSIM / DSSIM, PSNR, RMSE, max abs error, and non-finite pixel counts.
//!
//! Conventions:
//! - Both images are [`Image`]s of the same size, RGB used, alpha ignored. Single-channel buffers
//!   (AO, depth) become grey images through [`grey_image`].
//! - **FLIP** is LDR FLIP (Andersson et al. 2020) through the `nv-flip` crate. Its input is 8-bit
//!   sRGB: each channel is clamped to [0, 1], scaled by 255 and rounded, i.e. the values are taken
//!   as display-encoded, exactly what a PNG of the image holds. Pixels per degree:
//!   [`FLIP_PIXELS_PER_DEGREE`] = `nv_flip::DEFAULT_PIXELS_PER_DEGREE` = 67 (FLIP's default,
//!   roughly a 31.6" 3840×2160 monitor seen from 0.7 m). The mean and the 99th percentile
//!   (linear interpolation between order statistics) are computed here from the error map.
//! - **SSIM** (Wang et al. 2004) on luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of the values
//!   as given (for a grey image, Y is the value), 11×11 Gaussian window with σ = 1.5,
//!   K1 = 0.01, K2 = 0.03, dynamic range L = 1. At the borders the window is truncated to the
//!   image and renormalized, and every pixel's SSIM enters the mean (so images smaller than the
//!   window still get a figure). DSSIM = (1 − SSIM) / 2.
//! - **PSNR** = 20·log10(1 / RMSE) dB over the RGB channels (peak 1); `None` when the images are
//!   identical over the finite pixels.
//! - **Non-finite pixels** (a NaN or ±Inf in R, G or B) are counted per image and kept out of
//!   RMSE, PSNR and max abs error. For FLIP and SSIM, which need a full image, a pixel that is
//!   non-finite in the test only takes the reference's value (it contributes no error there); a
//!   pixel non-finite in the reference is set to black in both images. The counts are what
//!   reports a broken pixel; the other figures describe the rest of the image.

use anyhow::{bail, Result};
use serde::Serialize;

use super::image_diff::{self, Image};

/// Pixels per degree of visual angle used for FLIP.
pub const FLIP_PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// SSIM window: Gaussian σ and size (11×11), constants K1, K2 and dynamic range L.
pub const SSIM_SIGMA: f64 = 1.5;
pub const SSIM_WINDOW: usize = 11;
pub const SSIM_K1: f64 = 0.01;
pub const SSIM_K2: f64 = 0.03;
pub const SSIM_L: f64 = 1.0;

/// All error figures of a test image against a reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ErrorMetrics {
    /// Mean of the FLIP error map, in [0, 1].
    pub flip_mean: f64,
    /// 99th percentile of the FLIP error map.
    pub flip_p99: f64,
    /// Pixels per degree FLIP ran with ([`FLIP_PIXELS_PER_DEGREE`]).
    pub flip_pixels_per_degree: f32,
    /// Mean SSIM on luminance, 1 = identical.
    pub ssim: f64,
    /// (1 − SSIM) / 2.
    pub dssim: f64,
    /// PSNR in dB (peak 1); `None` when identical.
    pub psnr_db: Option<f64>,
    /// Largest absolute RGB channel difference over pixels finite in both.
    pub max_abs: f64,
    /// Root mean square RGB difference over pixels finite in both.
    pub rmse: f64,
    /// Pixels with a non-finite R, G or B channel in the reference / in the test.
    pub nonfinite_ref: usize,
    pub nonfinite_test: usize,
}

/// A grey image (R = G = B = value, alpha 1) from a single-channel buffer, rows top-down.
///
/// # Panics
/// If `values.len() != width * height`.
pub fn grey_image(width: u32, height: u32, values: &[f32]) -> Image {
    assert_eq!(
        values.len(),
        width as usize * height as usize,
        "grey_image: {} values for a {width}x{height} image",
        values.len()
    );
    let mut rgba = Vec::with_capacity(values.len() * 4);
    for &v in values {
        rgba.extend_from_slice(&[v, v, v, 1.0]);
    }
    Image {
        width,
        height,
        rgba,
    }
}

fn check_pair(reference: &Image, test: &Image) -> Result<()> {
    if (reference.width, reference.height) != (test.width, test.height) {
        bail!(
            "cannot compare a {}x{} reference with a {}x{} test image",
            reference.width,
            reference.height,
            test.width,
            test.height
        );
    }
    if reference.width == 0 || reference.height == 0 {
        bail!(
            "cannot compare empty {}x{} images",
            reference.width,
            reference.height
        );
    }
    let n = reference.pixel_count() * 4;
    for (name, im) in [("reference", reference), ("test", test)] {
        if im.rgba.len() != n {
            bail!(
                "{name} image claims {}x{} but holds {} values, not {n}",
                im.width,
                im.height,
                im.rgba.len()
            );
        }
    }
    Ok(())
}

fn finite_rgb(px: &[f32]) -> bool {
    px[..3].iter().all(|v| v.is_finite())
}

/// The two images as FLIP and SSIM see them: RGB, with non-finite pixels replaced as the module
/// documentation says.
fn sanitized_rgb(reference: &Image, test: &Image) -> (Vec<f32>, Vec<f32>) {
    let n = reference.pixel_count();
    let (mut r, mut t) = (Vec::with_capacity(n * 3), Vec::with_capacity(n * 3));
    for (pr, pt) in reference
        .rgba
        .chunks_exact(4)
        .zip(test.rgba.chunks_exact(4))
    {
        if !finite_rgb(pr) {
            r.extend_from_slice(&[0.0; 3]);
            t.extend_from_slice(&[0.0; 3]);
        } else if !finite_rgb(pt) {
            r.extend_from_slice(&pr[..3]);
            t.extend_from_slice(&pr[..3]);
        } else {
            r.extend_from_slice(&pr[..3]);
            t.extend_from_slice(&pt[..3]);
        }
    }
    (r, t)
}

fn to_srgb8(rgb: &[f32]) -> Vec<u8> {
    rgb.iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect()
}

fn flip_map(width: u32, height: u32, r: &[f32], t: &[f32]) -> nv_flip::FlipImageFloat {
    let ref_img = nv_flip::FlipImageRgb8::with_data(width, height, &to_srgb8(r));
    let test_img = nv_flip::FlipImageRgb8::with_data(width, height, &to_srgb8(t));
    nv_flip::flip(ref_img, test_img, FLIP_PIXELS_PER_DEGREE)
}

/// The `p`-quantile (p in [0, 1]) of `values`, linear interpolation between order statistics
/// (the "R-7" / numpy default definition). Non-finite values are ignored; 0 when none remain.
/// The two order statistics are selected, not the whole slice sorted: a 1080p error map is two
/// million values.
pub fn percentile(values: &[f32], p: f64) -> f64 {
    let mut v: Vec<f32> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    let pos = p.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    let frac = pos - lo as f64;
    let (_, &mut at_lo, above) = v.select_nth_unstable_by(lo, f32::total_cmp);
    // The next order statistic is the least of those above `lo`.
    let at_hi = if hi == lo {
        at_lo
    } else {
        above
            .iter()
            .copied()
            .min_by(f32::total_cmp)
            .unwrap_or(at_lo)
    };
    at_lo as f64 * (1.0 - frac) + at_hi as f64 * frac
}

/// Normalized 1-D Gaussian taps of the SSIM window.
fn gaussian_taps() -> Vec<f64> {
    let half = (SSIM_WINDOW / 2) as i64;
    let taps: Vec<f64> = (-half..=half)
        .map(|i| (-(i * i) as f64 / (2.0 * SSIM_SIGMA * SSIM_SIGMA)).exp())
        .collect();
    let sum: f64 = taps.iter().sum();
    taps.into_iter().map(|t| t / sum).collect()
}

/// Separable Gaussian filter with the window truncated at the borders and renormalized.
///
/// Every output is `Σ w_k v_k / Σ w_k` over the taps inside the image, both sums in tap order;
/// where the whole window is inside, the loops run tap by tap over a row so that they vectorize,
/// with the same operations in the same order for each pixel.
fn blur(width: usize, height: usize, src: &[f64], taps: &[f64]) -> Vec<f64> {
    let half = taps.len() / 2;
    let whole: f64 = taps.iter().fold(0.0, |sum, w| sum + w);
    // One output at `at` of a line of `len` values read through `value`, window truncated.
    let edge = |at: usize, len: usize, value: &dyn Fn(usize) -> f64| {
        let (mut s, mut wsum) = (0.0, 0.0);
        for (k, w) in taps.iter().enumerate() {
            if let Some(i) = (at + k).checked_sub(half).filter(|&i| i < len) {
                s += w * value(i);
                wsum += w;
            }
        }
        s / wsum
    };
    // The outputs whose window is whole: from `half` to `len - half`, none in a short line.
    let inner = |len: usize| {
        let start = half.min(len);
        start..len.saturating_sub(half).max(start)
    };

    let mut tmp = vec![0.0; src.len()];
    for (row, out) in src.chunks_exact(width).zip(tmp.chunks_exact_mut(width)) {
        let xs = inner(width);
        let acc = &mut out[xs.clone()];
        let whole_window = !acc.is_empty();
        for (k, w) in taps.iter().enumerate().filter(|_| whole_window) {
            for (a, v) in acc.iter_mut().zip(&row[k..]) {
                *a += w * v;
            }
        }
        acc.iter_mut().for_each(|a| *a /= whole);
        for x in (0..width).filter(|x| !xs.contains(x)) {
            out[x] = edge(x, width, &|i| row[i]);
        }
    }

    let mut out = vec![0.0; src.len()];
    let ys = inner(height);
    for y in 0..height {
        let line = &mut out[y * width..(y + 1) * width];
        if ys.contains(&y) {
            for (k, w) in taps.iter().enumerate() {
                let from = &tmp[(y + k - half) * width..][..width];
                for (a, v) in line.iter_mut().zip(from) {
                    *a += w * v;
                }
            }
            line.iter_mut().for_each(|a| *a /= whole);
        } else {
            for (x, o) in line.iter_mut().enumerate() {
                *o = edge(y, height, &|i| tmp[i * width + x]);
            }
        }
    }
    out
}

fn luminance(rgb: &[f32]) -> Vec<f64> {
    rgb.chunks_exact(3)
        .map(|p| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64)
        .collect()
}

/// Mean SSIM of two luminance planes (see the module documentation for the exact variant).
pub fn ssim_luma(width: usize, height: usize, x: &[f64], y: &[f64]) -> f64 {
    let n = width * height;
    assert!(x.len() == n && y.len() == n && n > 0);
    let taps = gaussian_taps();
    let mx = blur(width, height, x, &taps);
    let my = blur(width, height, y, &taps);
    // Each product plane lives only until it is filtered (a 1080p plane is 16 MB).
    let filtered = |plane: Vec<f64>| blur(width, height, &plane, &taps);
    let sxx = filtered(x.iter().map(|v| v * v).collect());
    let syy = filtered(y.iter().map(|v| v * v).collect());
    let sxy = filtered(x.iter().zip(y).map(|(a, b)| a * b).collect());
    let c1 = (SSIM_K1 * SSIM_L).powi(2);
    let c2 = (SSIM_K2 * SSIM_L).powi(2);
    let mut sum = 0.0;
    for i in 0..n {
        let (ux, uy) = (mx[i], my[i]);
        let vx = sxx[i] - ux * ux;
        let vy = syy[i] - uy * uy;
        let cxy = sxy[i] - ux * uy;
        sum +=
            ((2.0 * ux * uy + c1) * (2.0 * cxy + c2)) / ((ux * ux + uy * uy + c1) * (vx + vy + c2));
    }
    sum / n as f64
}

/// Compare `test` against `reference` with every metric of this module.
pub fn compare(reference: &Image, test: &Image) -> Result<ErrorMetrics> {
    Ok(compare_with_heat(reference, test)?.0)
}

/// [`compare`], with the FLIP error map kept as its heat map's colour indices: FLIP runs once
/// for the figures and the picture.
pub fn compare_with_heat(reference: &Image, test: &Image) -> Result<(ErrorMetrics, FlipHeat)> {
    check_pair(reference, test)?;
    let (w, h) = (reference.width, reference.height);

    // Pixel-wise figures over pixels finite in both: the profiles' difference's own.
    let pixels = image_diff::diff(reference, test)?;
    let (r, t) = sanitized_rgb(reference, test);
    let (luma_r, luma_t) = (luminance(&r), luminance(&t));
    let errors = flip_map(w, h, &r, &t).to_vec();
    drop((r, t));
    let flip_mean = mean_of(&errors);
    let flip_p99 = percentile(&errors, 0.99);
    let heat = FlipHeat::of(w, h, &errors);
    drop(errors);
    let ssim = ssim_luma(w as usize, h as usize, &luma_r, &luma_t);

    let metrics = ErrorMetrics {
        flip_mean,
        flip_p99,
        flip_pixels_per_degree: FLIP_PIXELS_PER_DEGREE,
        ssim,
        dssim: (1.0 - ssim) / 2.0,
        psnr_db: pixels.psnr_db,
        max_abs: pixels.max_abs,
        rmse: pixels.rmse,
        nonfinite_ref: pixels.nonfinite_a,
        nonfinite_test: pixels.nonfinite_b,
    };
    Ok((metrics, heat))
}

/// [`compare`]'s `flip_mean` alone, the same value, for callers that need no other figure (FLIP
/// is most of a comparison's cost; the SSIM and the pixel-wise figures are skipped).
pub fn flip_mean(reference: &Image, test: &Image) -> Result<f64> {
    check_pair(reference, test)?;
    let (r, t) = sanitized_rgb(reference, test);
    Ok(mean_of(
        flip_map(reference.width, reference.height, &r, &t)
            .to_vec()
            .as_slice(),
    ))
}

/// [`flip_mean`] of each pair, in order, the pairs side by side on the cores ([`on_cores`]).
pub fn flip_means(pairs: &[(&Image, &Image)]) -> Result<Vec<f64>> {
    type Job<'a> = Box<dyn FnOnce() -> Result<f64> + Send + 'a>;
    let jobs: Vec<Job<'_>> = pairs
        .iter()
        .map(|&(a, b)| Box::new(move || flip_mean(a, b)) as Job<'_>)
        .collect();
    on_cores(jobs).into_iter().collect()
}

/// The mean of a FLIP error map, in f64.
fn mean_of(errors: &[f32]) -> f64 {
    errors.iter().map(|&e| e as f64).sum::<f64>() / errors.len() as f64
}

/// A FLIP error map as the index of each pixel's colour in nv-flip's magma table, the lookup
/// its `colorMap` makes (`int(e * 255 + 0.5) % 256`): one byte a pixel, to draw the heat map
/// later without running FLIP again.
#[derive(Debug, Clone, PartialEq)]
pub struct FlipHeat {
    pub width: u32,
    pub height: u32,
    index: Vec<u8>,
}

impl FlipHeat {
    fn of(width: u32, height: u32, errors: &[f32]) -> FlipHeat {
        let index = errors
            .iter()
            .map(|&e| ((e * 255.0 + 0.5) as i32).rem_euclid(256) as u8)
            .collect();
        FlipHeat {
            width,
            height,
            index,
        }
    }

    /// The heat map through nv-flip's magma colour map: RGBA8, rows top-down, alpha 255
    /// (black = no error, light yellow = error 1).
    pub fn rgba(&self) -> Vec<u8> {
        let lut = nv_flip::magma_lut().to_vec();
        let mut out = Vec::with_capacity(self.index.len() * 4);
        for &i in &self.index {
            let c = &lut[i as usize * 3..i as usize * 3 + 3];
            out.extend_from_slice(&[c[0], c[1], c[2], 255]);
        }
        out
    }
}

/// FLIP's mean and 99th percentile over the pixels where `keep` is true (rows top-down, as the
/// images), the error map taken on the whole images; None when no pixel is kept.
pub fn flip_over(reference: &Image, test: &Image, keep: &[bool]) -> Result<Option<(f64, f64)>> {
    check_pair(reference, test)?;
    if keep.len() != reference.pixel_count() {
        bail!(
            "flip_over: {} pixels to keep or not for a {}x{} image",
            keep.len(),
            reference.width,
            reference.height
        );
    }
    let (r, t) = sanitized_rgb(reference, test);
    let map = flip_map(reference.width, reference.height, &r, &t).to_vec();
    let kept: Vec<f32> = map
        .iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(e, _)| *e)
        .collect();
    if kept.is_empty() {
        return Ok(None);
    }
    let mean = kept.iter().map(|&e| e as f64).sum::<f64>() / kept.len() as f64;
    Ok(Some((mean, percentile(&kept, 0.99))))
}

/// [`compare`] of two single-channel buffers (AO) of `width`×`height`, rows top-down.
pub fn compare_grey(
    width: u32,
    height: u32,
    reference: &[f32],
    test: &[f32],
) -> Result<ErrorMetrics> {
    Ok(compare_grey_with_heat(width, height, reference, test)?.0)
}

/// [`compare_with_heat`] of two single-channel buffers, as [`compare_grey`] takes them.
pub fn compare_grey_with_heat(
    width: u32,
    height: u32,
    reference: &[f32],
    test: &[f32],
) -> Result<(ErrorMetrics, FlipHeat)> {
    let n = width as usize * height as usize;
    if reference.len() != n || test.len() != n {
        bail!(
            "compare_grey: {width}x{height} needs {n} values, got {} (reference) and {} (test)",
            reference.len(),
            test.len()
        );
    }
    compare_with_heat(
        &grey_image(width, height, reference),
        &grey_image(width, height, test),
    )
}

/// The FLIP error map of `test` against `reference` through nv-flip's magma colour map
/// ([`FlipHeat::rgba`]).
pub fn flip_heat_map(reference: &Image, test: &Image) -> Result<Vec<u8>> {
    check_pair(reference, test)?;
    let (r, t) = sanitized_rgb(reference, test);
    let (w, h) = (reference.width, reference.height);
    Ok(FlipHeat::of(w, h, &flip_map(w, h, &r, &t).to_vec()).rgba())
}

/// Run each job, as many at a time as the machine has cores, and give their results in the
/// jobs' order: comparisons are independent and each keeps one core busy (FLIP and SSIM are
/// single-threaded), so a run's pairs are compared side by side, two at a time here.
pub fn on_cores<'a, T: Send>(jobs: Vec<Box<dyn FnOnce() -> T + Send + 'a>>) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, jobs.len().max(1));
    let queue = std::sync::Mutex::new(jobs.into_iter().enumerate());
    let done = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let next = queue.lock().expect("the job queue").next();
                let Some((i, job)) = next else { break };
                let result = job();
                done.lock().expect("the results").push((i, result));
            });
        }
    });
    let mut done = done.into_inner().expect("the results");
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filter as its definition reads, pixel by pixel.
    fn blur_by_definition(width: usize, height: usize, src: &[f64], taps: &[f64]) -> Vec<f64> {
        let half = (taps.len() / 2) as i64;
        let pass = |src: &[f64], horizontal: bool| {
            let mut out = vec![0.0; src.len()];
            for y in 0..height as i64 {
                for x in 0..width as i64 {
                    let (mut s, mut wsum) = (0.0, 0.0);
                    for (k, w) in taps.iter().enumerate() {
                        let (xx, yy) = if horizontal {
                            (x + k as i64 - half, y)
                        } else {
                            (x, y + k as i64 - half)
                        };
                        if (0..width as i64).contains(&xx) && (0..height as i64).contains(&yy) {
                            s += w * src[yy as usize * width + xx as usize];
                            wsum += w;
                        }
                    }
                    out[y as usize * width + x as usize] = s / wsum;
                }
            }
            out
        };
        pass(&pass(src, true), false)
    }

    #[test]
    fn the_ssim_filter_is_its_definition_to_the_bit() {
        let taps = gaussian_taps();
        for (w, h) in [(37usize, 23usize), (11, 11), (5, 40), (1, 1), (64, 3)] {
            let src: Vec<f64> = noise(w as u32, h as u32, 5, 1.0)
                .iter()
                .map(|&v| v as f64 * 1.7 - 0.3)
                .collect();
            let fast = blur(w, h, &src, &taps);
            let slow = blur_by_definition(w, h, &src, &taps);
            assert!(
                fast.iter()
                    .zip(&slow)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{w}x{h}"
            );
        }
    }

    #[test]
    fn jobs_on_cores_give_their_results_in_order() {
        let jobs: Vec<Box<dyn FnOnce() -> usize + Send>> = (0..9usize)
            .map(|i| Box::new(move || i * i) as Box<dyn FnOnce() -> usize + Send>)
            .collect();
        assert_eq!(on_cores(jobs), (0..9).map(|i| i * i).collect::<Vec<_>>());
        assert!(on_cores::<u8>(Vec::new()).is_empty());
    }

    #[test]
    fn the_kept_heat_map_is_nv_flips_own_colour_mapping_to_the_byte() {
        let (w, h) = (64, 48);
        let a = grey_image(w, h, &noise(w, h, 3, 0.6));
        let b = grey_image(w, h, &ramp(w, h));
        let (r, t) = sanitized_rgb(&a, &b);
        let map = flip_map(w, h, &r, &t);
        let theirs = map.apply_color_lut(&nv_flip::magma_lut()).to_vec();
        let (m, heat) = compare_with_heat(&a, &b).unwrap();
        let ours = heat.rgba();
        assert!(m.flip_mean > 0.0);
        assert_eq!(ours.len(), theirs.len() / 3 * 4);
        for (o, t) in ours.chunks_exact(4).zip(theirs.chunks_exact(3)) {
            assert_eq!(&o[..3], t);
            assert_eq!(o[3], 255);
        }
        // Not one colour: the pair differs by a spread of errors.
        assert!(ours.chunks_exact(4).any(|p| p != &ours[..4]));
    }

    #[test]
    fn flip_mean_alone_is_the_comparisons_flip_mean_to_the_bit() {
        let (w, h) = (64, 48);
        let a = grey_image(w, h, &noise(w, h, 5, 0.8));
        let b = grey_image(w, h, &ramp(w, h));
        let alone = flip_mean(&a, &b).unwrap();
        assert!(alone > 0.0);
        assert_eq!(
            alone.to_bits(),
            compare(&a, &b).unwrap().flip_mean.to_bits()
        );
        assert!(flip_mean(&a, &grey_image(w, h + 1, &ramp(w, h + 1))).is_err());
        let c = grey_image(w, h, &noise(w, h, 9, 0.3));
        assert_eq!(
            flip_means(&[(&a, &b), (&a, &c), (&c, &b)]).unwrap(),
            [
                alone,
                flip_mean(&a, &c).unwrap(),
                flip_mean(&c, &b).unwrap()
            ]
        );
    }

    #[test]
    fn the_selected_percentile_is_the_sorted_one() {
        let v = noise(97, 31, 11, 1.0);
        let mut sorted = v.clone();
        sorted.sort_by(f32::total_cmp);
        for p in [0.0, 0.01, 0.5, 0.99, 0.999, 1.0] {
            let pos = p * (sorted.len() - 1) as f64;
            let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
            let frac = pos - lo as f64;
            let want = sorted[lo] as f64 * (1.0 - frac) + sorted[hi] as f64 * frac;
            assert_eq!(percentile(&v, p), want, "p {p}");
        }
    }
    use crate::measure::rng::SplitMix64;

    fn noise(w: u32, h: u32, seed: u64, amp: f32) -> Vec<f32> {
        let mut g = SplitMix64(seed);
        (0..w * h)
            .map(|_| 0.5 + amp * (g.next_f32() - 0.5))
            .collect()
    }

    fn ramp(w: u32, h: u32) -> Vec<f32> {
        (0..w * h)
            .map(|i| (i % w) as f32 / w as f32 * 0.8 + 0.1)
            .collect()
    }

    #[test]
    fn identical_images_are_perfect() {
        let (w, h) = (40, 30);
        let a = grey_image(w, h, &ramp(w, h));
        let m = compare(&a, &a).unwrap();
        assert_eq!(m.flip_mean, 0.0);
        assert_eq!(m.flip_p99, 0.0);
        assert!((m.ssim - 1.0).abs() < 1e-12, "ssim {}", m.ssim);
        assert!(m.dssim.abs() < 1e-12);
        assert_eq!(m.psnr_db, None);
        assert_eq!((m.max_abs, m.rmse), (0.0, 0.0));
        assert_eq!((m.nonfinite_ref, m.nonfinite_test), (0, 0));
        assert_eq!(m.flip_pixels_per_degree, 67.0);
    }

    #[test]
    fn constant_offset_gives_known_psnr() {
        let (w, h) = (32, 24);
        let a = ramp(w, h);
        let b: Vec<f32> = a.iter().map(|v| v + 0.1).collect();
        let m = compare_grey(w, h, &a, &b).unwrap();
        // RMSE 0.1 → PSNR 20 dB (up to f32 rounding of the offset).
        assert!((m.rmse - 0.1).abs() < 1e-6, "rmse {}", m.rmse);
        assert!((m.psnr_db.unwrap() - 20.0).abs() < 1e-4);
        assert!((m.max_abs - 0.1).abs() < 1e-6);
        // A constant offset changes only the luminance term of SSIM: l = (2μx μy + C1)/(μx²+μy²+C1).
        assert!(m.ssim < 1.0 && m.ssim > 0.9, "ssim {}", m.ssim);
        assert!(m.flip_mean > 0.0);
        // Uniform offset of one exact 8-bit step pattern: every pixel has about the same error.
        assert!(m.flip_p99 >= m.flip_mean);
    }

    #[test]
    fn ssim_of_a_constant_offset_matches_the_closed_form() {
        // Constant images: σ = 0, so SSIM = (2 a b + C1) / (a² + b² + C1) exactly.
        let (w, h) = (16, 16);
        let (a, b) = (0.3f32, 0.5f32);
        let m = compare_grey(w, h, &vec![a; 256], &vec![b; 256]).unwrap();
        let c1 = (SSIM_K1 * SSIM_L).powi(2);
        let (a, b) = (a as f64, b as f64);
        let expected = (2.0 * a * b + c1) / (a * a + b * b + c1);
        assert!((m.ssim - expected).abs() < 1e-6, "{} vs {expected}", m.ssim);
    }

    #[test]
    fn ssim_of_noise_is_below_one_and_symmetric() {
        let (w, h) = (48, 32);
        let a = noise(w, h, 1, 0.6);
        let b = noise(w, h, 2, 0.6);
        let ab = compare_grey(w, h, &a, &b).unwrap();
        let ba = compare_grey(w, h, &b, &a).unwrap();
        assert!(ab.ssim < 0.5, "independent noise: ssim {}", ab.ssim);
        assert!((ab.ssim - ba.ssim).abs() < 1e-12);
        assert!((ab.rmse - ba.rmse).abs() < 1e-12);
        // Adding a little noise lowers SSIM a little.
        let c: Vec<f32> = a
            .iter()
            .zip(noise(w, h, 3, 0.05))
            .map(|(x, n)| x + n - 0.5)
            .collect();
        let ac = compare_grey(w, h, &a, &c).unwrap();
        assert!(ac.ssim < 1.0 && ac.ssim > ab.ssim);
        assert!(ac.flip_mean < ab.flip_mean);
    }

    #[test]
    fn nonfinite_pixels_are_counted_and_left_out() {
        let (w, h) = (20, 20);
        let a = ramp(w, h);
        let mut b = a.clone();
        b[5] = f32::NAN;
        b[17] = f32::INFINITY;
        b[100] = f32::NEG_INFINITY;
        let mut a2 = a.clone();
        a2[200] = f32::NAN;
        let m = compare_grey(w, h, &a2, &b).unwrap();
        assert_eq!((m.nonfinite_ref, m.nonfinite_test), (1, 3));
        // Everything else is identical: no error in any figure.
        assert_eq!(m.rmse, 0.0);
        assert_eq!(m.psnr_db, None);
        assert_eq!(m.flip_mean, 0.0);
        assert!((m.ssim - 1.0).abs() < 1e-12);
        assert!(m.flip_mean.is_finite() && m.ssim.is_finite());
    }

    #[test]
    fn percentile_interpolates() {
        let v: Vec<f32> = (0..=100).map(|i| i as f32).collect();
        assert!((percentile(&v, 0.99) - 99.0).abs() < 1e-9);
        assert!((percentile(&v, 0.5) - 50.0).abs() < 1e-9);
        assert!((percentile(&[1.0, 2.0], 0.99) - 1.99).abs() < 1e-6);
        assert_eq!(percentile(&[], 0.99), 0.0);
        assert_eq!(percentile(&[f32::NAN, 3.0], 0.99), 3.0);
    }

    #[test]
    fn a_single_bad_pixel_shows_in_the_p99_not_much_in_the_mean() {
        let (w, h) = (30, 30);
        let a = vec![0.5f32; 900];
        let mut b = a.clone();
        for px in b.iter_mut().take(30) {
            *px = 1.0;
        }
        let m = compare_grey(w, h, &a, &b).unwrap();
        assert!(m.flip_p99 > 0.2, "p99 {}", m.flip_p99);
        assert!(m.flip_mean < m.flip_p99);
    }

    #[test]
    fn heat_map_is_rgba8_and_black_where_equal() {
        let (w, h) = (8, 6);
        let a = grey_image(w, h, &[0.5; 48]);
        let mut bv = vec![0.5f32; 48];
        bv[47] = 1.0;
        let b = grey_image(w, h, &bv);
        let hm = flip_heat_map(&a, &b).unwrap();
        assert_eq!(hm.len(), 48 * 4);
        assert!(hm.chunks_exact(4).all(|p| p[3] == 255));
        let same = flip_heat_map(&a, &a).unwrap();
        let black = &same[..4];
        assert!(same.chunks_exact(4).all(|p| p == black));
        assert_ne!(&hm[47 * 4..48 * 4], black);
    }

    #[test]
    fn tiny_and_mismatched_images() {
        let one = grey_image(1, 1, &[0.25]);
        let m = compare(&one, &one).unwrap();
        assert_eq!(m.psnr_db, None);
        assert!(m.ssim.is_finite());
        let two = grey_image(2, 1, &[0.25, 0.5]);
        assert!(compare(&one, &two).unwrap_err().to_string().contains("1x1"));
        let empty = Image {
            width: 0,
            height: 0,
            rgba: vec![],
        };
        assert!(compare(&empty, &empty).is_err());
        let short = Image {
            width: 2,
            height: 2,
            rgba: vec![0.0; 4],
        };
        assert!(compare(&short, &short).is_err());
    }
}
