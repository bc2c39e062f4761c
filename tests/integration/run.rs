//! `portloss run` end to end on llvmpipe: both profiles render the blob (tessellation, no AO),
//! the images agree within the stated tolerance, and the outputs are complete and replaced
//! atomically.

use crate::support::tolerance::ImageTolerance;
use portloss::cli::run::{run, RunOptions, RunSummary};
use portloss::measure::image_diff::Image;
use portloss::profile::Tier;
use portloss::rig::frames::FrameOptions;
use portloss::scene::{Scene, Size};
use portloss::webgl1::gate::GateError;
use std::path::Path;

fn options(out: &Path, tier: &str) -> RunOptions {
    RunOptions {
        scene: Scene::builtin("blob"),
        tier: Tier::resolve(tier).unwrap(),
        size: Some(Size::new(320, 180).unwrap()),
        out: out.to_path_buf(),
        frames: FrameOptions {
            frames: 2,
            warmup: 1,
        },
        quiet: true,
        ..RunOptions::default()
    }
}

/// Tolerances at tessellation level 0 (both profiles draw the original triangles: gl4 through
/// the TES at hardware level 1, which reproduces the corners exactly): the desktop tier renders
/// the same float G-buffer as gl4 and the gate computes its floats at fp32, so at most shader
/// rounding could differ (measured at 320x180 on Mesa 22.3 llvmpipe: identical); the min tier
/// stores normals in RGBA8 (measured at 320x180: max 1/255, RMSE 0.0008, 10 % of pixels).
const DESKTOP: ImageTolerance = ImageTolerance {
    max_abs: Some(2.0 / 255.0),
    rmse: Some(0.001),
    flip_mean: None,
    flip_p99: None,
    min_psnr_db: None,
    nonfinite: 0,
};
const MIN: ImageTolerance = ImageTolerance {
    max_abs: Some(4.0 / 255.0),
    rmse: Some(0.002),
    ..DESKTOP
};

/// The final images of a run's two profiles (gl4 first).
fn final_images(summary: &RunSummary) -> (&Image, &Image) {
    match &summary.profiles[..] {
        [gl4, webgl1] => (&gl4.final_image, &webgl1.final_image),
        other => panic!("expected gl4 and webgl1, got {} profiles", other.len()),
    }
}

#[test]
fn untessellated_blob_agrees_between_profiles_within_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    for (tier, tolerance) in [("desktop", DESKTOP), ("min", MIN)] {
        let out = dir.path().join(tier);
        let mut opts = options(&out, tier);
        opts.tess = Some(0);
        let summary = run(&opts).unwrap();
        let (gl4, webgl1) = final_images(&summary);
        tolerance.check(&format!("run/untessellated/{tier}"), gl4, webgl1);
        // The scene is actually drawn: a good share of pixels is not background.
        let covered = gl4.rgba.chunks_exact(4).filter(|p| p[0] > 0.2).count();
        assert!(
            covered > gl4.pixel_count() / 10,
            "{tier}: only {covered} pixels show the mesh"
        );
    }
}

/// At the default level 3 the profiles render different tessellations of one surface (lattice
/// 64 triangles a patch against the hardware's nearest count, 73 at level 7): silhouettes move by
/// a pixel here and there, interiors agree. Measured at 320x180 on Mesa 22.3 llvmpipe: RMSE
/// 0.0032, PSNR 49.9 dB, 4.0 % of pixels differ at all (max abs 0.59, at silhouettes).
/// Tolerance: RMSE <= 0.004, PSNR >= 45 dB.
#[test]
fn tessellated_blob_agrees_within_the_tessellation_difference() {
    let dir = tempfile::tempdir().unwrap();
    let summary = run(&options(&dir.path().join("out"), "desktop")).unwrap();
    let (gl4, webgl1) = final_images(&summary);
    let tolerance = ImageTolerance {
        rmse: Some(0.004),
        min_psnr_db: Some(45.0),
        ..Default::default()
    };
    tolerance.check("run/tessellated", gl4, webgl1);
}

#[test]
fn run_record_names_passes_fallbacks_times_and_differences() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run(&options(&out, "min")).unwrap();
    for f in [
        "gl4/final.png",
        "webgl1/final.png",
        "gl4/normals.png",
        "webgl1/depth.png",
        "side-by-side.png",
        "diff/final-heat.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let profiles = record["profiles"].as_array().unwrap();
    assert_eq!(profiles.len(), 2);
    assert!(profiles[0]["context"].as_str().unwrap().contains("4.5"));
    assert!(profiles[1]["context"]
        .as_str()
        .unwrap()
        .contains("OpenGL ES"));
    assert_eq!(profiles[1]["tier"]["name"], "min");
    let pass = |p: usize, name: &str| {
        profiles[p]["passes_run"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["pass"] == name)
            .cloned()
            .unwrap()
    };
    // Each fallback as its kind, its cause and the sentence.
    let kinds = |record: &serde_json::Value| -> Vec<String> {
        record["fallbacks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["kind"].as_str().unwrap().to_string())
            .collect()
    };
    let geometry = pass(1, "geometry");
    assert_eq!(
        kinds(&geometry),
        ["float-targets-to-rgba8-packing", "geometry-drawn-twice"],
        "min has no float targets: {geometry}"
    );
    let packed = &geometry["fallbacks"][0];
    assert_eq!(packed["cause"]["by"], "tier");
    assert_eq!(packed["cause"]["lacks"], "float-colour-targets");
    assert!(packed["detail"].as_str().unwrap().contains("RGBA8"));
    assert!(kinds(&pass(0, "geometry")).is_empty());
    // The tessellate pass: hardware on gl4, paired by triangle count; the CPU lattice on webgl1.
    let hw = pass(0, "tessellate");
    assert_eq!(hw["params"]["paired_with_webgl1_lattice_level"], 3);
    assert!(hw["params"]["pairing"]
        .as_str()
        .unwrap()
        .contains("nearest triangle count"));
    let cpu = pass(1, "tessellate");
    assert_eq!(kinds(&cpu), ["tessellation-on-cpu"]);
    assert_eq!(cpu["fallbacks"][0]["cause"]["rule"], "no-tessellation");
    assert!(cpu["fallbacks"][0]["detail"]
        .as_str()
        .unwrap()
        .contains("CPU"));
    assert_eq!(cpu["params"]["triangles_per_patch"], 64);
    let outside: Vec<&str> = profiles[1]["outside_frame"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["pass"].as_str().unwrap())
        .collect();
    assert!(
        outside.iter().any(|p| p.starts_with("tessellate (cpu")),
        "{outside:?}"
    );
    for p in profiles {
        for t in p["times"].as_array().unwrap() {
            assert!(t["median_ms"].as_f64().unwrap() > 0.0);
            assert_eq!(t["samples_ms"].as_array().unwrap().len(), 2);
        }
    }
    assert!(record["timing"]["clock"]
        .as_str()
        .unwrap()
        .contains("glFinish"));
    let left_out: Vec<&str> = record["pass_plan"]["left_out"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["pass"].as_str().unwrap())
        .collect();
    assert!(left_out.contains(&"ssao") && left_out.contains(&"blur"));
    let diff = &record["difference"]["final"];
    for key in ["rmse", "psnr_db", "max_abs", "nonfinite_a", "nonfinite_b"] {
        assert!(diff.get(key).is_some(), "difference.final.{key} missing");
    }
    assert_eq!(record["scene"]["normals"], "rebuilt_area_weighted");
}

#[test]
fn a_failed_run_leaves_the_previous_output_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run(&options(&out, "desktop")).unwrap();
    let before = std::fs::read(out.join("run.json")).unwrap();
    // Wider than the min tier's MAX_TEXTURE_SIZE: the webgl1 profile must refuse it.
    let mut too_big = options(&out, "min");
    too_big.size = Some(Size::new(4097, 8).unwrap());
    let err = match run(&too_big) {
        Ok(_) => panic!("a target over the tier limit must be refused"),
        Err(e) => e,
    };
    let rule = err
        .chain()
        .find_map(|c| c.downcast_ref::<GateError>())
        .map(|g| g.rule.id);
    assert_eq!(rule, Some("max-texture-size"), "{err:#}");
    let err = format!("{err:#}");
    assert!(
        err.contains("MAX_TEXTURE_SIZE 4096") && err.contains("min"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("run.json")).unwrap(), before);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "staging folder left behind"
    );
}

/// The default run (no scene named) traces the AO ground truth of showcase (cheap at its
/// size) and caches it; the next default run reads it back, the same bits, and every AO image
/// of both profiles is measured against it (at 160x90 here, to stay short).
#[test]
fn the_default_run_traces_the_truth_and_the_next_reads_it_from_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    let args = |out: &str| {
        let mut args = RunOptions {
            scene: None,
            size: Some(Size::new(160, 90).unwrap()),
            out: dir.path().join(out),
            frames: FrameOptions {
                frames: 1,
                warmup: 0,
            },
            quiet: true,
            ..RunOptions::default()
        };
        args.truth.cache_dir = Some(dir.path().join("cache"));
        args
    };
    let traced = run(&args("default")).unwrap();
    let traced_truth = traced.truth.expect("the default run traces the truth");
    assert!(!traced_truth.from_cache);

    let cached = run(&args("default-again")).unwrap();
    let truth = cached
        .truth
        .as_ref()
        .expect("the default run reads the cache");
    assert!(truth.from_cache);
    assert_eq!(truth.ao, traced_truth.ao);
    // Every AO image of both profiles is measured against it.
    assert_eq!(cached.ao.iter().flatten().count(), 6);
    assert!(cached.ao.iter().flatten().all(|c| c.occlusion.is_some()));
}
