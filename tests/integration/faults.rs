//! Faults from outside: `portloss run` killed (SIGKILL) at points through its run leaves the
//! previous output folder as it was (or, killed after its commit, a complete new one), and a
//! later run clears what the killed one left beside it; a missing EGL driver, a shader the
//! tier rejects and a GL error in the middle of a run are each a clear message and a non-zero
//! exit, with the previous output untouched.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// A small, quick `portloss run` into `out` (no AO ground truth: its cache would be one more
/// folder beside the output), its progress lines on a piped stderr.
fn portloss_run(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_portloss"));
    c.args([
        "run",
        "--size",
        "160x90",
        "--frames",
        "3",
        "--warmup",
        "1",
        "--no-truth",
        "--out",
    ])
    .arg(out)
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    c
}

/// Start a run into `out`, read `lines` of its progress, wait `then` and SIGKILL it.
fn kill_after(out: &Path, lines: usize, then: Duration) {
    let mut child = portloss_run(out).spawn().unwrap();
    let progress = BufReader::new(child.stderr.take().unwrap());
    for line in progress.lines().take(lines) {
        line.unwrap();
    }
    std::thread::sleep(then);
    child.kill().ok();
    child.wait().unwrap();
}

/// Every file under `dir` with its bytes, by path relative to `dir`.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                let rel = path.strip_prefix(root).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&path).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// What lies beside the output folder in `parent`, but the folder itself.
fn beside(parent: &Path, out: &Path) -> Vec<String> {
    std::fs::read_dir(parent)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p != out)
        .map(|p| p.display().to_string())
        .collect()
}

#[test]
fn a_run_killed_at_any_point_leaves_the_previous_output_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let good = portloss_run(&out).output().unwrap();
    let progress = String::from_utf8_lossy(&good.stderr);
    assert!(good.status.success(), "{progress}");
    let mut previous = files(&out);
    assert!(previous.contains_key(Path::new("run.json")));
    // Kill points: after each progress line (start-up, each profile's frames), then after the
    // last one, `writing …`, at growing delays, through the writing and the commit.
    let lines = progress.lines().count();
    assert!(
        progress.lines().last().unwrap().contains("writing"),
        "{progress}"
    );
    let points: Vec<(usize, Duration)> = (0..lines)
        .map(|k| (k, Duration::ZERO))
        .chain([0, 1, 2, 3, 5, 8, 13, 21, 34, 55, 89].map(|ms| (lines, Duration::from_millis(ms))))
        .collect();
    let (mut intact, mut committed) = (0, 0);
    for &(line, then) in &points {
        kill_after(&out, line, then);
        let now = files(&out);
        if now == previous {
            intact += 1;
        } else {
            // It committed before the kill: a complete run, file for file.
            assert!(
                now.keys().eq(previous.keys()),
                "killed {then:?} after progress line {line}: the output is neither the \
                 previous one nor a complete new one: {:?}",
                now.keys().collect::<Vec<_>>()
            );
            committed += 1;
            previous = now;
        }
    }
    println!(
        "{} kills: {intact} left the previous output, {committed} a complete new one; left \
         beside it: {:?}",
        points.len(),
        beside(dir.path(), &out)
    );
    assert!(intact > 0, "no kill landed before a commit");
    // The next run clears what the killed ones left beside the output (their staging folders).
    let last = portloss_run(&out).output().unwrap();
    assert!(last.status.success());
    assert_eq!(beside(dir.path(), &out), Vec::<String>::new());
}

/// glvnd finds no EGL vendor library (what a machine without Mesa's EGL sees), or a vendor
/// file whose library is not an EGL driver (a broken install): each a clear message with the
/// install hint, a non-zero exit and the previous output untouched.
#[test]
fn no_egl_driver_is_a_clear_error_and_leaves_the_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("run.json"), "previous").unwrap();
    let missing = dir.path().join("no-such-vendor.json");
    let broken = dir.path().join("broken-vendor.json");
    std::fs::write(
        &broken,
        r#"{"file_format_version": "1.0.0", "ICD": {"library_path": "libm.so.6"}}"#,
    )
    .unwrap();
    for vendor in [&missing, &broken] {
        let result = portloss_run(&out)
            .env("__EGL_VENDOR_LIBRARY_FILENAMES", vendor)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        println!(
            "{}: exit {:?}: {stderr}",
            vendor.display(),
            result.status.code()
        );
        assert!(!result.status.success(), "{stderr}");
        assert!(stderr.contains("EGL"), "{stderr}");
        assert!(stderr.contains("apt-get install"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert_eq!(
            std::fs::read_to_string(out.join("run.json")).unwrap(),
            "previous"
        );
        assert_eq!(beside(dir.path(), &out), vec![broken.display().to_string()]);
    }
}

/// A tier whose limits the pipeline's shaders break (here MAX_VARYING_VECTORS 1, allowed only
/// below the spec's minimums) stops the run before anything is written: the refusal names the
/// shaders, the rule and the tier, the exit is non-zero and the previous output stays.
#[test]
fn a_shader_the_tier_rejects_stops_the_run_and_leaves_the_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let min = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tiers/min.toml"))
        .unwrap();
    let tiny = min
        .replace(
            "name = \"min\"",
            "name = \"tiny\"\nbelow_spec_minimums = true",
        )
        .replace("max_varying_vectors = 8", "max_varying_vectors = 1");
    assert_ne!(tiny, min);
    let tier = dir.path().join("tiny.toml");
    std::fs::write(&tier, tiny).unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("run.json"), "previous").unwrap();
    let result = portloss_run(&out)
        .arg("--tier")
        .arg(&tier)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!result.status.success(), "{stderr}");
    for part in [
        "geometry.vert",
        "varying-packing",
        "MAX_VARYING_VECTORS = 1",
        "tier tiny",
    ] {
        assert!(stderr.contains(part), "{part}: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(out.join("run.json")).unwrap(),
        "previous"
    );
    assert_eq!(beside(dir.path(), &out), vec![tier.display().to_string()]);
}

/// A GL error in the middle of a run (the driver refusing a call, injected after the HBAO pass
/// by `PORTLOSS_FAULT=gl-error:hbao`, under each profile) stops the run with a message naming
/// the profile, the error and the pass: a non-zero exit and the previous output untouched,
/// instead of an image that is silently wrong.
#[test]
fn a_gl_error_in_the_middle_of_a_run_stops_it_and_leaves_the_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("run.json"), "previous").unwrap();
    for profile in ["gl4", "webgl1"] {
        let result = portloss_run(&out)
            .args(["--scene", "blob-ao", "--profile", profile])
            .env("PORTLOSS_FAULT", "gl-error:hbao")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        println!("{profile}: exit {:?}: {stderr}", result.status.code());
        assert!(!result.status.success(), "{profile}: {stderr}");
        for part in [profile, "GL_INVALID_ENUM (0x0500)", "during the hbao pass"] {
            assert!(stderr.contains(part), "{profile}: {part}: {stderr}");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert_eq!(
            std::fs::read_to_string(out.join("run.json")).unwrap(),
            "previous"
        );
        assert_eq!(beside(dir.path(), &out), Vec::<String>::new());
    }
    // Without the fault the same run succeeds: the error came from the injection alone.
    let clean = portloss_run(&out)
        .args(["--scene", "blob-ao"])
        .output()
        .unwrap();
    assert!(
        clean.status.success(),
        "{}",
        String::from_utf8_lossy(&clean.stderr)
    );
}
