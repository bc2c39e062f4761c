//! Whether the browsers are installed, for the tests: the tests that start Chromium are compiled
//! as ignored, with the reason, under `cfg(portloss_no_chromium)`, and those that start Firefox
//! (under Xvfb) under `cfg(portloss_no_firefox)`, so a machine without them reports those tests
//! as ignored instead of passing them silently. `scripts/setup.sh` installs both (and `.ci/run`
//! runs that first).

/// The names portloss looks for (src/browser/chromium.rs and firefox.rs, DEFAULT_NAMES); Firefox
/// also needs Xvfb.
const CHROMIUM: [&str; 3] = ["chromium", "chromium-browser", "google-chrome"];
const FIREFOX: [&str; 2] = ["firefox-esr", "firefox"];
const XVFB: [&str; 1] = ["Xvfb"];

fn main() {
    println!("cargo::rustc-check-cfg=cfg(portloss_no_chromium)");
    println!("cargo::rustc-check-cfg=cfg(portloss_no_firefox)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=PATH");
    let path = std::env::var_os("PATH").unwrap_or_default();
    let dirs: Vec<_> = std::env::split_paths(&path).collect();
    let find = |names: &[&str]| {
        names
            .iter()
            .flat_map(|n| dirs.iter().map(move |d| d.join(n)))
            .find(|p| p.is_file())
    };
    let mut missing = false;
    for (cfg, what, needs) in [
        ("portloss_no_chromium", "Chromium", vec![find(&CHROMIUM)]),
        (
            "portloss_no_firefox",
            "Firefox or Xvfb",
            vec![find(&FIREFOX), find(&XVFB)],
        ),
    ] {
        if needs.iter().all(Option::is_some) {
            for p in needs.iter().flatten() {
                println!("cargo::rerun-if-changed={}", p.display());
            }
        } else {
            missing = true;
            println!("cargo::rustc-cfg={cfg}");
            println!(
                "cargo::warning={what} not found in PATH: the tests that need it are ignored \
                 (bash scripts/setup.sh installs it)"
            );
        }
    }
    // Look again when something is installed where apt puts the browsers (a missing file would
    // make every build look again).
    if missing && std::path::Path::new("/usr/bin").is_dir() {
        println!("cargo::rerun-if-changed=/usr/bin");
    }
}
