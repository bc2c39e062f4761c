//! The AO methods at the defaults a user gets (`AoParams::default()`: bias, intensity, samples,
//! directions and steps as shipped) on scenes whose obscurance is known: a 90° corner (closed
//! form: `truth::scenes::wedge_occlusion_closed`), a box on a plane and a sphere on a plane,
//! against the ray-traced truth at 1024 rays a pixel from gl4's G-buffer, under gl4 and webgl1
//! (`desktop` and `min`). Every occluder of these scenes is on screen and faces the camera, so
//! the on-screen truth is what a screen-space method could reach; the figures are in units of
//! occlusion = (1 − AO) / intensity, before the blur, over the pixels where the full and the
//! on-screen truth agree within 0.005 (the `agree` set of docs/ao.md).

use crate::support::ao::*;
use crate::truth::scenes::wedge_occlusion_closed;
use glam::Vec3;
use portloss::passes::ao::AoParams;
use portloss::profile::Tier;
use portloss::scene::{AoMethod, CameraDesc, Mesh};
use portloss::truth::PixelUnprojector;

const SIZE: (u32, u32) = (200, 150);
const TRUTH_RAYS: u32 = 1024;

/// A box [lo, hi] with flat faces (4 corners each, outward normals), on top of `mesh`.
fn add_box(mesh: &mut Mesh, lo: Vec3, hi: Vec3) {
    let c = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let faces = [
        (
            [
                c(true, false, false),
                c(true, true, false),
                c(true, true, true),
                c(true, false, true),
            ],
            Vec3::X,
        ),
        (
            [
                c(false, false, false),
                c(false, false, true),
                c(false, true, true),
                c(false, true, false),
            ],
            -Vec3::X,
        ),
        (
            [
                c(false, true, false),
                c(false, true, true),
                c(true, true, true),
                c(true, true, false),
            ],
            Vec3::Y,
        ),
        (
            [
                c(false, false, false),
                c(true, false, false),
                c(true, false, true),
                c(false, false, true),
            ],
            -Vec3::Y,
        ),
        (
            [
                c(false, false, true),
                c(true, false, true),
                c(true, true, true),
                c(false, true, true),
            ],
            Vec3::Z,
        ),
        (
            [
                c(false, false, false),
                c(false, true, false),
                c(true, true, false),
                c(true, false, false),
            ],
            -Vec3::Z,
        ),
    ];
    for (mut corners, n) in faces {
        // Wind each face counter-clockwise about its outward normal.
        if (corners[1] - corners[0])
            .cross(corners[2] - corners[0])
            .dot(n)
            < 0.0
        {
            corners.reverse();
        }
        let o = mesh.positions.len() as u32;
        mesh.positions.extend(corners);
        mesh.normals.extend([n; 4]);
        mesh.indices.extend([o, o + 1, o + 2, o, o + 2, o + 3]);
    }
}

/// A UV sphere of `radius` about `centre` (smooth normals), on top of `mesh`.
fn add_sphere(mesh: &mut Mesh, centre: Vec3, radius: f32) {
    let (rings, segments) = (48u32, 96u32);
    let o = mesh.positions.len() as u32;
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            mesh.positions.push(centre + n * radius);
            mesh.normals.push(n);
        }
    }
    let row = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = (o + i * row + j, o + (i + 1) * row + j);
            mesh.indices.extend([a, a + 1, b, a + 1, b + 1, b]);
        }
    }
}

/// The three scenes with their cameras: each occluder on screen and facing the camera.
fn scenes() -> Vec<(&'static str, Mesh, CameraDesc)> {
    let oblique = CameraDesc {
        eye: [5.0, 3.0, 6.0],
        target: [0.0, 0.5, 0.5],
        ..CameraDesc::default()
    };
    let above = CameraDesc {
        eye: [3.0, 4.5, 5.0],
        target: [0.0, 0.3, 0.0],
        ..CameraDesc::default()
    };
    let mut on_box = plane(20.0);
    add_box(
        &mut on_box,
        Vec3::new(-0.5, 0.0, -0.5),
        Vec3::new(0.5, 1.0, 0.5),
    );
    let mut on_sphere = plane(20.0);
    add_sphere(&mut on_sphere, Vec3::new(0.0, 0.75, 0.0), 0.75);
    vec![
        ("corner", corner(), oblique),
        ("box on a plane", on_box, above),
        ("sphere on a plane", on_sphere, above),
    ]
}

/// Pixels whose on-screen truth is at least this occluded: near an occluder (the open plane,
/// most of each image, would otherwise dominate every mean).
const NEAR_AN_OCCLUDER: f32 = 0.02;

/// A method's occlusion against the on-screen truth over the pixels where the truths agree and
/// an occluder is near.
struct Figures {
    pixels: usize,
    truth_mean: f64,
    bias: f64,
    mae: f64,
    share_found: f64,
}

fn figures(method_ao: &[f32], truth: &portloss::truth::Truth, intensity: f32) -> Figures {
    let (mut n, mut st, mut sm, mut sa) = (0usize, 0.0f64, 0.0f64, 0.0f64);
    for (i, &ao) in method_ao.iter().enumerate() {
        let (full, on) = (truth.occlusion[i], truth.occlusion_onscreen[i]);
        if !(full.is_finite() && on.is_finite())
            || truth.rays[i] == 0
            || (full - on).abs() > 0.005
            || on < NEAR_AN_OCCLUDER
        {
            continue;
        }
        let m = ((1.0 - ao) / intensity) as f64;
        n += 1;
        st += on as f64;
        sm += m;
        sa += (m - on as f64).abs();
    }
    let k = n.max(1) as f64;
    Figures {
        pixels: n,
        truth_mean: st / k,
        bias: (sm - st) / k,
        mae: sa / k,
        share_found: sm / st.max(1e-12),
    }
}

// Bounds at the defaults, any scene, method and profile (measured on llvmpipe; webgl1
// `desktop` equals gl4 to the digits shown, `min` within 0.002 of it: the table the test prints).
/// |signed mean bias| of occlusion: worst measured 0.034 (HBAO+ on the corner, `min`).
const MAX_ABS_BIAS: f64 = 0.04;
/// Mean absolute error of occlusion: worst measured 0.061 (SSAO's 16 samples on the sphere).
const MAX_MAE: f64 = 0.07;
/// Share of the truth's occlusion found: measured 76 % (SSAO on the box) to 97 % (HBAO+ on the
/// sphere).
const SHARE_FOUND: std::ops::RangeInclusive<f64> = 0.75..=1.25;

#[test]
fn methods_at_their_defaults_match_the_truth_on_analytic_scenes() {
    let params = AoParams::default();
    let mut failures = Vec::new();
    for (name, mesh, camera) in scenes() {
        let (gbuffer, truth) = gl4_truth(&mesh, &camera, SIZE, &params, TRUTH_RAYS);
        if name == "corner" {
            // The truth itself against the closed form, on floor pixels 0.25–1.5 from the wall.
            let inv = camera.view_matrix().inverse();
            let un = PixelUnprojector::new(&camera, SIZE.0, SIZE.1);
            let (mut worst, mut n) = (0.0f64, 0usize);
            for i in 0..(SIZE.0 * SIZE.1) as usize {
                let d = gbuffer.depth[i];
                let (x, y) = (i as u32 % SIZE.0, i as u32 / SIZE.0);
                let p = inv.transform_point3(un.position(x, y, d));
                if d <= 0.0 || p.y.abs() > 0.02 || !(0.25..1.5).contains(&p.z) || p.x.abs() > 2.0 {
                    continue;
                }
                let want = wedge_occlusion_closed(p.z as f64, params.radius as f64);
                worst = worst.max((truth.occlusion[i] as f64 - want).abs());
                n += 1;
            }
            eprintln!("corner truth vs closed form: {n} floor pixels, max |error| {worst:.4}");
            // 1024 rays: a pixel's standard error is at most about 0.5 / 32 ≈ 0.016; 4σ.
            assert!(
                n > 500 && worst < 0.06,
                "{n} pixels, max |truth - closed form| {worst}"
            );
        }
        for method in AoMethod::ALL {
            for under in [
                Under::Gl4,
                Under::Webgl1(Tier::desktop()),
                Under::Webgl1(Tier::min()),
            ] {
                let r = with_gpu(&under, |g| {
                    render_ao(g, &mesh, &camera, SIZE, method, &params, 1)
                })
                .unwrap_or_else(|e| panic!("{name} {} {method}: {e:#}", under.label()));
                let f = figures(&r.unblurred, &truth, params.intensity);
                let line = format!(
                    "{name:>18} {method:<6} {:<15} {:>6} px  truth {:.4}  bias {:+.4}  MAE {:.4}  found {:.0} %",
                    under.label(),
                    f.pixels,
                    f.truth_mean,
                    f.bias,
                    f.mae,
                    100.0 * f.share_found
                );
                eprintln!("{line}");
                assert!(f.pixels > 2000, "{line}: too few pixels");
                if f.bias.abs() > MAX_ABS_BIAS
                    || f.mae > MAX_MAE
                    || !SHARE_FOUND.contains(&f.share_found)
                {
                    failures.push(line);
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "beyond |bias| {MAX_ABS_BIAS}, MAE {MAX_MAE} or share found {SHARE_FOUND:?}:\n{}",
        failures.join("\n")
    );
}
