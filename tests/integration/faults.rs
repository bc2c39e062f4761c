//! Faults from outside: `portloss run` killed (SIGKILL) at points through its run leaves the
//! previous output folder as it was (or, killed after its commit, a complete new one), and a
//! later run clears what the killed one left beside it; a missing EGL driver is a clear
//! message and a non-zero exit, with the previous output untouched.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// A small, quick `portloss run` into `out`.
fn portloss_run(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_portloss"));
    c.args([
        "run", "--size", "160x90", "--frames", "3", "--warmup", "1", "--quiet", "--out",
    ])
    .arg(out)
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    c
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
    let start = Instant::now();
    let good = portloss_run(&out).output().unwrap();
    let run_time = start.elapsed();
    assert!(
        good.status.success(),
        "{}",
        String::from_utf8_lossy(&good.stderr)
    );
    let mut previous = files(&out);
    assert!(previous.contains_key(Path::new("run.json")));
    // Kill points spread over the whole run (start-up, rendering, comparison), denser towards
    // its end, where it writes and commits.
    let fractions = (1..=8)
        .map(|k| k as f64 / 10.0)
        .chain((0..24).map(|k| 0.8 + k as f64 / 100.0));
    let (mut intact, mut committed) = (0, 0);
    for fraction in fractions {
        let mut child = portloss_run(&out).spawn().unwrap();
        std::thread::sleep(run_time.mul_f64(fraction));
        let finished = child.try_wait().unwrap().is_some();
        child.kill().ok();
        child.wait().unwrap();
        let now = files(&out);
        if now == previous {
            intact += 1;
        } else {
            // It committed before the kill: a complete run, file for file.
            assert!(
                now.keys().eq(previous.keys()),
                "killed at {fraction} of {run_time:?} (finished: {finished}): the output is \
                 neither the previous one nor a complete new one: {:?}",
                now.keys().collect::<Vec<_>>()
            );
            committed += 1;
            previous = now;
        }
    }
    println!(
        "{} kills over a {run_time:?} run: {intact} left the previous output, {committed} a \
         complete new one; left beside it: {:?}",
        intact + committed,
        beside(dir.path(), &out)
    );
    // The next run clears what the killed ones left beside the output (their staging folders).
    let last = portloss_run(&out).output().unwrap();
    assert!(last.status.success());
    assert_eq!(beside(dir.path(), &out), Vec::<String>::new());
}

#[test]
fn no_egl_driver_is_a_clear_error_and_leaves_the_output_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("run.json"), "previous").unwrap();
    // glvnd finds no EGL vendor library: what a machine without Mesa's EGL sees.
    let missing = dir.path().join("no-such-vendor.json");
    let result = portloss_run(&out)
        .env("__EGL_VENDOR_LIBRARY_FILENAMES", &missing)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    println!("exit {:?}: {stderr}", result.status.code());
    assert!(!result.status.success(), "{stderr}");
    assert!(stderr.contains("EGL"), "{stderr}");
    assert!(stderr.contains("apt-get install"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(out.join("run.json")).unwrap(),
        "previous"
    );
    assert_eq!(beside(dir.path(), &out), Vec::<String>::new());
}
