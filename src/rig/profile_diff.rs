//! The difference between two profiles' renderings of one frame: the final image and the
//! geometry pass's G-buffer (what `run.json`'s `difference` reports).

use crate::measure::image_diff::{self, Image, ImageDiff};
use crate::passes::geometry::{self, GBufferData, GBufferDiff};
use anyhow::Result;

/// One profile's frame as far as the comparison goes.
#[derive(Clone, Copy)]
pub struct FrameImages<'a> {
    pub final_image: &'a Image,
    pub gbuffer: &'a GBufferData,
}

#[derive(Debug, Clone)]
pub struct ProfileDiff {
    /// Final image, RGB.
    pub final_image: ImageDiff,
    pub geometry: GBufferDiff,
}

impl ProfileDiff {
    /// `test` (webgl1) against `reference` (gl4).
    pub fn new(reference: FrameImages<'_>, test: FrameImages<'_>) -> Result<ProfileDiff> {
        Ok(ProfileDiff {
            final_image: image_diff::diff(reference.final_image, test.final_image)?,
            geometry: geometry::compare(reference.gbuffer, test.gbuffer),
        })
    }
}
