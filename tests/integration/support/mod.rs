//! What several areas' tests share: AO set-up on a rig, ground-truth requests, and image
//! tolerances that print every statistic and write PNGs when they fail, and the driver a
//! driver-bound record was taken on.
#![allow(dead_code)]

pub mod ao;
pub mod browser_page;
pub mod driver;
pub mod tolerance;
pub mod truth;

use portloss::cli::run::{run, RunOptions, RunSummary};
use portloss::scene::{Scene, Size};

/// `portloss run --profile all` on built-in `scene` at `size` with `extra` flags, no truth, one
/// frame, into `out`.
pub fn run_all(
    scene: &str,
    (w, h): (u32, u32),
    extra: &[&str],
    out: &std::path::Path,
) -> RunSummary {
    let mut argv = vec![
        "--profile",
        "all",
        "--no-truth",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--quiet",
    ];
    argv.extend_from_slice(extra);
    let mut args: RunOptions = portloss::cli::run::RunArgs::parse_flags(&argv)
        .unwrap()
        .options();
    args.scene = Scene::builtin(scene);
    args.size = Some(Size::new(w, h).unwrap());
    args.out = out.to_path_buf();
    run(&args).unwrap()
}

/// Every entry file of `profile` as portloss gives it to the driver (includes expanded, no
/// defines), by file name: what the browser tests hand a page.
pub fn entry_sources(
    profile: portloss::profile::ProfileKind,
) -> serde_json::Map<String, serde_json::Value> {
    use portloss::render::shaders;
    shaders::entries(profile)
        .map(|(file, _)| {
            let source = shaders::load(profile, file, &[]).unwrap();
            (file.to_string(), source.text.into())
        })
        .collect()
}

/// `portloss tess --profile PROFILE` on the blob at level 2, 160x90, one frame: its JSON rows
/// (the command must succeed).
pub fn tess_blob_rows(profile: &str) -> serde_json::Value {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args([
            "tess",
            "--profile",
            profile,
            "--scene",
            "blob",
            "--level",
            "2",
        ])
        .args(["--size", "160x90", "--frames", "1", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}
