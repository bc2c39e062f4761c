//! The difference between two profiles' renderings of one frame: the final image and the
//! geometry pass's G-buffer (what `run.json`'s `difference` reports), and the final image apart
//! from coverage: webgl1 tessellates on the CPU and gl4 on the GPU, so silhouettes may fall on
//! other pixels; those ([`crate::measure::coverage`], the rule `browser-check` uses) and the
//! pixels of the final image they reach through the passes' footprints are counted apart, and
//! the final image is compared again over the rest.

use crate::measure::coverage::{self, Surface};
use crate::measure::image_diff::{self, Image, ImageDiff};
use crate::passes::ao::footprint::Footprint;
use crate::passes::geometry::{self, GBufferData, GBufferDiff};
use anyhow::Result;
use serde::Serialize;

/// One profile's frame as far as the comparison goes.
#[derive(Clone, Copy)]
pub struct FrameImages<'a> {
    pub final_image: &'a Image,
    pub gbuffer: &'a GBufferData,
    /// Whether the G-buffer was stored as RGBA8 (the coarser precision of the rule).
    pub packed: bool,
}

#[derive(Debug, Clone)]
pub struct ProfileDiff {
    /// Final image, RGB.
    pub final_image: ImageDiff,
    pub geometry: GBufferDiff,
    pub coverage: FinalCoverage,
}

/// The final image apart from coverage.
#[derive(Debug, Clone, Serialize)]
pub struct FinalCoverage {
    /// Pixels where the two G-buffers show different surfaces, and their share.
    pub surfaces_differ: usize,
    pub surfaces_differ_share: f64,
    /// Pixels of the final image that read such a pixel through the passes' footprints, and
    /// their share.
    pub reached: usize,
    pub reached_share: f64,
    /// The final image's difference over the other pixels (None when none is left).
    pub outside_reach: Option<ImageDiff>,
}

impl ProfileDiff {
    /// `test` (webgl1) against `reference` (gl4); `to_final`: the footprints of the passes from
    /// the G-buffer to the final image, in order.
    pub fn new(
        reference: FrameImages<'_>,
        test: FrameImages<'_>,
        to_final: &[Footprint],
    ) -> Result<ProfileDiff> {
        Ok(ProfileDiff {
            final_image: image_diff::diff(reference.final_image, test.final_image)?,
            geometry: geometry::compare(reference.gbuffer, test.gbuffer),
            coverage: final_coverage(reference, test, to_final)?,
        })
    }
}

fn final_coverage(
    reference: FrameImages<'_>,
    test: FrameImages<'_>,
    to_final: &[Footprint],
) -> Result<FinalCoverage> {
    let (w, h) = (reference.gbuffer.width, reference.gbuffer.height);
    // The footprints take GL's rows (bottom-up); G-buffers and images are top-down.
    let bottom_up = |g: &GBufferData| -> Vec<Surface> {
        g.depth
            .chunks_exact(w as usize)
            .zip(g.normals.chunks_exact(w as usize))
            .rev()
            .flat_map(|(d, n)| {
                d.iter().zip(n).map(|(d, n)| Surface {
                    normal: n.to_array(),
                    depth: *d,
                })
            })
            .collect()
    };
    let (a, b) = (bottom_up(reference.gbuffer), bottom_up(test.gbuffer));
    let precision = if reference.packed || test.packed {
        coverage::PACKED_GBUFFER
    } else {
        coverage::FLOAT_GBUFFER
    };
    let differ = coverage::surfaces_differ(w, h, &a, &b, precision)?;
    let depth: Vec<f32> = a.iter().map(|s| s.depth).collect();
    let mut reached = differ.clone();
    for f in to_final {
        reached = f.reach(&reached, &depth)?;
    }
    // The pixels left, as one row of each image.
    let (w, h) = (w as usize, h as usize);
    let kept = |img: &Image| -> Image {
        let mut rgba = Vec::new();
        for (k, px) in img.rgba.chunks_exact(4).enumerate() {
            let (x, y) = (k % w, k / w);
            if !reached.set[(h - 1 - y) * w + x] {
                rgba.extend_from_slice(px);
            }
        }
        Image {
            width: (rgba.len() / 4) as u32,
            height: 1,
            rgba,
        }
    };
    let (ka, kb) = (kept(reference.final_image), kept(test.final_image));
    Ok(FinalCoverage {
        surfaces_differ: differ.count(),
        surfaces_differ_share: differ.share(),
        reached: reached.count(),
        reached_share: reached.share(),
        outside_reach: if ka.width == 0 {
            None
        } else {
            Some(image_diff::diff(&ka, &kb)?)
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn a_pixel_on_another_surface_and_its_reach_are_left_out_of_the_final_images_difference() {
        let (w, h) = (8u32, 4u32);
        let n = (w * h) as usize;
        let flat = GBufferData {
            width: w,
            height: h,
            normals: vec![Vec3::Z; n],
            depth: vec![10.0; n],
        };
        // Row 0 is the top (top-down): the test shows background at (2, 0).
        let mut holed = flat.clone();
        holed.depth[2] = 0.0;
        holed.normals[2] = Vec3::ZERO;
        let grey = Image {
            width: w,
            height: h,
            rgba: vec![0.5; n * 4],
        };
        // The final images differ there, beside it, and far from it (3 rows down).
        let mut other = grey.clone();
        for k in [2usize, 3, 3 * 8 + 7] {
            other.rgba[k * 4] = 0.75;
        }
        let frame = |gbuffer, final_image| FrameImages {
            final_image,
            gbuffer,
            packed: false,
        };
        let d = ProfileDiff::new(
            frame(&flat, &grey),
            frame(&holed, &other),
            &[Footprint::Blur { radius: 1 }],
        )
        .unwrap();
        assert_eq!(d.final_image.pixels_differing, 3);
        let c = &d.coverage;
        assert_eq!((c.surfaces_differ, c.reached), (1, 6), "{c:?}");
        let outside = c.outside_reach.as_ref().unwrap();
        assert_eq!((outside.pixels, outside.pixels_differing), (n - 6, 1));
    }
}
