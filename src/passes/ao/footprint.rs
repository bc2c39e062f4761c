//! How far a pass's result at a pixel reads its inputs: the pixels a coverage difference
//! ([`crate::measure::coverage`]) reaches through each pass. Each bound follows the pass's
//! shader and holds for every sample it can take, whatever the jitter or kernel:
//!
//! - geometry, linearize-depth, composite, shade: the pixel itself.
//! - SSAO (`glsl_shared/ssao.glsl`): kernel points S = P + k·R, |k| ≤ 1, around the view
//!   position P at depth d, read at the texel S projects to. A point within R of P projects at
//!   most `s·R·sqrt(2 + tx² + ty²) / (d − R)` pixels from P's pixel, (tx, ty) the pixel's
//!   tangent coordinates (view x/depth, y/depth) and s the pixels per unit of them; + 1 for the
//!   floor to a texel. At d ≤ R a kernel point can reach the camera plane: the whole image.
//! - HBAO, HBAO+ (`glsl_shared/horizon.glsl`): the normal from the ±1 neighbours, then samples at
//!   `max(t²·R_px, j + 1)` cells, t < 1, j < STEPS, snapped to a cell (HBAO's cell is a pixel,
//!   HBAO+'s a quarter-resolution slice texel, 4 pixels): within `cell·(max(R_px/cell, STEPS) +
//!   1) + 1` pixels, R_px = radius_to_screen / d (HBAO+'s full-resolution first step is inside).
//! - blur: BLUR_RADIUS taps along x, then along y, of the AO and the depth: the square of that
//!   radius around the pixel, of what reached the AO it blurs.

use crate::measure::coverage::Mask;
use anyhow::{bail, Result};

/// The neighbourhood a pass reads, with the settings it ran with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Footprint {
    /// Its inputs at the pixel itself.
    Pixel,
    Ssao {
        /// `uProjInfo`: tangent coordinates = uv · xy + zw, uv = (pixel + 0.5) / size.
        proj_info: [f32; 4],
        /// The world-space radius R.
        radius: f32,
    },
    Horizon {
        /// R in pixels at depth 1.
        radius_to_screen: f32,
        steps: u32,
        /// Pixels per cell of the march grid: 1 (HBAO), 4 (HBAO+).
        cell: u32,
    },
    /// A separable square of this radius in pixels.
    Blur { radius: u32 },
}

impl Footprint {
    /// The pixels whose result reads a pixel of `input` (what reached the pass's inputs),
    /// `depth` the linear view depth of each pixel (0 = background; rows bottom-up, as GL's
    /// pixel y, in the mask's order).
    pub fn reach(&self, input: &Mask, depth: &[f32]) -> Result<Mask> {
        let (w, h) = (input.width as usize, input.height as usize);
        if depth.len() != w * h {
            bail!(
                "a {}x{} mask with {} depths ({} expected)",
                w,
                h,
                depth.len(),
                w * h
            );
        }
        let d = |x: usize, y: usize| depth[y * w + x];
        Ok(match *self {
            Footprint::Pixel => input.clone(),
            Footprint::Blur { radius } => input.dilate_square(radius as usize),
            Footprint::Ssao { proj_info, radius } => {
                let r = radius.abs();
                let s = (w as f32 / proj_info[0].abs()).max(h as f32 / proj_info[1].abs());
                input.within(|x, y| {
                    let depth = d(x, y);
                    if depth <= 0.0 {
                        return 0.0; // background: the pass writes no AO from its inputs
                    }
                    if depth <= r {
                        return f32::INFINITY;
                    }
                    let tx = (x as f32 + 0.5) / w as f32 * proj_info[0] + proj_info[2];
                    let ty = (y as f32 + 0.5) / h as f32 * proj_info[1] + proj_info[3];
                    s * r * (2.0 + tx * tx + ty * ty).sqrt() / (depth - r) + 1.0
                })
            }
            Footprint::Horizon {
                radius_to_screen,
                steps,
                cell,
            } => {
                let cell = cell as f32;
                input.within(|x, y| {
                    let depth = d(x, y);
                    if depth <= 0.0 {
                        return 0.0;
                    }
                    let r_px = radius_to_screen.abs() / depth;
                    cell * ((r_px / cell).max(steps as f32) + 1.0) + 1.0
                })
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reach_grows_nearer_the_camera_and_covers_everything_inside_the_radius() {
        let (w, h) = (64u32, 36u32);
        let mut m = Mask::empty(w, h);
        m.set[18 * 64 + 32] = true;
        let flat = |depth: f32| vec![depth; (w * h) as usize];
        // A 90° field of view: tangent coordinates in [-1, 1] vertically.
        let ssao = Footprint::Ssao {
            proj_info: [2.0 * 64.0 / 36.0, 2.0, -64.0 / 36.0, -1.0],
            radius: 2.0,
        };
        let near = ssao.reach(&m, &flat(10.0)).unwrap().count();
        let far = ssao.reach(&m, &flat(40.0)).unwrap().count();
        assert!(far > 1 && far < near, "{far} {near}");
        assert_eq!(
            ssao.reach(&m, &flat(1.5)).unwrap().count(),
            (w * h) as usize
        );
        // Background pixels read nothing.
        assert_eq!(ssao.reach(&m, &flat(0.0)).unwrap().count(), 1);
        // HBAO at R_px = 4 and 4 steps: within 4 + 1 + 1 = 6 pixels; HBAO+'s cells make it 21.
        let hbao = Footprint::Horizon {
            radius_to_screen: 40.0,
            steps: 4,
            cell: 1,
        };
        let reached = hbao.reach(&m, &flat(10.0)).unwrap();
        assert!(reached.set[18 * 64 + 38] && !reached.set[18 * 64 + 39]);
        let plus = Footprint::Horizon {
            radius_to_screen: 40.0,
            steps: 4,
            cell: 4,
        };
        let reached = plus.reach(&m, &flat(10.0)).unwrap();
        assert!(reached.set[18 * 64 + 53] && !reached.set[18 * 64 + 54]);
        assert_eq!(Footprint::Pixel.reach(&m, &flat(1.0)).unwrap(), m);
        assert!(Footprint::Blur { radius: 1 }.reach(&m, &flat(1.0)).is_ok());
        assert!(Footprint::Pixel.reach(&m, &flat(1.0)[1..]).is_err());
    }
}
