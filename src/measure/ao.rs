//! One AO image against its references, the one place `run`, `sweep` and `bench ao` compare AO
//! ([`AoComparison::new`]). Each reference answers one question:
//!
//! - **gl4's AO** of the same method and parameters (webgl1 only): what the port costs. Both
//!   blurred, as the composite uses them.
//! - **The full truth** (ray traced, every occluder within R): how far the image is from the
//!   quantity all methods estimate.
//! - **The on-screen truth** (same rays, only hits inside the view frustum): the same, less the
//!   occluders no screen-space method can see. What a screen-space method could reach.
//! - **The converged estimate of the same method** (its own model with many samples, no bias,
//!   see `crate::rig::references`): the method's sampling error. The converged estimate against
//!   the on-screen truth is the method's model error; the two are reported apart.
//!
//! Stages: the truths and the converged estimate are unblurred, so they are compared with the
//! method's output **before** the blur; the blurred output is compared with the full truth
//! through the **same** bilateral filter (drawn by the same blur pass), and the final image with
//! the composite of that blurred truth. FLIP and PSNR are given for every pair; the error in the
//! units of the quantity ([`OcclusionError`]: signed mean bias, mean absolute error and the share
//! of the reference's occlusion found, occlusion = (1 − AO) / intensity from the shaded images) for
//! the unblurred pairs, over every covered pixel, over the pixels where the two truths agree
//! within [`AGREE_TOLERANCE`] (every occluder of theirs is on screen), and per region where the
//! scene defines regions (the hall's floor, walls, columns, arches, pews).

use super::image_diff::Image;
use super::metrics::{compare_grey_with_heat, compare_with_heat, on_cores, ErrorMetrics, FlipHeat};
use crate::scene::Region;
use anyhow::{bail, Result};
use serde::Serialize;
use std::sync::Arc;

/// The two truths agree at a pixel when their shaded AO differ by at most this: there the
/// on-screen truth has every occluder the full truth has (the truth's own standard error is
/// 0.003 at the defaults, so agreeing pixels are within about two of them).
pub const AGREE_TOLERANCE: f32 = 0.005;

/// The truths an AO image is compared with, shaded, rows top-down, `width`×`height`.
#[derive(Debug, Clone, Copy)]
pub struct TruthReferences<'a> {
    /// The full truth and the on-screen truth (`Truth::ao`, `Truth::ao_onscreen`).
    pub full: &'a [f32],
    pub onscreen: &'a [f32],
    /// The full truth through the methods' bilateral blur, and the composite of that.
    pub full_blurred: Option<&'a [f32]>,
    pub final_image: Option<&'a Image>,
    /// The G-buffer depth the truth was traced from: a pixel is covered where it is > 0.
    pub depth: &'a [f32],
    /// The scene region each pixel shows, where the scene defines regions.
    pub regions: Option<&'a [Option<Region>]>,
}

/// Everything an AO image can be compared with; a reference that is absent gives no figure.
#[derive(Debug, Clone, Copy)]
pub struct AoReferences<'a> {
    pub width: u32,
    pub height: u32,
    /// The shading's intensity: occlusion = (1 − AO) / intensity.
    pub intensity: f32,
    /// gl4's blurred AO of the same method and parameters; None for gl4 itself.
    pub gl4: Option<&'a [f32]>,
    pub truth: Option<TruthReferences<'a>>,
    /// The converged estimate of the same method (unblurred).
    pub converged: Option<&'a [f32]>,
}

/// What a method's pipeline gave at each stage compared.
#[derive(Debug, Clone, Copy)]
pub struct AoOutputs<'a> {
    /// The method's AO before the blur.
    pub raw: &'a [f32],
    /// After the bilateral blur (the composite's input).
    pub blurred: &'a [f32],
    /// The composite.
    pub final_image: Option<&'a Image>,
}

/// The error of an AO image's occlusion against a reference's over one set of pixels.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OcclusionError {
    /// "all" (covered pixels), "agree" (the truths agree) or a region's name.
    pub pixels: &'static str,
    pub count: usize,
    /// Mean occlusion of the reference and of the image.
    pub reference_mean: f64,
    pub mean: f64,
    /// Mean of (image − reference): negative when the image finds too little occlusion.
    pub bias: f64,
    /// Mean of |image − reference|.
    pub mae: f64,
    /// Sum of the image's occlusion over the reference's; None where the reference has none.
    pub share_found: Option<f64>,
}

/// The errors in units of occlusion, each over all pixels, the agreeing ones and each region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OcclusionFigures {
    /// The unblurred output against the full and the on-screen truth.
    pub vs_truth: Vec<OcclusionError>,
    pub vs_truth_onscreen: Vec<OcclusionError>,
    /// Against the converged estimate of the method: its sampling error.
    pub vs_converged: Option<Vec<OcclusionError>>,
    /// The converged estimate against the on-screen truth: the method's model error.
    pub converged_vs_truth_onscreen: Option<Vec<OcclusionError>>,
}

/// An AO image's error figures against each reference present.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AoComparison {
    /// Blurred, against gl4's blurred (the port loss).
    pub vs_gl4: Option<ErrorMetrics>,
    /// Unblurred, against the full and the on-screen truth and the converged estimate.
    pub vs_truth: Option<ErrorMetrics>,
    pub vs_truth_onscreen: Option<ErrorMetrics>,
    pub vs_converged: Option<ErrorMetrics>,
    /// Blurred, against the full truth through the same blur.
    pub blurred_vs_truth_blurred: Option<ErrorMetrics>,
    /// The final image against the composite of the blurred truth.
    pub final_vs_truth: Option<ErrorMetrics>,
    pub occlusion: Option<OcclusionFigures>,
    /// The FLIP heat maps of the grey pairs above, from the error maps their figures came
    /// from (for the run folder's pictures; not in the JSON).
    #[serde(skip)]
    pub heat: AoHeatMaps,
}

/// The heat maps of an [`AoComparison`]'s grey pairs, field for field.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AoHeatMaps {
    pub vs_gl4: Option<Arc<FlipHeat>>,
    pub vs_truth: Option<Arc<FlipHeat>>,
    pub vs_truth_onscreen: Option<Arc<FlipHeat>>,
    pub vs_converged: Option<Arc<FlipHeat>>,
    pub blurred_vs_truth_blurred: Option<Arc<FlipHeat>>,
}

impl OcclusionError {
    /// The share found as a percentage for tables ("-" without one).
    pub fn share_percent(&self) -> String {
        self.share_found
            .map(|s| format!("{:.1}", 100.0 * s))
            .unwrap_or_else(|| "-".into())
    }
}

/// The figures of one set of pixels in a list of [`OcclusionError`]s.
pub fn find<'a>(errors: &'a [OcclusionError], pixels: &str) -> Option<&'a OcclusionError> {
    errors.iter().find(|e| e.pixels == pixels)
}

impl AoComparison {
    pub fn new<'a>(ao: &AoOutputs<'a>, refs: &AoReferences<'a>) -> Result<AoComparison> {
        let (w, h) = (refs.width, refs.height);
        let t = refs.truth.as_ref();
        // The pairs, compared side by side (`on_cores`): the grey ones with their heat maps,
        // then the final image against the truth's composite.
        type Pair<'p> = Box<dyn FnOnce() -> Result<Option<(ErrorMetrics, FlipHeat)>> + Send + 'p>;
        let grey = move |reference: Option<&'a [f32]>, test: &'a [f32]| -> Pair<'a> {
            Box::new(move || {
                reference
                    .map(|r| compare_grey_with_heat(w, h, r, test))
                    .transpose()
            })
        };
        let final_pair = t.and_then(|t| t.final_image).zip(ao.final_image);
        let jobs: Vec<Pair<'a>> = vec![
            grey(refs.gl4, ao.blurred),
            grey(t.map(|t| t.full), ao.raw),
            grey(t.map(|t| t.onscreen), ao.raw),
            grey(refs.converged, ao.raw),
            grey(t.and_then(|t| t.full_blurred), ao.blurred),
            Box::new(move || final_pair.map(|(r, f)| compare_with_heat(r, f)).transpose()),
        ];
        let mut pairs = on_cores(jobs).into_iter();
        let mut next = || -> Result<(Option<ErrorMetrics>, Option<Arc<FlipHeat>>)> {
            Ok(match pairs.next().expect("one result a pair")? {
                Some((m, heat)) => (Some(m), Some(Arc::new(heat))),
                None => (None, None),
            })
        };
        let (vs_gl4, gl4_heat) = next()?;
        let (vs_truth, truth_heat) = next()?;
        let (vs_truth_onscreen, onscreen_heat) = next()?;
        let (vs_converged, converged_heat) = next()?;
        let (blurred_vs_truth_blurred, blurred_heat) = next()?;
        let (final_vs_truth, _) = next()?;
        Ok(AoComparison {
            vs_gl4,
            vs_truth,
            vs_truth_onscreen,
            vs_converged,
            blurred_vs_truth_blurred,
            final_vs_truth,
            heat: AoHeatMaps {
                vs_gl4: gl4_heat,
                vs_truth: truth_heat,
                vs_truth_onscreen: onscreen_heat,
                vs_converged: converged_heat,
                blurred_vs_truth_blurred: blurred_heat,
            },
            occlusion: match t {
                Some(t) if refs.intensity > 0.0 => Some(occlusion_figures(ao.raw, t, refs)?),
                _ => None,
            },
        })
    }
}

fn occlusion_figures(
    raw: &[f32],
    t: &TruthReferences<'_>,
    refs: &AoReferences<'_>,
) -> Result<OcclusionFigures> {
    let n = refs.width as usize * refs.height as usize;
    for (what, v) in [
        ("the AO image", raw),
        ("the full truth", t.full),
        ("the on-screen truth", t.onscreen),
        ("the depth", t.depth),
    ] {
        if v.len() != n {
            bail!("AO comparison: {what} holds {} values, not {n}", v.len());
        }
    }
    if let Some(r) = t.regions.filter(|r| r.len() != n) {
        bail!("AO comparison: {} pixel regions, not {n}", r.len());
    }
    if let Some(c) = refs.converged.filter(|c| c.len() != n) {
        bail!(
            "AO comparison: the converged estimate holds {} values, not {n}",
            c.len()
        );
    }
    let sets = PixelSets::new(t);
    let k = refs.intensity;
    Ok(OcclusionFigures {
        vs_truth: sets.errors(raw, t.full, k),
        vs_truth_onscreen: sets.errors(raw, t.onscreen, k),
        vs_converged: refs.converged.map(|c| sets.errors(raw, c, k)),
        converged_vs_truth_onscreen: refs.converged.map(|c| sets.errors(c, t.onscreen, k)),
    })
}

/// The pixel sets the occlusion figures are given over: each a name and a membership test.
struct PixelSets<'a> {
    t: &'a TruthReferences<'a>,
}

impl<'a> PixelSets<'a> {
    fn new(t: &'a TruthReferences<'a>) -> PixelSets<'a> {
        PixelSets { t }
    }

    fn covered(&self, i: usize) -> bool {
        self.t.depth[i] > 0.0
    }

    fn names(&self) -> Vec<&'static str> {
        let mut v = vec!["all", "agree"];
        if self.t.regions.is_some() {
            v.extend(Region::ALL.iter().map(|r| r.name()));
        }
        v
    }

    fn contains(&self, set: &str, i: usize) -> bool {
        if !self.covered(i) {
            return false;
        }
        match set {
            "all" => true,
            "agree" => (self.t.full[i] - self.t.onscreen[i]).abs() <= AGREE_TOLERANCE,
            region => self
                .t
                .regions
                .and_then(|r| r[i])
                .is_some_and(|r| r.name() == region),
        }
    }

    /// The error of `test` against `reference` (both shaded with `intensity`) over each set.
    fn errors(&self, test: &[f32], reference: &[f32], intensity: f32) -> Vec<OcclusionError> {
        let occ = |v: f32| ((1.0 - v) / intensity) as f64;
        self.names()
            .into_iter()
            .map(|set| {
                let (mut n, mut sr, mut st, mut sa) = (0usize, 0.0f64, 0.0f64, 0.0f64);
                for i in 0..reference.len() {
                    let (r, x) = (reference[i], test[i]);
                    if !(self.contains(set, i) && r.is_finite() && x.is_finite()) {
                        continue;
                    }
                    let (r, x) = (occ(r), occ(x));
                    n += 1;
                    sr += r;
                    st += x;
                    sa += (x - r).abs();
                }
                let m = n.max(1) as f64;
                OcclusionError {
                    pixels: set,
                    count: n,
                    reference_mean: sr / m,
                    mean: st / m,
                    bias: (st - sr) / m,
                    mae: sa / m,
                    share_found: (sr > 0.0).then(|| st / sr),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refs<'a>(truth: Option<TruthReferences<'a>>, gl4: Option<&'a [f32]>) -> AoReferences<'a> {
        AoReferences {
            width: 4,
            height: 3,
            intensity: 2.0,
            gl4,
            truth,
            converged: None,
        }
    }

    #[test]
    fn only_the_references_given_are_compared() {
        let ao = vec![0.5f32; 12];
        let outputs = AoOutputs {
            raw: &ao,
            blurred: &ao,
            final_image: None,
        };
        let darker = vec![0.25f32; 12];
        let depth = vec![1.0f32; 12];
        let truth = TruthReferences {
            full: &darker,
            onscreen: &ao,
            full_blurred: None,
            final_image: None,
            depth: &depth,
            regions: None,
        };
        let c = AoComparison::new(&outputs, &refs(Some(truth), None)).unwrap();
        assert!(c.vs_gl4.is_none() && c.vs_converged.is_none() && c.final_vs_truth.is_none());
        let t = c.vs_truth.unwrap();
        assert!((t.max_abs - 0.25).abs() < 1e-6 && t.flip_mean > 0.0);
        let v = c.vs_truth_onscreen.unwrap();
        assert_eq!((v.max_abs, v.psnr_db), (0.0, None));
        // A reference of the wrong size is an error, not a figure.
        let short = vec![0.5f32; 3];
        assert!(AoComparison::new(&outputs, &refs(None, Some(&short))).is_err());
    }

    #[test]
    fn occlusion_errors_are_in_units_of_occlusion_per_pixel_set() {
        // Intensity 2: AO 0.5 is occlusion 0.25, AO 0.25 is 0.375, AO 1 is 0.
        let ao = [0.5f32, 0.5, 0.5, 1.0, 0.5, 0.5];
        let full = [0.25f32, 0.25, 0.5, 1.0, 0.5, 1.0];
        let onscreen = [0.5f32, 0.25, 0.5, 1.0, 0.5, 1.0];
        // Pixel 5 is background: left out of every set.
        let depth = [1.0f32, 1.0, 1.0, 1.0, 1.0, 0.0];
        let regions = [
            Some(Region::Floor),
            Some(Region::Floor),
            Some(Region::Pews),
            Some(Region::Pews),
            None,
            None,
        ];
        let truth = TruthReferences {
            full: &full,
            onscreen: &onscreen,
            full_blurred: None,
            final_image: None,
            depth: &depth,
            regions: Some(&regions),
        };
        let r = AoReferences {
            width: 3,
            height: 2,
            intensity: 2.0,
            gl4: None,
            truth: Some(truth),
            converged: None,
        };
        let sets = PixelSets::new(&truth);
        let e = sets.errors(&ao, &full, r.intensity);
        let all = find(&e, "all").unwrap();
        assert_eq!(all.count, 5);
        // Reference occlusion 0.375, 0.375, 0.25, 0, 0.25; image 0.25, 0.25, 0.25, 0, 0.25.
        assert!((all.reference_mean - 1.25 / 5.0).abs() < 1e-9);
        assert!((all.bias - (-0.25 / 5.0)).abs() < 1e-9);
        assert!((all.mae - 0.25 / 5.0).abs() < 1e-9);
        assert!((all.share_found.unwrap() - 1.0 / 1.25).abs() < 1e-9);
        // The truths differ at pixel 0 only.
        assert_eq!(find(&e, "agree").unwrap().count, 4);
        let floor = find(&e, "floor").unwrap();
        assert_eq!(floor.count, 2);
        assert!((floor.share_found.unwrap() - 0.5 / 0.75).abs() < 1e-9);
        let pews = find(&e, "pews").unwrap();
        assert_eq!((pews.count, pews.bias, pews.mae), (2, 0.0, 0.0));
        // No occlusion in the reference: no share.
        assert_eq!(find(&e, "walls").unwrap().share_found, None);
        let c = AoComparison::new(
            &AoOutputs {
                raw: &ao,
                blurred: &ao,
                final_image: None,
            },
            &r,
        )
        .unwrap();
        assert_eq!(c.occlusion.unwrap().vs_truth, e);
    }
}
