//! The browser's read-back of a pass output against the emulator's: what each output holds
//! (from the pass and its storage, [`views`]) and the figures per view.
//!
//! An output is looked at as the passes wrote it:
//!
//! | pass | output | views |
//! |---|---|---|
//! | geometry, float G-buffer | 0 | `normals` (.xyz, shown as n·0.5+0.5), `depth` (.w) |
//! | geometry, RGBA8 G-buffer | 0, 1 | `packed-normals` (RGB as stored), `packed-depth` (RGBA8 depth/far, decoded) |
//! | linearize-depth | 0 | `depth` (.x, float) or `packed-depth` (RGBA8) |
//! | ssao, hbao, hbao+, blur | 0 | `ao` (.x) |
//! | composite, shade (and anything else) | 0 | `color` (RGB as stored) |
//!
//! FLIP (mean and 99th percentile, [`crate::measure::metrics`]) runs on the view as an image:
//! colours, AO and normals as they are (n·0.5+0.5), depths as grey on the emulator's depth range
//! over covered pixels (near = 0, far = 1; background 0), as `depth.png` shows depth. The max
//! abs error is in the view's own units (depth in view-space units, or depth/far where packed;
//! colours and AO in [0, 1]) over pixels finite in both; the non-finite counts are pixels with a
//! NaN or ±Inf in a channel of the view.
//!
//! Apart from coverage ([`CoverageSplit`]): the count and share of the frame's pixels on
//! different surfaces and of those the pass reaches from them ([`super::coverage`]), the same
//! figures over the pixels not reached, and the pass's own shading: its output on the
//! emulator's inputs over the pixels it draws alike. Pixels left out of a figure take the
//! emulator's values before FLIP runs, so that FLIP's filters carry none of their error to the
//! pixels kept.

use crate::measure::coverage::Mask;
use crate::measure::image_diff::Image;
use crate::measure::metrics;
use crate::passes::geometry::unpack_depth;
use crate::scene::PassId;
use anyhow::{bail, Result};
use serde::Serialize;

/// What a view of an output is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum View {
    Color,
    Ao,
    Normals,
    /// Linear depth in `.w` (the float G-buffer).
    GbufferDepth,
    /// Linear depth in `.x` (the float linearize target).
    Depth,
    PackedNormals,
    PackedDepth,
}

impl View {
    pub fn name(self) -> &'static str {
        match self {
            View::Color => "color",
            View::Ao => "ao",
            View::Normals => "normals",
            View::GbufferDepth | View::Depth => "depth",
            View::PackedNormals => "packed-normals",
            View::PackedDepth => "packed-depth",
        }
    }

    fn is_depth(self) -> bool {
        matches!(self, View::GbufferDepth | View::Depth | View::PackedDepth)
    }

    /// The view's values of one RGBA pixel (one or three).
    fn values(self, px: &[f32]) -> Vec<f32> {
        match self {
            View::Color | View::Normals | View::PackedNormals => px[..3].to_vec(),
            View::Ao | View::Depth => vec![px[0]],
            View::GbufferDepth => vec![px[3]],
            View::PackedDepth => vec![unpack_depth([px[0], px[1], px[2], px[3]])],
        }
    }
}

/// The views of output `index` of `pass`, whose texture has WebGL type `ty`.
pub fn views(pass: PassId, index: usize, ty: u32) -> Vec<View> {
    let float = ty == glow::FLOAT;
    match pass {
        PassId::Geometry if float => vec![View::Normals, View::GbufferDepth],
        PassId::Geometry if index == 0 => vec![View::PackedNormals],
        PassId::Geometry => vec![View::PackedDepth],
        PassId::LinearizeDepth if float => vec![View::Depth],
        PassId::LinearizeDepth => vec![View::PackedDepth],
        PassId::Ssao | PassId::Hbao | PassId::HbaoPlus | PassId::Blur => vec![View::Ao],
        PassId::Composite | PassId::Shade | PassId::Tessellate => vec![View::Color],
    }
}

/// A read-back as RGBA values (bytes / 255, or the floats), rows bottom-up as read.
pub fn decode(bytes: &[u8], ty: u32, width: u32, height: u32) -> Result<Vec<f32>> {
    let n = width as usize * height as usize * 4;
    let values: Vec<f32> = if ty == glow::FLOAT {
        bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    } else {
        bytes.iter().map(|&b| b as f32 / 255.0).collect()
    };
    if values.len() != n || (ty == glow::FLOAT && !bytes.len().is_multiple_of(4)) {
        bail!(
            "{} bytes for a {width}x{height} RGBA {} read-back ({} expected)",
            bytes.len(),
            if ty == glow::FLOAT {
                "FLOAT"
            } else {
                "UNSIGNED_BYTE"
            },
            n * if ty == glow::FLOAT { 4 } else { 1 }
        );
    }
    Ok(values)
}

/// The figures of one view of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewComparison {
    pub view: View,
    pub flip_mean: f64,
    pub flip_p99: f64,
    /// Largest absolute difference of the view's values, in its units.
    pub max_abs: f64,
    pub nonfinite_emulator: usize,
    pub nonfinite_browser: usize,
    /// Coverage apart from shading; absent where the frame has no G-buffer to tell surfaces by
    /// (the final PNG, a trace without a geometry mark).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coverage: Option<CoverageSplit>,
}

impl ViewComparison {
    /// Over its bar: where coverage is told apart, the pass's own shading FLIP mean (or, without
    /// the replay on the emulator's inputs, the one outside the reach) over
    /// [`super::SHADING_FLIP_MEAN_BAR`], never when no pixel is left to judge; else the whole
    /// image's over [`super::FLIP_MEAN_BAR`].
    pub fn over_bar(&self) -> bool {
        match &self.coverage {
            Some(c) => c
                .shading
                .as_ref()
                .or(c.outside_reach.as_ref())
                .is_some_and(|s| s.flip_mean > super::SHADING_FLIP_MEAN_BAR),
            None => self.flip_mean > super::FLIP_MEAN_BAR,
        }
    }
}

/// A view's pixels split into those a coverage difference reaches and the rest, and the pass's
/// own shading (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoverageSplit {
    /// Pixels where the two G-buffers of the frame show different surfaces (the same in every
    /// row of one frame), and their share of the image.
    pub surfaces_differ: usize,
    pub surfaces_differ_share: f64,
    /// Pixels whose result the pass reads from such a pixel (through its footprint and those of
    /// the passes before it; the pixels themselves included), and their share.
    pub reached: usize,
    pub reached_share: f64,
    /// The replay's figures over the pixels not reached (None when none is left).
    pub outside_reach: Option<ShadingFigures>,
    /// The pass's own shading: the browser's output with the pass on the emulator's inputs, over
    /// the pixels where the pass itself draws the same surfaces (the geometry pass: where they do
    /// not differ; the full-screen passes: all). None without that replay.
    pub shading: Option<ShadingFigures>,
}

/// What tells coverage apart in one view (rows bottom-up, as the read-backs).
#[derive(Debug, Clone, Copy)]
pub struct CoverageInput<'a> {
    pub differ: &'a Mask,
    pub reached: &'a Mask,
    /// The browser's read-back with the pass on the emulator's inputs, and the pixels to leave
    /// out of it.
    pub own: Option<(&'a [f32], &'a Mask)>,
}

/// FLIP and max abs over the pixels no coverage difference reaches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShadingFigures {
    pub pixels: usize,
    pub flip_mean: f64,
    pub flip_p99: f64,
    pub max_abs: f64,
}

/// Compare `browser` with `reference` (RGBA values, rows bottom-up, `width`×`height`) as `view`;
/// with `coverage`, also apart from coverage.
pub fn compare_view(
    view: View,
    width: u32,
    height: u32,
    reference: &[f32],
    browser: &[f32],
    coverage: Option<CoverageInput<'_>>,
) -> Result<ViewComparison> {
    let values =
        |rgba: &[f32]| -> Vec<Vec<f32>> { rgba.chunks_exact(4).map(|p| view.values(p)).collect() };
    let (r, b) = (values(reference), values(browser));
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    let mut max_abs = 0.0f64;
    let (mut bad_r, mut bad_b) = (0, 0);
    for (pr, pb) in r.iter().zip(&b) {
        let (fr, fb) = (finite(pr), finite(pb));
        bad_r += usize::from(!fr);
        bad_b += usize::from(!fb);
        if fr && fb {
            for (x, y) in pr.iter().zip(pb) {
                max_abs = max_abs.max((*x as f64 - *y as f64).abs());
            }
        }
    }
    // Depths are shown on the emulator's covered range, as depth.png shows them.
    let range = view.is_depth().then(|| {
        let covered = r.iter().map(|v| v[0]).filter(|d| *d > 0.0 && d.is_finite());
        let (lo, hi) = covered.fold((f32::MAX, f32::MIN), |(lo, hi), d| (lo.min(d), hi.max(d)));
        if lo > hi {
            (0.0, 1.0)
        } else {
            (lo, hi)
        }
    });
    let image = |v: &[Vec<f32>]| -> Image {
        let mut rgba = Vec::with_capacity(v.len() * 4);
        // GL rows are bottom-up; images top-down.
        for row in v.chunks_exact(width as usize).rev() {
            for p in row {
                let shown = match (view, range) {
                    (View::Normals, _) => [p[0] * 0.5 + 0.5, p[1] * 0.5 + 0.5, p[2] * 0.5 + 0.5],
                    (_, Some((lo, hi))) => {
                        let d = p[0];
                        let g = if d > 0.0 || !d.is_finite() {
                            (d - lo) / (hi - lo).max(1e-12)
                        } else {
                            0.0
                        };
                        [g, g, g]
                    }
                    _ if p.len() == 1 => [p[0]; 3],
                    _ => [p[0], p[1], p[2]],
                };
                rgba.extend_from_slice(&[shown[0], shown[1], shown[2], 1.0]);
            }
        }
        Image {
            width,
            height,
            rgba,
        }
    };
    let m = metrics::compare(&image(&r), &image(&b))?;
    let coverage = match coverage {
        None => None,
        Some(c) => Some(CoverageSplit {
            surfaces_differ: c.differ.count(),
            surfaces_differ_share: c.differ.share(),
            reached: c.reached.count(),
            reached_share: c.reached.share(),
            outside_reach: figures_over(&r, &b, &image, width, c.reached)?,
            shading: match c.own {
                None => None,
                Some((own, leave_out)) => {
                    if own.len() != reference.len() {
                        bail!(
                            "{} values of the replay on the emulator's inputs, {} expected",
                            own.len(),
                            reference.len()
                        );
                    }
                    figures_over(&r, &values(own), &image, width, leave_out)?
                }
            },
        }),
    };
    Ok(ViewComparison {
        view,
        flip_mean: m.flip_mean,
        flip_p99: m.flip_p99,
        max_abs,
        nonfinite_emulator: bad_r,
        nonfinite_browser: bad_b,
        coverage,
    })
}

/// The figures over the pixels not in `leave_out` (None when none is left). FLIP filters
/// neighbourhoods, so it runs on the browser's image with the pixels left out set to the
/// emulator's: they add no error to the pixels beside them. `r`, `b`: the view's values, rows
/// bottom-up; `image` shows them (rows top-down).
fn figures_over(
    r: &[Vec<f32>],
    b: &[Vec<f32>],
    image: &dyn Fn(&[Vec<f32>]) -> Image,
    width: u32,
    leave_out: &Mask,
) -> Result<Option<ShadingFigures>> {
    let (w, n) = (width as usize, r.len());
    if leave_out.set.len() != n || b.len() != n {
        bail!(
            "a coverage mask of {} pixels for a view of {n}",
            leave_out.set.len()
        );
    }
    let h = n / w.max(1);
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    let mut max_abs = 0.0f64;
    let mut kept = Vec::with_capacity(n);
    for (i, (pr, pb)) in r.iter().zip(b).enumerate() {
        if leave_out.set[i] {
            kept.push(pr.clone());
            continue;
        }
        kept.push(pb.clone());
        if finite(pr) && finite(pb) {
            for (x, y) in pr.iter().zip(pb) {
                max_abs = max_abs.max((*x as f64 - *y as f64).abs());
            }
        }
    }
    // Mask rows are bottom-up, image rows top-down.
    let keep: Vec<bool> = (0..n)
        .map(|k| !leave_out.set[(h - 1 - k / w) * w + k % w])
        .collect();
    Ok(
        metrics::flip_over(&image(r), &image(&kept), &keep)?.map(|(mean, p99)| ShadingFigures {
            pixels: n - leave_out.count(),
            flip_mean: mean,
            flip_p99: p99,
            max_abs,
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_are_viewed_as_their_passes_wrote_them() {
        assert_eq!(
            views(PassId::Geometry, 0, glow::FLOAT),
            [View::Normals, View::GbufferDepth]
        );
        assert_eq!(
            views(PassId::Geometry, 1, glow::UNSIGNED_BYTE),
            [View::PackedDepth]
        );
        assert_eq!(
            views(PassId::LinearizeDepth, 0, glow::UNSIGNED_BYTE),
            [View::PackedDepth]
        );
        assert_eq!(views(PassId::HbaoPlus, 0, glow::FLOAT), [View::Ao]);
        assert_eq!(
            views(PassId::Composite, 0, glow::UNSIGNED_BYTE),
            [View::Color]
        );
    }

    #[test]
    fn equal_read_backs_agree_and_a_difference_shows_in_every_figure() {
        let (w, h) = (16, 8);
        let reference: Vec<f32> = (0..w * h)
            .flat_map(|i| [0.0, 0.0, 1.0, 10.0 + i as f32])
            .collect();
        let same = compare_view(View::GbufferDepth, w, h, &reference, &reference, None).unwrap();
        assert_eq!((same.flip_mean, same.max_abs), (0.0, 0.0));
        let mut other = reference.clone();
        other[3] += 50.0; // one depth far off
        other[7] = f32::NAN;
        let d = compare_view(View::GbufferDepth, w, h, &reference, &other, None).unwrap();
        assert!(d.flip_mean > 0.0, "{d:?}");
        assert_eq!(d.max_abs, 50.0);
        assert_eq!((d.nonfinite_emulator, d.nonfinite_browser), (0, 1));
        // The normals of the same pixels agree.
        let n = compare_view(View::Normals, w, h, &reference, &other, None).unwrap();
        assert_eq!(n.max_abs, 0.0);
    }

    #[test]
    fn a_coverage_difference_stays_out_of_the_shading_figures_and_shading_stays_in() {
        let (w, h) = (16, 8);
        let reference: Vec<f32> = (0..w * h).flat_map(|_| [0.5, 0.5, 0.5, 1.0]).collect();
        // The browser shows another surface at pixel (3, 2) (rows bottom-up), which reaches its
        // right neighbour in this pass.
        let mut browser = reference.clone();
        let (at, beside) = (2 * w as usize + 3, 2 * w as usize + 4);
        browser[at * 4] = 1.0;
        browser[beside * 4] = 0.9;
        let mut differ = Mask::empty(w, h);
        differ.set[at] = true;
        let mut reached = differ.clone();
        reached.set[beside] = true;
        let none = Mask::empty(w, h);
        // On the emulator's inputs the pass itself differs a little elsewhere.
        let mut own = reference.clone();
        own[(5 * w as usize + 10) * 4 + 1] = 0.52;
        let input = CoverageInput {
            differ: &differ,
            reached: &reached,
            own: Some((&own, &none)),
        };
        let c = compare_view(View::Color, w, h, &reference, &browser, Some(input)).unwrap();
        assert!(c.flip_mean > 0.0 && (c.max_abs - 0.5).abs() < 1e-6, "{c:?}");
        let split = c.coverage.unwrap();
        assert_eq!((split.surfaces_differ, split.reached), (1, 2));
        assert_eq!(split.reached_share, 2.0 / (w * h) as f64);
        let outside = split.outside_reach.unwrap();
        assert_eq!(
            (outside.pixels, outside.flip_mean, outside.max_abs),
            ((w * h) as usize - 2, 0.0, 0.0)
        );
        let shading = split.shading.unwrap();
        assert_eq!(shading.pixels, (w * h) as usize);
        assert!(shading.flip_mean > 0.0 && (shading.max_abs - 0.02).abs() < 1e-6);
        // Everything reached: no figures to give, and nothing judged by the bar.
        let all = Mask {
            width: w,
            height: h,
            set: vec![true; (w * h) as usize],
        };
        let input = CoverageInput {
            differ: &differ,
            reached: &all,
            own: None,
        };
        let c = compare_view(View::Color, w, h, &reference, &browser, Some(input)).unwrap();
        assert_eq!(c.coverage.as_ref().unwrap().outside_reach, None);
        assert!(!c.over_bar());
    }

    #[test]
    fn a_read_back_of_the_wrong_size_is_refused() {
        let e = decode(&[0u8; 10], glow::UNSIGNED_BYTE, 2, 2).unwrap_err();
        assert!(e.to_string().contains("16 expected"), "{e}");
    }
}
