//! The AO pipeline (linearize depth, SSAO / HBAO / HBAO+, two blur passes, composite) on
//! llvmpipe under gl4 and webgl1: the min tier's fallbacks give finite images for every method;
//! the desktop tier agrees with gl4 within the stated tolerances; an open plane is unoccluded
//! away from its borders; the records name every pass's parameters and fallbacks.

use crate::support::ao::*;
use crate::support::driver::{Driver, MESA_22_3_LLVMPIPE};
use crate::support::tolerance::ImageTolerance;
use portloss::measure::{image_diff, metrics};
use portloss::passes::ao::AoParams;
use portloss::passes::port::PortChange;
use portloss::passes::{PassId, PassRecord};
use portloss::profile::Tier;
use portloss::scene::AoMethod;
use portloss::scene::CameraDesc;

const SIZE: (u32, u32) = (160, 90);

/// gl4 against webgl1 `desktop` on the hall at 160×90, per method. The gate computes the
/// desktop tier's floats at fp32 whatever the driver does with precision qualifiers
/// (`webgl1::precision`), so on Mesa 22.3 llvmpipe the two profiles give the same bits at every
/// pass (every figure 0: [`RECORDED`]). The bounds are for other drivers, whose GL and GL ES
/// contexts may round the same fp32 math apart. They were set, with 1.5–2× headroom, when this
/// Mesa still stored webgl1's float render-target writes (`gl_FragColor`) at fp16, a larger
/// error than any fp32 rounding: blurred AO RMSE / max abs then ssao 0.0045 /
/// 0.056, hbao 0.0048 / 0.103, hbao+ 0.0031 / 0.081; final image RMSE / max abs / FLIP mean
/// ssao 0.0031 / 0.035 / 0.0083, hbao 0.0030 / 0.075 / 0.0112, hbao+ 0.0022 / 0.059 / 0.0092.
/// Blurred AO (grey): RMSE and max abs.
const AO_TOLERANCE: ImageTolerance = ImageTolerance {
    rmse: Some(0.008),
    max_abs: Some(0.16),
    flip_mean: None,
    flip_p99: None,
    min_psnr_db: None,
    nonfinite: 0,
};
/// Final image: RMSE, max abs, FLIP mean.
const FINAL_TOLERANCE: ImageTolerance = ImageTolerance {
    rmse: Some(0.005),
    max_abs: Some(0.12),
    flip_mean: Some(0.02),
    ..AO_TOLERANCE
};

#[test]
fn desktop_tier_agrees_with_gl4_for_every_method() {
    let (mesh, camera) = hall();
    let params = AoParams::default();
    for method in AoMethod::ALL {
        let a = with_gpu(&Under::Gl4, |g| {
            render_ao(g, &mesh, &camera, SIZE, method, &params, 1)
        })
        .unwrap_or_else(|e| panic!("gl4 {method}: {e:#}"));
        let b = with_gpu(&Under::Webgl1(Tier::desktop()), |g| {
            render_ao(g, &mesh, &camera, SIZE, method, &params, 1)
        })
        .unwrap_or_else(|e| panic!("webgl1/desktop {method}: {e:#}"));
        let (w, h) = SIZE;
        AO_TOLERANCE.check(
            &format!("ao/pipeline/desktop/{method}/ao"),
            &grey(w, h, &a.ao),
            &grey(w, h, &b.ao),
        );
        FINAL_TOLERANCE.check(
            &format!("ao/pipeline/desktop/{method}/final"),
            &a.final_image,
            &b.final_image,
        );
        // The AO is not trivially 1: the hall has occlusion both profiles see.
        let occluded = a.ao.iter().filter(|&&v| v < 0.9).count();
        assert!(
            occluded > a.ao.len() / 50,
            "{method}: only {occluded} occluded pixels"
        );
    }
}

#[test]
fn min_tier_fallbacks_give_finite_images_for_every_method() {
    fallbacks_give_finite_images(Tier::min());
}

/// `mobile`: no float colour buffers and no draw buffers either, but 16 texture units (one
/// reinterleave pass) and mediump only.
#[test]
fn mobile_tier_fallbacks_give_finite_images_for_every_method() {
    fallbacks_give_finite_images(Tier::mobile());
}

fn fallbacks_give_finite_images(tier: Tier) {
    let (mesh, camera) = hall();
    let params = AoParams::default();
    let under = Under::Webgl1(tier.clone());
    for method in AoMethod::ALL {
        let r = with_gpu(&under, |g| {
            render_ao(g, &mesh, &camera, SIZE, method, &params, 1)
        })
        .unwrap_or_else(|e| panic!("{} {method}: {e:#}", under.label()));
        for (what, v) in [("AO", &r.ao), ("unblurred AO", &r.unblurred)] {
            assert!(all_finite(v), "{method}: non-finite {what}");
            assert!(
                v.iter().all(|x| (0.0..=1.0).contains(x)),
                "{method}: {what} outside [0, 1]"
            );
        }
        assert!(
            r.final_image.rgba.iter().all(|x| x.is_finite()),
            "{method}: non-finite final image"
        );
        assert!(r.depth.iter().any(|&d| d > 0.0), "{method}: no depth");
        let mean = r.ao.iter().sum::<f32>() / r.ao.len() as f32;
        assert!(mean > 0.5 && mean < 0.999, "{method}: mean AO {mean}");
        // Every pass names the fallbacks it ran, and why.
        for rec in &r.records {
            assert!(
                !rec.fallbacks.is_empty(),
                "{method}: pass {} ran under min without a fallback",
                rec.pass
            );
            assert!(rec.fallbacks.iter().all(|f| !f.detail.is_empty()));
        }
        let kinds = |rec: &PassRecord| -> Vec<PortChange> {
            rec.fallbacks.iter().map(|f| f.kind).collect()
        };
        let lin = &r.records[0];
        assert_eq!(lin.pass, PassId::LinearizeDepth);
        assert!(
            kinds(lin).contains(&PortChange::FloatTargetsToRgba8Packing),
            "{lin:?}"
        );
        if method == AoMethod::HbaoPlus {
            let rec = &r.records[1];
            assert!(
                kinds(rec).contains(&PortChange::TargetsToRepeatedDraws),
                "{rec:?}"
            );
            let split = kinds(rec).contains(&PortChange::SamplersOverPasses);
            assert_eq!(split, tier.max_texture_image_units < 16, "{rec:?}");
            let f = &rec.fallbacks[0].detail;
            assert!(f.contains("16 single-target draws"), "{f}");
            if split {
                assert!(f.contains("2 passes of 8"), "{f}");
            } else {
                assert!(f.contains("one pass choosing among 16 samplers"), "{f}");
            }
        }
    }
}

#[test]
fn open_plane_is_unoccluded_away_from_its_borders() {
    // A 400 × 400 floor seen from 6 units up: every covered pixel is plane, and away from the
    // image border (where samples leave the screen) nothing occludes it.
    let mesh = plane(400.0);
    let camera = CameraDesc {
        eye: [0.0, 6.0, 20.0],
        target: [0.0, 0.0, 0.0],
        ..CameraDesc::default()
    };
    let params = AoParams::default();
    let (w, h) = SIZE;
    let margin = 6;
    for under in [
        Under::Gl4,
        Under::Webgl1(Tier::desktop()),
        Under::Webgl1(Tier::min()),
    ] {
        for method in AoMethod::ALL {
            let r = with_gpu(&under, |g| {
                render_ao(g, &mesh, &camera, SIZE, method, &params, 1)
            })
            .unwrap_or_else(|e| panic!("{} {method}: {e:#}", under.label()));
            let (mut n, mut sum, mut lowest) = (0usize, 0.0f64, 1.0f32);
            for y in margin..h - margin {
                for x in margin..w - margin {
                    let i = (y * w + x) as usize;
                    if r.depth[i] <= 0.0 {
                        continue;
                    }
                    n += 1;
                    sum += r.ao[i] as f64;
                    lowest = lowest.min(r.ao[i]);
                }
            }
            let mean = sum / n.max(1) as f64;
            eprintln!(
                "{} {method}: plane AO mean {mean:.5}, lowest {lowest:.4} over {n} pixels",
                under.label()
            );
            assert!(
                n > (w * h / 3) as usize,
                "{}: plane covers {n} pixels",
                under.label()
            );
            assert!(mean > 0.995, "{} {method}: mean AO {mean}", under.label());
            assert!(
                lowest > 0.95,
                "{} {method}: lowest AO {lowest}",
                under.label()
            );
        }
    }
}

#[test]
fn values_given_to_blur_and_composite_go_through_the_methods_own_filter() {
    // The truth is blurred and composited by the pipeline's own passes
    // (`AoPipeline::blur_and_composite`): given the method's own unblurred AO they must give
    // back the method's blurred AO and final image bit for bit.
    use portloss::measure::timing::PassTimer;
    use portloss::passes::ao::AoPipeline;
    use portloss::passes::geometry::GeometryPass;
    use portloss::passes::FrameParams;
    let (mesh, camera) = hall();
    let (w, h) = SIZE;
    with_gpu(&Under::Gl4, |gpu| {
        let frame = FrameParams::from_camera(&camera, w, h);
        let geometry = GeometryPass::new(gpu, w, h).unwrap();
        let gpu_mesh = gpu.upload_mesh(&mesh).unwrap();
        geometry.draw(gpu, &gpu_mesh, &frame).unwrap();
        for method in AoMethod::ALL {
            let params = AoParams::default();
            let ao = AoPipeline::new(gpu, method, &params, w, h, &geometry).unwrap();
            ao.draw(gpu, &geometry, &frame, &mut PassTimer::new())
                .unwrap();
            let (raw, blurred, final_image) = (
                ao.read_unblurred_ao(gpu).unwrap(),
                ao.read_ao(gpu).unwrap(),
                ao.read_final(gpu).unwrap(),
            );
            assert!(raw != blurred, "{method}: the blur changed nothing");
            let (b, f) = ao.blur_and_composite(gpu, &geometry, &frame, &raw).unwrap();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&b), bits(&blurred), "{method}: blurred");
            assert_eq!(bits(&f.rgba), bits(&final_image.rgba), "{method}: final");
            assert!(ao
                .blur_and_composite(gpu, &geometry, &frame, &raw[1..])
                .is_err());
            ao.delete(gpu);
        }
        gpu.delete_mesh(gpu_mesh);
    });
}

#[test]
fn records_name_every_pass_with_its_parameters() {
    let (mesh, camera) = hall();
    let params = AoParams::default();
    for method in AoMethod::ALL {
        let r = with_gpu(&Under::Gl4, |g| {
            render_ao(g, &mesh, &camera, SIZE, method, &params, 2)
        })
        .unwrap();
        let names: Vec<PassId> = r.records.iter().map(|p| p.pass).collect();
        let method_pass = PassId::from(method);
        assert_eq!(
            names,
            [
                PassId::LinearizeDepth,
                method_pass,
                PassId::Blur,
                PassId::Composite
            ]
        );
        // gl4 runs every pass as designed.
        assert!(
            r.records.iter().all(|p| p.fallbacks.is_empty()),
            "{:?}",
            r.records
        );
        let ao = &r.records[1].params;
        assert_eq!(ao["radius"], params.radius as f64);
        assert_eq!(ao["seed"], params.seed);
        assert!(ao["tables"].is_object());
        assert_eq!(
            r.records[2].params["sharpness"],
            params.blur_sharpness as f64
        );
        // Each pass timed under its own name.
        let timed: Vec<PassId> = r.times.iter().map(|t| t.pass).collect();
        assert_eq!(
            timed,
            [
                PassId::Geometry,
                PassId::LinearizeDepth,
                method_pass,
                PassId::Blur,
                PassId::Composite
            ]
        );
    }
    // webgl1 desktop: the HBAO+ record says how the slices were drawn.
    let r = with_gpu(&Under::Webgl1(Tier::desktop()), |g| {
        render_ao(g, &mesh, &camera, SIZE, AoMethod::HbaoPlus, &params, 1)
    })
    .unwrap();
    let f = &r.records[1].fallbacks[0].detail;
    assert!(
        f.contains("WEBGL_draw_buffers, 8 render targets a draw, 2 draws"),
        "{f}"
    );
    assert!(f.contains("16 samplers"), "{f}");
}

#[test]
fn zero_radius_gives_no_occlusion_and_bad_parameters_are_refused() {
    let (mesh, camera) = hall();
    let zero = AoParams {
        radius: 0.0,
        ..AoParams::default()
    };
    for method in AoMethod::ALL {
        let r = with_gpu(&Under::Gl4, |g| {
            render_ao(g, &mesh, &camera, SIZE, method, &zero, 1)
        })
        .unwrap();
        assert!(
            r.ao.iter().all(|&v| v == 1.0),
            "{method}: AO < 1 at radius 0"
        );
    }
    for bad in [
        AoParams {
            radius: -1.0,
            ..AoParams::default()
        },
        AoParams {
            bias: 1.0,
            ..AoParams::default()
        },
        AoParams {
            ssao_samples: 0,
            ..AoParams::default()
        },
    ] {
        let e = with_gpu(&Under::Gl4, |g| {
            render_ao(g, &mesh, &camera, SIZE, AoMethod::Ssao, &bad, 1)
        })
        .err()
        .expect("refused");
        assert!(e.to_string().contains("AO parameter"), "{e}");
    }
    // An unknown method cannot be named here any more (AoMethod is a type); the command line
    // refuses one: tests/cli.rs, bad_choices_are_clap_errors_with_the_valid_values.
}

/// Every pass's output under one profile, as checksums of its bits: the G-buffer (normals and
/// depth, decoded), the linear depth the AO passes read, the method's AO before the blur, the
/// blurred AO and the composite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct PassChecksums {
    geometry: u64,
    linearize_depth: u64,
    method: u64,
    blur: u64,
    composite: u64,
}

impl PassChecksums {
    fn of(r: &AoRun) -> PassChecksums {
        let g = &r.gbuffer;
        PassChecksums {
            geometry: checksum(
                g.normals
                    .iter()
                    .flat_map(|n| n.to_array())
                    .chain(g.depth.iter().copied()),
            ),
            linearize_depth: checksum(r.depth.iter().copied()),
            method: checksum(r.unblurred.iter().copied()),
            blur: checksum(r.ao.iter().copied()),
            composite: checksum(r.final_image.rgba.iter().copied()),
        }
    }
}

/// webgl1 − gl4, pass by pass.
#[derive(Debug, Clone, Copy)]
struct PassDifference {
    /// geometry: largest angle between the G-buffers' normals (degrees) and largest relative
    /// depth difference.
    normal_max_deg: f64,
    depth_max_rel: f64,
    /// linearize-depth: largest relative difference of the depth the AO passes read.
    linear_depth_max_rel: f64,
    /// The method's AO before the blur, then after it: RMSE and max abs.
    method_rmse: f64,
    method_max: f64,
    blur_rmse: f64,
    blur_max: f64,
    /// composite: RMSE, max abs, FLIP mean.
    composite_rmse: f64,
    composite_max: f64,
    composite_flip_mean: f64,
}

impl PassDifference {
    fn between(gl4: &AoRun, webgl1: &AoRun) -> PassDifference {
        let (w, h) = SIZE;
        let g = portloss::passes::geometry::compare(&gl4.gbuffer, &webgl1.gbuffer);
        let linear_depth_max_rel = gl4
            .depth
            .iter()
            .zip(&webgl1.depth)
            .filter(|(a, b)| **a > 0.0 && **b > 0.0)
            .map(|(a, b)| ((a - b).abs() / a) as f64)
            .fold(0.0, f64::max);
        let method =
            image_diff::diff(&grey(w, h, &gl4.unblurred), &grey(w, h, &webgl1.unblurred)).unwrap();
        let blur = image_diff::diff(&grey(w, h, &gl4.ao), &grey(w, h, &webgl1.ao)).unwrap();
        let composite = metrics::compare(&gl4.final_image, &webgl1.final_image).unwrap();
        PassDifference {
            normal_max_deg: g.normal_max_deg,
            depth_max_rel: g.depth_max_rel,
            linear_depth_max_rel,
            method_rmse: method.rmse,
            method_max: method.max_abs,
            blur_rmse: blur.rmse,
            blur_max: blur.max_abs,
            composite_rmse: composite.rmse,
            composite_max: composite.max_abs,
            composite_flip_mean: composite.flip_mean,
        }
    }

    fn figures(&self) -> [(&'static str, f64); 10] {
        [
            ("geometry normal max deg", self.normal_max_deg),
            ("geometry depth max rel", self.depth_max_rel),
            ("linearize-depth max rel", self.linear_depth_max_rel),
            ("method rmse", self.method_rmse),
            ("method max", self.method_max),
            ("blur rmse", self.blur_rmse),
            ("blur max", self.blur_max),
            ("composite rmse", self.composite_rmse),
            ("composite max", self.composite_max),
            ("composite FLIP mean", self.composite_flip_mean),
        ]
    }
}

/// What one (tier, method) gave: the difference and both profiles' checksums.
struct Recorded {
    tier: &'static str,
    method: &'static str,
    difference: PassDifference,
    gl4: PassChecksums,
    webgl1: PassChecksums,
}

/// The figures below are written with 7 significant digits.
const RECORDED_REL: f64 = 1e-6;

/// The driver [`RECORDED`] was taken on: its bits and 7-digit figures hold there only.
const RECORDED_ON: Driver = MESA_22_3_LLVMPIPE;

/// Bounds on webgl1 − gl4 that hold on any driver, checked where [`RECORDED`] does not apply:
/// blurred AO RMSE, final image RMSE and FLIP mean.
struct Bounds {
    blur_rmse: f64,
    composite_rmse: f64,
    composite_flip_mean: f64,
}

/// `desktop`: [`AO_TOLERANCE`] and [`FINAL_TOLERANCE`]'s. `min` and `mobile` (RGBA8-packed
/// depth, binary16 fragment mediump, the gate's rounding on any driver): twice the largest
/// figure [`RECORDED`] (blur RMSE 1.02e-2, composite RMSE 5.69e-3, FLIP 1.71e-2).
fn bounds(tier: &str) -> Bounds {
    match tier {
        "desktop" => Bounds {
            blur_rmse: 0.008,
            composite_rmse: 0.005,
            composite_flip_mean: 0.02,
        },
        _ => Bounds {
            blur_rmse: 0.02,
            composite_rmse: 0.012,
            composite_flip_mean: 0.035,
        },
    }
}

/// Measured on the hall at 160×90 at commit 3440de9, before the shared library, and again
/// after it (the same figures and bits); re-recorded when the gate began to enforce the tier's
/// precision model (webgl1::precision), which changed every webgl1 figure. In short, webgl1 −
/// gl4 (G-buffer normal max deg, linear depth max rel; then method RMSE / blur RMSE / composite
/// FLIP mean):
///   desktop: 0.0343°, 0; every AO pass 0 (was: depth 4.81e-4 from Mesa's fp16 stores; ssao
///            4.39e-3 / 4.54e-3 / 8.26e-3, hbao 9.64e-3 / 4.75e-3 / 1.11e-2, hbao+ 7.18e-3 /
///            3.09e-3 / 9.15e-3)
///   min and mobile (RGBA8-packed depth, binary16 fragment mediump; the same): 0.333°, 1.04e-3;
///            ssao 1.67e-2 / 9.46e-3 / 1.71e-2, hbao 1.75e-2 / 1.01e-2 / 1.66e-2, hbao+ 1.81e-2
///            / 1.02e-2 / 1.60e-2 (was: 9.45e-3; ssao 1.53e-2 / 1.18e-2 / 1.95e-2, hbao 3.13e-2 /
///            1.77e-2 / 3.43e-2, hbao+ 2.50e-2 / 1.29e-2 / 2.55e-2)
/// HBAO and HBAO+ re-recorded when the horizon march took t² spacing and the falloff's mean over
/// the gap (before: hbao 1.64e-2 / 8.14e-3 / 1.54e-2, hbao+ 1.39e-2 / 6.22e-3 / 1.38e-2); SSAO
/// when its depth bias and range check changed (before: 1.42e-2 / 8.17e-3 / 1.59e-2); HBAO+ when
/// its first step came from the full-resolution depth (before: 1.91e-2 / 8.76e-3 / 1.60e-2).
const RECORDED: [Recorded; 9] = [
    Recorded {
        tier: "desktop",
        method: "ssao",
        difference: PassDifference {
            normal_max_deg: 3.426402e-2,
            depth_max_rel: 0.000000e0,
            linear_depth_max_rel: 0.000000e0,
            method_rmse: 0.000000e0,
            method_max: 0.000000e0,
            blur_rmse: 0.000000e0,
            blur_max: 0.000000e0,
            composite_rmse: 0.000000e0,
            composite_max: 0.000000e0,
            composite_flip_mean: 0.000000e0,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x522d7b9f32c14f12,
            blur: 0x2d651b7001c5308f,
            composite: 0xa8dcc4adf92ce219,
        },
        webgl1: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x522d7b9f32c14f12,
            blur: 0x2d651b7001c5308f,
            composite: 0xa8dcc4adf92ce219,
        },
    },
    Recorded {
        tier: "min",
        method: "ssao",
        difference: PassDifference {
            normal_max_deg: 3.333784e-1,
            depth_max_rel: 1.042828e-3,
            linear_depth_max_rel: 1.042828e-3,
            method_rmse: 1.667262e-2,
            method_max: 1.893382e-1,
            blur_rmse: 9.457068e-3,
            blur_max: 9.558821e-2,
            composite_rmse: 5.288029e-3,
            composite_max: 6.666666e-2,
            composite_flip_mean: 1.710959e-2,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x522d7b9f32c14f12,
            blur: 0x2d651b7001c5308f,
            composite: 0xa8dcc4adf92ce219,
        },
        webgl1: PassChecksums {
            geometry: 0x6ae73cde123b170f,
            linearize_depth: 0xaa58321c6d0c6167,
            method: 0x5bc18bae8fbe33e9,
            blur: 0xd46be1f07ad63fd5,
            composite: 0x9362c0ad8109f4b0,
        },
    },
    Recorded {
        tier: "mobile",
        method: "ssao",
        difference: PassDifference {
            normal_max_deg: 3.333784e-1,
            depth_max_rel: 1.042828e-3,
            linear_depth_max_rel: 1.042828e-3,
            method_rmse: 1.667262e-2,
            method_max: 1.893382e-1,
            blur_rmse: 9.457068e-3,
            blur_max: 9.558821e-2,
            composite_rmse: 5.288029e-3,
            composite_max: 6.666666e-2,
            composite_flip_mean: 1.710959e-2,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x522d7b9f32c14f12,
            blur: 0x2d651b7001c5308f,
            composite: 0xa8dcc4adf92ce219,
        },
        webgl1: PassChecksums {
            geometry: 0x6ae73cde123b170f,
            linearize_depth: 0xaa58321c6d0c6167,
            method: 0x5bc18bae8fbe33e9,
            blur: 0xd46be1f07ad63fd5,
            composite: 0x9362c0ad8109f4b0,
        },
    },
    Recorded {
        tier: "desktop",
        method: "hbao",
        difference: PassDifference {
            normal_max_deg: 3.426402e-2,
            depth_max_rel: 0.000000e0,
            linear_depth_max_rel: 0.000000e0,
            method_rmse: 0.000000e0,
            method_max: 0.000000e0,
            blur_rmse: 0.000000e0,
            blur_max: 0.000000e0,
            composite_rmse: 0.000000e0,
            composite_max: 0.000000e0,
            composite_flip_mean: 0.000000e0,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x98c79740e4a0a385,
            blur: 0xc48282d4c3b5d94d,
            composite: 0x46ad53355f841ce5,
        },
        webgl1: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x98c79740e4a0a385,
            blur: 0xc48282d4c3b5d94d,
            composite: 0x46ad53355f841ce5,
        },
    },
    Recorded {
        tier: "min",
        method: "hbao",
        difference: PassDifference {
            normal_max_deg: 3.333784e-1,
            depth_max_rel: 1.042828e-3,
            linear_depth_max_rel: 1.042828e-3,
            method_rmse: 1.747001e-2,
            method_max: 5.015602e-1,
            blur_rmse: 1.010613e-2,
            blur_max: 4.988112e-1,
            composite_rmse: 5.687745e-3,
            composite_max: 2.196079e-1,
            composite_flip_mean: 1.662511e-2,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x98c79740e4a0a385,
            blur: 0xc48282d4c3b5d94d,
            composite: 0x46ad53355f841ce5,
        },
        webgl1: PassChecksums {
            geometry: 0x6ae73cde123b170f,
            linearize_depth: 0xaa58321c6d0c6167,
            method: 0xaada46d45d982209,
            blur: 0x504fbd0e36ca128e,
            composite: 0xc4e9fdccfa3acffd,
        },
    },
    Recorded {
        tier: "mobile",
        method: "hbao",
        difference: PassDifference {
            normal_max_deg: 3.333784e-1,
            depth_max_rel: 1.042828e-3,
            linear_depth_max_rel: 1.042828e-3,
            method_rmse: 1.747001e-2,
            method_max: 5.015602e-1,
            blur_rmse: 1.010613e-2,
            blur_max: 4.988112e-1,
            composite_rmse: 5.687745e-3,
            composite_max: 2.196079e-1,
            composite_flip_mean: 1.662511e-2,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0x98c79740e4a0a385,
            blur: 0xc48282d4c3b5d94d,
            composite: 0x46ad53355f841ce5,
        },
        webgl1: PassChecksums {
            geometry: 0x6ae73cde123b170f,
            linearize_depth: 0xaa58321c6d0c6167,
            method: 0xaada46d45d982209,
            blur: 0x504fbd0e36ca128e,
            composite: 0xc4e9fdccfa3acffd,
        },
    },
    Recorded {
        tier: "desktop",
        method: "hbao+",
        difference: PassDifference {
            normal_max_deg: 3.426402e-2,
            depth_max_rel: 0.000000e0,
            linear_depth_max_rel: 0.000000e0,
            method_rmse: 0.000000e0,
            method_max: 0.000000e0,
            blur_rmse: 0.000000e0,
            blur_max: 0.000000e0,
            composite_rmse: 0.000000e0,
            composite_max: 0.000000e0,
            composite_flip_mean: 0.000000e0,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0xdade056a726048fb,
            blur: 0xa5a9817ce89b2c7e,
            composite: 0x2f25a7c89089136b,
        },
        webgl1: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0xdade056a726048fb,
            blur: 0xa5a9817ce89b2c7e,
            composite: 0x2f25a7c89089136b,
        },
    },
    Recorded {
        tier: "min",
        method: "hbao+",
        difference: PassDifference {
            normal_max_deg: 3.333784e-1,
            depth_max_rel: 1.042828e-3,
            linear_depth_max_rel: 1.042828e-3,
            method_rmse: 1.808953e-2,
            method_max: 5.843168e-1,
            blur_rmse: 1.017645e-2,
            blur_max: 5.809914e-1,
            composite_rmse: 5.567493e-3,
            composite_max: 2.549020e-1,
            composite_flip_mean: 1.602442e-2,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0xdade056a726048fb,
            blur: 0xa5a9817ce89b2c7e,
            composite: 0x2f25a7c89089136b,
        },
        webgl1: PassChecksums {
            geometry: 0x6ae73cde123b170f,
            linearize_depth: 0xaa58321c6d0c6167,
            method: 0x5284342e73681c6e,
            blur: 0xe28000efffa8e1a6,
            composite: 0xc49a201b3b01509b,
        },
    },
    Recorded {
        tier: "mobile",
        method: "hbao+",
        difference: PassDifference {
            normal_max_deg: 3.333784e-1,
            depth_max_rel: 1.042828e-3,
            linear_depth_max_rel: 1.042828e-3,
            method_rmse: 1.808953e-2,
            method_max: 5.843168e-1,
            blur_rmse: 1.017645e-2,
            blur_max: 5.809914e-1,
            composite_rmse: 5.567493e-3,
            composite_max: 2.549020e-1,
            composite_flip_mean: 1.602442e-2,
        },
        gl4: PassChecksums {
            geometry: 0xf804c9e776f53ed4,
            linearize_depth: 0x2da49a9e6a4ef80,
            method: 0xdade056a726048fb,
            blur: 0xa5a9817ce89b2c7e,
            composite: 0x2f25a7c89089136b,
        },
        webgl1: PassChecksums {
            geometry: 0x6ae73cde123b170f,
            linearize_depth: 0xaa58321c6d0c6167,
            method: 0x5284342e73681c6e,
            blur: 0xe28000efffa8e1a6,
            composite: 0xc49a201b3b01509b,
        },
    },
];

/// The two dialects' passes (glsl_gl4/ and glsl_es2/, sharing glsl_shared/) on the hall at
/// 160×90: per tier and method, the webgl1 − gl4 difference of every pass is the one
/// [`RECORDED`] before the shared library (to the digits written there), and every pass's
/// output under each profile is the same to the bit (checksums). Recorded on Mesa 22.3
/// llvmpipe ([`RECORDED_ON`]): another driver gives other bits, so there the test says the
/// record does not apply and checks [`bounds`] instead.
#[test]
fn every_pass_differs_between_dialects_as_recorded() {
    let (mesh, camera) = hall();
    let params = AoParams::default();
    let mut seen = Vec::new();
    for method in AoMethod::ALL {
        let gl4 = with_gpu(&Under::Gl4, |g| {
            render_ao(g, &mesh, &camera, SIZE, method, &params, 1)
        })
        .unwrap_or_else(|e| panic!("gl4 {method}: {e:#}"));
        for tier in [Tier::desktop(), Tier::min(), Tier::mobile()] {
            let webgl1 = with_gpu(&Under::Webgl1(tier.clone()), |g| {
                render_ao(g, &mesh, &camera, SIZE, method, &params, 1)
            })
            .unwrap_or_else(|e| panic!("webgl1/{} {method}: {e:#}", tier.name));
            let d = PassDifference::between(&gl4, &webgl1);
            let (c4, c1) = (PassChecksums::of(&gl4), PassChecksums::of(&webgl1));
            eprintln!(
                "    Recorded {{\n        tier: {:?},\n        method: {:?},\n        difference: {},\n        gl4: {c4:#x?},\n        webgl1: {c1:#x?},\n    }},",
                tier.name,
                method.name(),
                format_difference(&d)
            );
            seen.push((tier.name.clone(), method, d, c4, c1));
        }
    }
    assert_eq!(seen.len(), RECORDED.len(), "one record per tier and method");
    if !RECORDED_ON.applies("ao/pipeline.rs RECORDED") {
        for (tier, method, d, _, _) in &seen {
            let b = bounds(tier);
            for (name, now, bound) in [
                ("blur rmse", d.blur_rmse, b.blur_rmse),
                ("composite rmse", d.composite_rmse, b.composite_rmse),
                (
                    "composite FLIP mean",
                    d.composite_flip_mean,
                    b.composite_flip_mean,
                ),
            ] {
                assert!(
                    now <= bound,
                    "{tier} {method}: {name} is {now:e}, bound {bound}"
                );
            }
        }
        return;
    }
    for (tier, method, d, c4, c1) in &seen {
        let r = RECORDED
            .iter()
            .find(|r| r.tier == tier && r.method == method.name())
            .unwrap_or_else(|| panic!("no record for {tier} {method}"));
        for ((name, now), (_, then)) in d.figures().iter().zip(r.difference.figures()) {
            assert!(
                (now - then).abs() <= RECORDED_REL * then.abs(),
                "{tier} {method}: {name} is {now:e}, recorded {then:e}"
            );
        }
        assert_eq!(*c4, r.gl4, "{tier} {method}: gl4 pass outputs changed");
        assert_eq!(
            *c1, r.webgl1,
            "{tier} {method}: webgl1 pass outputs changed"
        );
    }
}

/// A [`PassDifference`] as Rust source, for [`RECORDED`].
fn format_difference(d: &PassDifference) -> String {
    let names = [
        "normal_max_deg",
        "depth_max_rel",
        "linear_depth_max_rel",
        "method_rmse",
        "method_max",
        "blur_rmse",
        "blur_max",
        "composite_rmse",
        "composite_max",
        "composite_flip_mean",
    ];
    let fields: String = names
        .iter()
        .zip(d.figures())
        .map(|(n, (_, v))| format!("            {n}: {v:.6e},\n"))
        .collect();
    format!("PassDifference {{\n{fields}        }}")
}
