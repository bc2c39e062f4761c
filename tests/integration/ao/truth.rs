//! The AO images and the ray-traced ground truth are registered and measure the same quantity:
//! on a floor meeting a wall seen obliquely (asymmetric in both image axes, every occluder
//! within the radius on screen and unhidden) the ground truth from gl4's G-buffer and the
//! screen-space methods agree pixel by pixel, and agree far worse with the truth flipped top to
//! bottom or shifted by a pixel. So a large error against the truth on a scene like the hall is
//! the estimators' (occluders hidden from the camera or off screen), not the comparison's.

use crate::support::ao::*;
use glam::Vec3;
use portloss::measure::metrics::compare_grey;
use portloss::passes::ao::AoParams;
use portloss::profile::Tier;
use portloss::scene::{AoMethod, CameraDesc};
use portloss::truth::PixelUnprojector;

/// The camera both tests look at the corner with: above and to the side, so both planes face it.
fn oblique_camera() -> CameraDesc {
    CameraDesc {
        eye: [5.0, 3.0, 6.0],
        target: [0.0, 0.5, 0.5],
        ..CameraDesc::default()
    }
}

/// Mean |a − b| over the pixels of `mask`, `b` read at (x + dx, y + dy) (rows top-down).
fn mean_abs(w: u32, h: u32, mask: &[bool], a: &[f32], b: &[f32], dx: i32, flip: bool) -> f64 {
    let (mut s, mut n) = (0.0f64, 0usize);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let (bx, by) = (x as i32 + dx, if flip { h - 1 - y } else { y });
            if !mask[i] || bx < 0 || bx >= w as i32 {
                continue;
            }
            s += (a[i] - b[(by * w) as usize + bx as usize]).abs() as f64;
            n += 1;
        }
    }
    s / n.max(1) as f64
}

#[test]
fn truth_and_ao_images_are_registered_and_agree_where_every_occluder_is_seen() {
    let mesh = corner();
    let camera = oblique_camera();
    let (w, h) = (160u32, 120u32);
    let base = AoParams {
        intensity: 1.0,
        bias: 0.0,
        ..AoParams::default()
    };
    let (gbuffer, truth) = gl4_truth(&mesh, &camera, (w, h), &base, 1024);
    // Pixels within 1.5 of the crease, |x| < 1.5: their occluders are on screen and in view.
    let inv = camera.view_matrix().inverse();
    let un = PixelUnprojector::new(&camera, w, h);
    let mask: Vec<bool> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let d = gbuffer.depth[i as usize];
            let p = inv.transform_point3(un.position(x, y, d));
            d > 0.0 && p.x.abs() < 1.5 && p.y < 1.5 && p.z < 1.5
        })
        .collect();
    let covered = mask.iter().filter(|m| **m).count();
    assert!(covered > 1500, "{covered} pixels near the crease");
    for (method, params) in [
        (
            AoMethod::Ssao,
            AoParams {
                ssao_samples: 64,
                ..base
            },
        ),
        (
            AoMethod::Hbao,
            AoParams {
                hbao_directions: 16,
                hbao_steps: 16,
                ..base
            },
        ),
        (
            AoMethod::HbaoPlus,
            AoParams {
                hbao_steps: 16,
                ..base
            },
        ),
    ] {
        for under in [Under::Gl4, Under::Webgl1(Tier::desktop())] {
            let r = with_gpu(&under, |g| {
                render_ao(g, &mesh, &camera, (w, h), method, &params, 1)
            })
            .unwrap();
            let method = format!("{} {method}", under.label());
            // The blurred AO (what `run` compares): the per-sample noise of the raw AO would
            // blunt the shift check.
            let same = mean_abs(w, h, &mask, &r.ao, &truth.ao, 0, false);
            let flipped = mean_abs(w, h, &mask, &r.ao, &truth.ao, 0, true);
            let shifted = mean_abs(w, h, &mask, &r.ao, &truth.ao, 2, false);
            let flip = compare_grey(w, h, &truth.ao, &r.ao).unwrap().flip_mean;
            // Measured (gl4, llvmpipe; webgl1 desktop within 0.004 of it): mean |AO - truth| 0.015 / 0.012 / 0.021 (SSAO, HBAO,
            // HBAO+), flipped 0.15, shifted 2 px 0.022 / 0.015 / 0.024; FLIP 0.044 / 0.032 / 0.050.
            eprintln!(
                "{method}: mean |AO - truth| {same:.4} (truth flipped {flipped:.4}, shifted 2 px \
             {shifted:.4}); FLIP over the whole image {flip:.4}"
            );
            assert!(same < 0.03, "{method}: mean |AO - truth| {same}");
            assert!(
                flipped > 4.0 * same,
                "{method}: flipped {flipped} vs {same}"
            );
            assert!(
                shifted > 1.05 * same,
                "{method}: shifted {shifted} vs {same}"
            );
            assert!(flip < 0.1, "{method}: FLIP {flip}");
        }
    }
}

#[test]
fn the_onscreen_truth_is_the_full_truth_where_every_occluder_is_on_screen() {
    // The corner from gl4's G-buffer: both planes face the camera, so nothing within R of a
    // pixel is hidden; pixels whose R-ball (its bounding cube) projects inside the image in
    // front of the near plane have every occluder on screen.
    let mesh = corner();
    let camera = oblique_camera();
    let (w, h) = (120u32, 90u32);
    let params = AoParams {
        radius: 1.0,
        ..AoParams::default()
    };
    let (gbuffer, truth) = gl4_truth(&mesh, &camera, (w, h), &params, 512);
    let un = PixelUnprojector::new(&camera, w, h);
    let r = params.radius;
    let inside = |p: Vec3| {
        un.project(p).is_some_and(|(pix, d)| {
            d >= camera.near && pix.x >= 0.0 && pix.y >= 0.0 && pix.x < w as f32 && pix.y < h as f32
        })
    };
    let mask: Vec<bool> = (0..w * h)
        .map(|i| {
            let d = gbuffer.depth[i as usize];
            let p = un.position(i % w, i / w, d);
            d > 0.0
                && (0..8).all(|c| {
                    let s = |b: u32| if c & b == 0 { -r } else { r };
                    inside(p + Vec3::new(s(1), s(2), s(4)))
                })
        })
        .collect();
    let n = mask.iter().filter(|m| **m).count();
    assert!(n > 1000, "{n} pixels with their R-ball on screen");
    // Same rays, and every hit within R of these pixels is on screen: equal bit for bit.
    let mut occ = 0.0f64;
    for i in (0..(w * h) as usize).filter(|&i| mask[i]) {
        let (full, on) = (truth.occlusion[i], truth.occlusion_onscreen[i]);
        assert_eq!(
            on.to_bits(),
            full.to_bits(),
            "pixel {i}: on-screen {on} full {full}"
        );
        occ += full as f64;
    }
    let occ = occ / n as f64;
    eprintln!("{n} pixels with every occluder on screen: mean occlusion {occ:.4}");
    assert!(occ > 0.05, "mean occlusion {occ}");
}
