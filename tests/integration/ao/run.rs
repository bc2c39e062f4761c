//! `portloss run --ao` and `portloss sweep` end to end on llvmpipe, at small sizes and few
//! truth rays so they stay fast: the AO images, the metrics against gl4 and against the ground
//! truth, and the sweep's CSV and JSON.

use portloss::cli::args::{FrameArgs, TruthArgs};
use portloss::cli::bench::{bench_ao, format_bench_ao, BenchAoArgs};
use portloss::cli::run::{run, RunOptions};
use portloss::cli::sweep::{sweep, SweepArgs};
use portloss::passes::PassId;
use portloss::profile::{ProfileChoice, ProfileKind, Tier};
use portloss::rig::frames::FrameOptions;
use portloss::rig::truth::TruthOptions;
use portloss::scene::{AoMethod, Scene, Size};
use std::path::Path;

const SIZE: Size = Size {
    width: 160,
    height: 90,
};
const RAYS: u32 = 64;
const METHODS: [&str; 3] = ["ssao", "hbao", "hbao+"];
/// One measured frame, no warm-up.
const ONE_FRAME: FrameOptions = FrameOptions {
    frames: 1,
    warmup: 0,
};

fn hall() -> Scene {
    Scene::builtin("hall").unwrap()
}

/// The truth at the default target with a cap of `rays` (below the least rays the target
/// needs, so every pixel gets `rays`: fast, and it exercises the cap's reporting).
fn truth_args(rays: u32, cache: &Path) -> TruthOptions {
    TruthOptions {
        truth_rays: rays,
        truth_error: portloss::truth::DEFAULT_TARGET_ERROR,
        no_truth: false,
        cache_dir: Some(cache.to_path_buf()),
    }
}

fn finite_metrics(m: &serde_json::Value, what: &str) {
    for key in ["flip_mean", "flip_p99", "ssim", "dssim", "max_abs", "rmse"] {
        let v = m[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{what}: {key} missing or not a number: {m}"));
        assert!(v.is_finite(), "{what}: {key} = {v}");
    }
    // PSNR is null exactly for identical images: a method against the truth never is; webgl1
    // `desktop` against gl4 is (the tier's precision model computes it at fp32, as gl4).
    match m["psnr_db"].as_f64() {
        Some(psnr) => assert!(psnr.is_finite() && psnr > 0.0, "{what}: psnr {psnr}"),
        None => assert!(
            m["psnr_db"].is_null() && m["rmse"] == 0.0 && m["max_abs"] == 0.0,
            "{what}: psnr_db null for images that differ: {m}"
        ),
    }
    assert_eq!(m["nonfinite_test"], 0, "{what}: NaN/Inf in the AO image");
    assert_eq!(m["nonfinite_ref"], 0, "{what}: NaN/Inf in the reference");
    let flip = m["flip_mean"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&flip), "{what}: FLIP mean {flip}");
}

#[test]
fn run_ao_on_hall_writes_images_and_metrics_for_every_method_and_profile() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let opts = RunOptions {
        scene: Some(hall()),
        size: Some(SIZE),
        out: out.clone(),
        frames: ONE_FRAME,
        quiet: true,
        ao: Some(AoMethod::ALL.to_vec()),
        truth: truth_args(RAYS, &dir.path().join("cache")),
        ..RunOptions::default()
    };
    let summary = run(&opts).unwrap();
    let truth = summary.truth.as_ref().expect("the ground truth ran");
    assert_eq!(truth.ao.len(), (SIZE.width * SIZE.height) as usize);
    assert!(!truth.from_cache);

    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).unwrap()).unwrap();
    let plan = &record["pass_plan"]["run"];
    for pass in [
        "geometry",
        "linearize-depth",
        "ssao",
        "hbao",
        "hbao+",
        "blur",
        "composite",
    ] {
        assert!(
            plan.as_array().unwrap().iter().any(|p| p == pass),
            "{pass} not in the plan: {plan}"
        );
    }
    let shade = record["pass_plan"]["left_out"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["pass"] == "shade")
        .expect("shade left out");
    assert!(shade["reason"]
        .as_str()
        .unwrap()
        .contains("AO scenes end in the composite pass"));
    assert!(record["ao_truth"]["mesh"].as_str().is_some());
    let ts = &record["ao_truth"]["summary"];
    assert_eq!(ts["max_rays_per_pixel"], RAYS);
    assert_eq!(ts["rays_per_pixel_max"], RAYS);
    assert_eq!(ts["rays_per_pixel_mean"].as_f64(), Some(RAYS as f64));
    assert_eq!(
        ts["target_error"].as_f64().map(|v| v as f32),
        Some(portloss::truth::DEFAULT_TARGET_ERROR)
    );
    // At 64 rays the hall's occluded pixels cannot reach 0.003: they are counted at the cap.
    let at_cap = ts["pixels_at_cap"].as_u64().unwrap();
    assert!(
        at_cap > 0 && at_cap <= ts["covered_pixels"].as_u64().unwrap(),
        "{at_cap} pixels at the cap"
    );
    for f in [
        "truth/ao.png",
        "truth/ao-onscreen.png",
        "truth/ao-blurred.png",
        "truth/final.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    for method in METHODS {
        assert!(out.join(format!("gl4/ao/{method}-converged.png")).is_file());
    }
    assert!(record["ao_comparison"]["vs_converged"].as_str().is_some());

    for profile in ["gl4", "webgl1"] {
        let p = record["profiles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["profile"] == profile)
            .unwrap();
        assert!(out.join(profile).join("final.png").is_file());
        let ao = p["ao"].as_array().unwrap();
        assert_eq!(ao.len(), METHODS.len(), "{profile}");
        for (m, method) in ao.iter().zip(METHODS) {
            assert_eq!(m["method"], method);
            assert!(out.join(profile).join(format!("ao/{method}.png")).is_file());
            assert!(out
                .join(profile)
                .join(format!("final-{method}.png"))
                .is_file());
            let times: Vec<&str> = m["times"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| t["pass"].as_str().unwrap())
                .collect();
            assert_eq!(
                times,
                vec!["linearize-depth", method, "blur", "composite"],
                "{profile} {method}"
            );
            assert!(m["ao_median_ms"].as_f64().unwrap() > 0.0);
            let what = format!("{profile} {method} vs truth");
            finite_metrics(&m["vs_truth"]["metrics"], &what);
            finite_metrics(
                &m["vs_truth_onscreen"]["metrics"],
                &format!("{what} (on-screen)"),
            );
            for key in ["vs_converged", "blurred_vs_truth_blurred"] {
                finite_metrics(&m[key]["metrics"], &format!("{what} ({key})"));
                assert!(out.join(m[key]["heat_map"].as_str().unwrap()).is_file());
            }
            finite_metrics(&m["final_vs_truth"], &format!("{what} (final image)"));
            assert!(out
                .join(profile)
                .join(format!("ao/{method}-unblurred.png"))
                .is_file());
            // Occlusion figures over every pixel set, the hall's regions included, each with
            // pixels in it; |bias| <= MAE by definition.
            let occ = &m["occlusion"];
            for key in [
                "vs_truth",
                "vs_truth_onscreen",
                "vs_converged",
                "converged_vs_truth_onscreen",
            ] {
                let sets = occ[key]
                    .as_array()
                    .unwrap_or_else(|| panic!("{what}: {key}"));
                let names: Vec<&str> = sets.iter().map(|e| e["pixels"].as_str().unwrap()).collect();
                assert_eq!(
                    names,
                    ["all", "agree", "floor", "walls", "columns", "arches", "pews"],
                    "{what} {key}"
                );
                for e in sets {
                    let (bias, mae) = (e["bias"].as_f64().unwrap(), e["mae"].as_f64().unwrap());
                    assert!(e["count"].as_u64().unwrap() > 0, "{what} {key}: {e}");
                    assert!(bias.abs() <= mae + 1e-12, "{what} {key}: {e}");
                }
            }
            assert!(out
                .join(m["vs_truth"]["heat_map"].as_str().unwrap())
                .is_file());
            if profile == "gl4" {
                assert!(m["vs_gl4"].is_null(), "gl4 is not compared with itself");
            } else {
                let what = format!("{profile} {method} vs gl4");
                finite_metrics(&m["vs_gl4"]["metrics"], &what);
                assert!(out
                    .join(m["vs_gl4"]["heat_map"].as_str().unwrap())
                    .is_file());
                // The port loss is far below the methods' error against the truth.
                let port = m["vs_gl4"]["metrics"]["flip_mean"].as_f64().unwrap();
                assert!(port < 0.1, "{what}: FLIP {port}");
            }
        }
    }

    // A second run reads the truth from the cache and gives the same metrics.
    let out2 = dir.path().join("out2");
    let summary2 = run(&RunOptions {
        out: out2.clone(),
        ..opts.clone()
    })
    .unwrap();
    let truth2 = summary2.truth.unwrap();
    assert!(truth2.from_cache);
    assert_eq!(truth2.ao, truth.ao);
}

#[test]
fn run_no_truth_skips_it_and_scene_needs_pick_the_methods() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let summary = run(&RunOptions {
        scene: Some(hall()),
        profile: ProfileChoice::Webgl1,
        size: Some(SIZE),
        out: out.clone(),
        frames: ONE_FRAME,
        quiet: true,
        truth: TruthOptions {
            no_truth: true,
            ..truth_args(RAYS, &dir.path().join("cache"))
        },
        ..RunOptions::default()
    })
    .unwrap();
    assert!(summary.truth.is_none());
    let methods: Vec<&str> = summary.profiles[0]
        .ao
        .iter()
        .map(|m| m.method.name())
        .collect();
    assert_eq!(methods, METHODS.to_vec(), "hall's [needs] ao");
    assert!(!dir.path().join("cache").exists());
    assert!(!out.join("truth").exists());
}

const CSV_COLUMNS: [&str; 14] = [
    "method",
    "profile",
    "tier",
    "ao_time_ms",
    "flip_vs_gl4",
    "flip_vs_truth",
    "psnr_vs_truth",
    "pareto",
    "flip_vs_truth_onscreen",
    "psnr_vs_truth_onscreen",
    "bias_vs_truth_onscreen",
    "mae_vs_truth_onscreen",
    "share_found_agree",
    "mae_vs_converged",
];

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect::<Vec<_>>())
        .collect();
    (header, rows)
}

#[test]
fn sweep_writes_one_row_per_configuration_and_profile() {
    let dir = tempfile::tempdir().unwrap();
    for (method, params_col, values) in [
        (AoMethod::Ssao, "ssao_samples", vec!["8", "16", "32", "64"]),
        (
            AoMethod::HbaoPlus,
            "hbao_directions",
            vec!["4", "8", "8", "16"],
        ),
    ] {
        let out = dir.path().join(format!("sweep-{method}"));
        let summary = sweep(&SweepArgs {
            scene: hall(),
            ao: method,
            tier: vec![Tier::desktop(), Tier::min()],
            size: Some(SIZE),
            out: out.clone(),
            frames: FrameArgs {
                frames: 1,
                warmup: 0,
            },
            truth: TruthArgs {
                truth_rays: RAYS,
                truth_error: portloss::truth::DEFAULT_TARGET_ERROR,
                no_truth: false,
                cache_dir: Some(dir.path().join("cache")),
            },
            quiet: true,
            ..SweepArgs::default()
        })
        .unwrap();
        // 4 configurations x (gl4 + webgl1 desktop + webgl1 min).
        assert_eq!(summary.rows.len(), 12, "{method}");

        let (header, rows) = read_csv(&out.join("sweep.csv"));
        for c in CSV_COLUMNS.iter().chain([&params_col]) {
            assert!(header.iter().any(|h| h == c), "{method}: no column {c}");
        }
        assert_eq!(rows.len(), 12);
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        for (i, group) in [("gl4", "-"), ("webgl1", "desktop"), ("webgl1", "min")]
            .iter()
            .enumerate()
        {
            let got: Vec<&str> = rows[i * 4..i * 4 + 4]
                .iter()
                .map(|r| {
                    assert_eq!(r[col("profile")], group.0);
                    assert_eq!(r[col("tier")], group.1);
                    r[col(params_col)].as_str()
                })
                .collect();
            assert_eq!(got, values, "{method} {group:?}");
            assert!(
                rows[i * 4..i * 4 + 4]
                    .iter()
                    .any(|r| r[col("pareto")] == "true"),
                "{method} {group:?}: an empty Pareto front"
            );
        }
        for r in &rows {
            let num = |c: &str| -> f64 {
                r[col(c)]
                    .parse()
                    .unwrap_or_else(|_| panic!("{method}: {c} = '{}'", r[col(c)]))
            };
            for c in [
                "ao_time_ms",
                "flip_vs_truth",
                "psnr_vs_truth",
                "flip_vs_truth_onscreen",
                "psnr_vs_truth_onscreen",
                "mae_vs_truth_onscreen",
                "share_found_agree",
                "mae_vs_converged",
            ] {
                assert!(num(c).is_finite() && num(c) >= 0.0, "{method}: {c}");
            }
            assert!(num("bias_vs_truth_onscreen").abs() <= num("mae_vs_truth_onscreen"));
            if r[col("profile")] == "webgl1" {
                assert!(num("flip_vs_gl4").is_finite());
            } else {
                assert_eq!(r[col("flip_vs_gl4")], "");
            }
        }

        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
        let jrows = json["rows"].as_array().unwrap();
        assert_eq!(jrows.len(), 12);
        for r in jrows {
            for c in CSV_COLUMNS {
                assert!(r.get(c).is_some(), "sweep.json row lacks {c}");
            }
            assert!(r["flip_vs_truth"].as_f64().unwrap().is_finite());
        }
        assert_eq!(json["truth"]["max_rays_per_pixel"], RAYS);
    }
}

#[test]
fn bench_ao_times_every_method_per_pass_with_the_ratios() {
    let report = bench_ao(&BenchAoArgs {
        size: SIZE,
        warmup: 0,
        frames: 1,
        rounds: 2,
        quiet: true,
        ..BenchAoArgs::default()
    })
    .unwrap();
    // gl4 + webgl1 desktop + webgl1 min, three methods each.
    assert_eq!(report.rows.len(), 9);
    for r in &report.rows {
        let passes: Vec<PassId> = r.passes.iter().map(|t| t.pass).collect();
        assert_eq!(
            passes,
            vec![
                PassId::LinearizeDepth,
                r.method.into(),
                PassId::Blur,
                PassId::Composite
            ]
        );
        assert!(r.ao_ms.is_finite() && r.ao_ms > 0.0);
        // One frame from each of the two rounds.
        assert!(r.passes.iter().all(|t| t.samples_ms.len() == 2));
    }
    // The port loss at the default parameters: webgl1 rows against gl4's AO, gl4 rows none.
    for r in &report.rows {
        match (r.profile, &r.vs_gl4) {
            (ProfileKind::Gl4, None) => {}
            (ProfileKind::Webgl1, Some(m)) => {
                assert!((0.0..=1.0).contains(&m.flip_mean), "{r:?}");
                assert_eq!((m.nonfinite_ref, m.nonfinite_test), (0, 0), "{r:?}");
                if r.tier.as_deref() == Some("desktop") {
                    assert!(
                        m.flip_mean < 0.1,
                        "{} desktop: FLIP {}",
                        r.method,
                        m.flip_mean
                    );
                }
            }
            _ => panic!("{} {:?}: vs_gl4 {:?}", r.method, r.profile, r.vs_gl4),
        }
        assert_eq!(r.tier.is_none(), r.profile == ProfileKind::Gl4);
    }
    let count = |name: &str| report.ratios.iter().filter(|q| q.ratio == name).count();
    assert_eq!(count("hbao+/hbao"), 3);
    assert_eq!(count("webgl1/gl4"), 6);
    assert!(report
        .ratios
        .iter()
        .all(|q| q.value.is_finite() && q.value > 0.0));
    assert!(format_bench_ao(&report).contains("hbao+/hbao"));
}

/// A tessellated scene's truth traces the CPU PN lattice, webgl1's mesh, so it starts from that
/// mesh's own G-buffer (drawn on gl4): from gl4's hardware tessellation (a slightly different
/// surface) half the
/// rays began below the traced surface and the smooth blob read as a moiré of black (measured
/// at 960×540: HBAO then "found" 17 % of the truth's occlusion, 95 % after).
#[test]
fn a_tessellated_scenes_truth_has_no_false_self_occlusion() {
    let dir = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        scene: Some(Scene::resolve("blob-ao").unwrap()),
        size: Some(SIZE),
        out: dir.path().join("out"),
        frames: ONE_FRAME,
        quiet: true,
        truth: truth_args(RAYS, &dir.path().join("cache")),
        ..RunOptions::default()
    };
    let summary = run(&opts).unwrap();
    let truth = summary.truth.as_ref().expect("the ground truth ran");
    let covered: Vec<f32> = truth
        .ao
        .iter()
        .copied()
        .filter(|a| a.is_finite() && *a > 0.0)
        .collect();
    let dark = covered.iter().filter(|&&a| a < 0.5).count();
    eprintln!(
        "blob-ao truth: mean AO {:.3}, {dark} of {} covered pixels below 0.5",
        truth.ao_mean,
        covered.len()
    );
    // The blob's deepest creases keep AO above 0.5 in the converged truth; the moiré put a
    // third of the pixels near 0.
    assert!(
        dark * 100 <= covered.len(),
        "{dark} of {} dark",
        covered.len()
    );
    assert!(truth.ao_mean > 0.85, "mean AO {}", truth.ao_mean);
}
