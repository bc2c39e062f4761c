//! Fuzzing (proptest over random and mutated bytes) of the loaders a user's file goes through:
//! the OBJ loader, the scene TOML, a tier file, a capability JSON for `tier import`, and
//! `check` on a GLSL ES source. The inputs are the shipped files (`assets/`, `tiers/`,
//! `tests/data/caps/`, `glsl_es2/`) mutated byte-wise, and plain random bytes.
//!
//! Each input must give an answer, never a panic, and every refusal must name the file it was
//! read from; an accepted input must be one the next step accepts (a scene re-read from its own
//! TOML, an imported tier read back as a tier file, a mesh that passes `Mesh::validate`).
//!
//! The normal test run tries [`SHORT_CASES`] inputs per loader. A long run sets
//! `PORTLOSS_FUZZ_CASES` (`PORTLOSS_FUZZ_CASES=20000 cargo test --test integration fuzz::`).
//! An input that breaks a property is written under the test's temporary folder (the failure
//! names it); kept in `tests/data/fuzz-regressions/LOADER/` (as `HASH-SEEDNAME`),
//! [`kept_failures_pass`] replays it on every run.

use portloss::profile::import::tier_from_caps;
use portloss::profile::Tier;
use portloss::scene::obj::load_obj_bytes;
use portloss::scene::Scene;
use portloss::webgl1::check::{check_file, FileOutcome};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestRunner};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// Inputs per loader in the normal test run.
const SHORT_CASES: u32 = 64;

/// A loader under test: its seeds and what it must do with an input. An input is written under
/// its seed's file name, whose extension picks the path the loader takes.
#[derive(Clone, Copy)]
struct Loader {
    name: &'static str,
    /// Shipped inputs it is given mutated, relative to the repository root.
    seeds: &'static [&'static str],
    /// Whether the input written at `path` was accepted, or `Err(why)` when a property is
    /// broken.
    probe: fn(&Path) -> Result<bool, String>,
}

const LOADERS: [Loader; 5] = [
    Loader {
        name: "obj",
        seeds: &["assets/suzanne.obj"],
        probe: probe_obj,
    },
    Loader {
        name: "scene",
        seeds: &[
            "assets/suzanne.toml",
            "assets/suzanne-tess.toml",
            "assets/sibenik.toml",
        ],
        probe: probe_scene,
    },
    Loader {
        name: "tier",
        seeds: &[
            "tiers/min.toml",
            "tiers/desktop.toml",
            "tiers/mobile.toml",
            "tiers/chromium-swiftshader.toml",
        ],
        probe: probe_tier,
    },
    Loader {
        name: "caps",
        seeds: &["tests/data/caps/chromium-swiftshader.json"],
        probe: probe_caps,
    },
    Loader {
        name: "check",
        seeds: &[
            "glsl_es2/geometry.vert",
            "glsl_es2/pn_lattice.vert",
            "glsl_es2/fullscreen.vert",
            "glsl_es2/hbao.frag",
            "glsl_es2/ssao.frag",
            "glsl_es2/shade.frag",
            "glsl_es2/pn_capture.frag",
        ],
        probe: probe_check,
    },
];

/// A refusal (`Ok(false)`) when `message` names `file`.
fn refusal_names(file: &Path, message: &str) -> Result<bool, String> {
    let shown = file.display().to_string();
    if message.contains(&shown) {
        Ok(false)
    } else {
        Err(format!("the refusal does not name {shown}: {message}"))
    }
}

/// The OBJ loader (the scene's mesh, or `--scene FILE.obj`).
fn probe_obj(path: &Path) -> Result<bool, String> {
    let label = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    match load_obj_bytes(&bytes, &label, path.parent()) {
        Ok(loaded) => {
            if let Some(w) = loaded.warnings.iter().find(|w| !w.starts_with(&label)) {
                return Err(format!("a warning does not start with {label}: {w}"));
            }
            loaded
                .mesh
                .validate(&label)
                .map(|_| true)
                .map_err(|e| format!("the loader returned a mesh that fails validation: {e}"))
        }
        Err(e) => refusal_names(path, &e.to_string()),
    }
}

/// A scene TOML (`--scene FILE.toml`); its `obj` is resolved beside it, where the seed's mesh
/// lies.
fn probe_scene(path: &Path) -> Result<bool, String> {
    match Scene::from_toml_file(path) {
        Ok(scene) => {
            let again = scene.to_toml_string();
            Scene::from_toml_str(&again, "re-read", Path::new(""), "re-read")
                .map(|_| true)
                .map_err(|e| format!("the scene's own TOML does not read back: {e}\n{again}"))
        }
        Err(e) => refusal_names(path, &e.to_string()),
    }
}

/// A tier file (`--tier FILE`).
fn probe_tier(path: &Path) -> Result<bool, String> {
    match Tier::resolve(path.to_str().expect("the fuzz folder's path is UTF-8")) {
        Ok(tier) => tier
            .check()
            .map(|_| true)
            .map_err(|e| format!("a tier file was accepted that fails Tier::check: {e}")),
        Err(e) => refusal_names(path, &format!("{e:#}")),
    }
}

/// A capability JSON through `tier import`: the tier it gives must read back as a tier file.
fn probe_caps(path: &Path) -> Result<bool, String> {
    let origin = path.display().to_string();
    // Not UTF-8: `tier import` stops at reading the file, naming it; nothing further to probe.
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(false);
    };
    match tier_from_caps(&text, &origin, "fuzz") {
        Ok(imported) => {
            let toml = imported
                .to_toml(&origin)
                .map_err(|e| format!("an imported tier does not write as TOML: {e:#}"))?;
            Tier::parse(&toml, "imported")
                .map(|_| true)
                .map_err(|e| format!("an imported tier does not read back: {e:#}\n{toml}"))
        }
        Err(e) => refusal_names(path, &format!("{e:#}")),
    }
}

/// `portloss check FILE` under the `min` tier: a rejection names the file (or the embedded
/// library file it included) and a line of it.
fn probe_check(path: &Path) -> Result<bool, String> {
    match check_file(path, None, &Tier::min(), &[]) {
        FileOutcome::Ok(_) => Ok(true),
        FileOutcome::Unusable(_) => Ok(false),
        FileOutcome::Rejected(e) => {
            let own = e.file == path.display().to_string();
            let library = portloss::render::shaders::library_files().any(|(_, l, _)| l == e.file);
            if own || library {
                Ok(false)
            } else {
                Err(format!("the rejection names no file of the input: {e}"))
            }
        }
    }
}

/// Bytes a mutation inserts: tokens that matter to one of the formats, or random bytes.
const TOKENS: &[&str] = &[
    "\n",
    "\r\n",
    "\0",
    " ",
    "-",
    "-1",
    "0",
    "1e39",
    "-1e39",
    "nan",
    "inf",
    "4294967296",
    "99999999999999999999",
    "0.0",
    "/",
    "//",
    "#",
    "\"",
    "'",
    "[",
    "]",
    "[[",
    "=",
    "{",
    "}",
    ",",
    ":",
    "\\",
    "\u{feff}",
    "é",
    "f ",
    "v ",
    "vn ",
    "vt ",
    "f 1 2 3\n",
    "f -1 -2 -3\n",
    "f 0 0 0\n",
    "f 1/1/1 2//2 3\n",
    "mtllib ",
    "usemtl ",
    "o ",
    "s 1\n",
    "#include \"",
    "#define ",
    "#extension GL_OES_standard_derivatives : enable\n",
    "#if ",
    "#endif\n",
    "precision highp float;",
    "uniform ",
    "varying ",
    "attribute ",
    "for(;;){}",
    "true",
    "false",
    "null",
    "\"\"\"",
    "[needs]\n",
    "[mesh]\n",
    "obj = ",
    "size = ",
    "ao = ",
    "tess = ",
    "extensions = ",
    "max_texture_size = ",
    "\"version\": ",
    "\"limits\": {",
];

#[derive(Debug, Clone)]
enum Mutation {
    Overwrite(Index, u8),
    Insert(Index, Vec<u8>),
    Delete(Index, usize),
    Duplicate(Index, usize),
    Truncate(Index),
}

/// Mostly the bytes numbers and lists are made of (so that an edited file still often parses and
/// reaches the checks after the parser), sometimes any byte.
fn byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        3 => prop::sample::select(b"0123456789.-+eE ,/\n".to_vec()),
        1 => any::<u8>(),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let inserted = prop_oneof![
        3 => prop::sample::select(TOKENS).prop_map(|t| t.as_bytes().to_vec()),
        1 => prop::collection::vec(any::<u8>(), 1..8),
    ];
    prop_oneof![
        3 => (any::<Index>(), byte()).prop_map(|(i, b)| Mutation::Overwrite(i, b)),
        4 => (any::<Index>(), inserted).prop_map(|(i, b)| Mutation::Insert(i, b)),
        2 => (any::<Index>(), 1usize..64).prop_map(|(i, n)| Mutation::Delete(i, n)),
        1 => (any::<Index>(), 1usize..64).prop_map(|(i, n)| Mutation::Duplicate(i, n)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    // `Index::index` needs a non-empty range: an empty input only grows.
    let at = |i: &Index, len: usize| if len == 0 { 0 } else { i.index(len + 1) };
    match m {
        Mutation::Overwrite(i, b) if !bytes.is_empty() => {
            let k = i.index(bytes.len());
            bytes[k] = *b;
        }
        Mutation::Overwrite(..) => {}
        Mutation::Insert(i, b) => {
            let k = at(i, bytes.len());
            bytes.splice(k..k, b.iter().copied());
        }
        Mutation::Delete(i, n) => {
            let k = at(i, bytes.len());
            let end = (k + n).min(bytes.len());
            bytes.drain(k..end);
        }
        Mutation::Duplicate(i, n) => {
            let k = at(i, bytes.len());
            let end = (k + n).min(bytes.len());
            let copy = bytes[k..end].to_vec();
            bytes.splice(k..k, copy);
        }
        Mutation::Truncate(i) => {
            let k = at(i, bytes.len());
            bytes.truncate(k);
        }
    }
}

/// One input: a seed and the mutations made to it, or random bytes given a seed's name.
#[derive(Debug, Clone)]
enum Input {
    Mutated { seed: usize, edits: Vec<Mutation> },
    Random { seed: usize, bytes: Vec<u8> },
}

/// The file name of a seed's path.
fn file_name(seed: &str) -> &str {
    seed.rsplit('/').next().unwrap_or(seed)
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The folder inputs are written to: the seeds' neighbours (the mesh a scene TOML names) are
/// copied there, so that a mutated scene finds its OBJ as the shipped one does.
fn work_folder(loader: &Loader) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    if loader.name == "scene" {
        std::fs::copy(repo("assets/suzanne.obj"), dir.path().join("suzanne.obj")).unwrap();
    }
    dir
}

/// Writes `bytes` as `name` in `dir` and probes it; a panic is a broken property too.
fn probe_bytes(loader: &Loader, dir: &Path, name: &str, bytes: &[u8]) -> Result<bool, String> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    match catch_unwind(AssertUnwindSafe(|| (loader.probe)(&path))) {
        Ok(r) => r,
        Err(panic) => {
            let why = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panicked: {why}"))
        }
    }
}

/// A failing input kept where the failure message says, for `tests/data/fuzz-regressions/`.
fn keep_failure(loader: &Loader, name: &str, bytes: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("fuzz-failures")
        .join(loader.name);
    std::fs::create_dir_all(&dir).unwrap();
    let hash = bytes.iter().fold(0xcbf29ce484222325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    });
    let path = dir.join(format!("{hash:016x}-{name}"));
    std::fs::write(&path, bytes).unwrap();
    path
}

fn cases() -> u32 {
    match std::env::var("PORTLOSS_FUZZ_CASES") {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("PORTLOSS_FUZZ_CASES={v}: not a whole number of cases")),
        Err(_) => SHORT_CASES,
    }
}

fn fuzz(loader: &Loader) {
    let seeds: Vec<Vec<u8>> = loader
        .seeds
        .iter()
        .map(|s| std::fs::read(repo(s)).unwrap())
        .collect();
    let dir = work_folder(loader);
    let n = seeds.len();
    let input = prop_oneof![
        4 => (0..n, prop::collection::vec(mutation(), 1..4))
            .prop_map(|(seed, edits)| Input::Mutated { seed, edits }),
        1 => (0..n, prop::collection::vec(any::<u8>(), 0..512))
            .prop_map(|(seed, bytes)| Input::Random { seed, bytes }),
    ];
    let cases = cases();
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let (tried, accepted) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
    let start = std::time::Instant::now();
    let result = runner.run(&input, |input| {
        let (seed, bytes) = match input {
            Input::Mutated { seed, edits } => {
                let mut bytes = seeds[seed].clone();
                edits.iter().for_each(|m| apply(&mut bytes, m));
                (seed, bytes)
            }
            Input::Random { seed, bytes } => (seed, bytes),
        };
        let name = file_name(loader.seeds[seed]);
        tried.set(tried.get() + 1);
        match probe_bytes(loader, dir.path(), name, &bytes) {
            Ok(ok) => {
                accepted.set(accepted.get() + ok as u32);
                Ok(())
            }
            Err(why) => {
                let kept = keep_failure(loader, name, &bytes);
                Err(TestCaseError::fail(format!(
                    "{why} (input kept as {})",
                    kept.display()
                )))
            }
        }
    });
    println!(
        "fuzz {}: {} inputs tried, shrinking included ({} accepted) in {:.1} s",
        loader.name,
        tried.get(),
        accepted.get(),
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("fuzz {}: {e}", loader.name);
    }
}

fn loader(name: &str) -> &'static Loader {
    LOADERS.iter().find(|l| l.name == name).unwrap()
}

#[test]
fn obj_loader_answers_every_input_naming_the_file() {
    fuzz(loader("obj"));
}

#[test]
fn scene_toml_answers_every_input_naming_the_file() {
    fuzz(loader("scene"));
}

#[test]
fn tier_file_answers_every_input_naming_the_file() {
    fuzz(loader("tier"));
}

#[test]
fn tier_import_answers_every_input_naming_the_file() {
    fuzz(loader("caps"));
}

#[test]
fn check_answers_every_input_naming_the_file() {
    fuzz(loader("check"));
}

/// Every input fuzzing once caught, replayed through its loader under its seed's file name.
#[test]
fn kept_failures_pass() {
    let mut replayed = 0;
    for loader in &LOADERS {
        let kept = repo("tests/data/fuzz-regressions").join(loader.name);
        let Ok(entries) = std::fs::read_dir(&kept) else {
            continue;
        };
        let dir = work_folder(loader);
        for entry in entries {
            let path = entry.unwrap().path();
            let file = path.file_name().unwrap().to_string_lossy().into_owned();
            let (_hash, name) = file
                .split_once('-')
                .unwrap_or_else(|| panic!("{}: not named HASH-SEEDNAME", path.display()));
            let bytes = std::fs::read(&path).unwrap();
            if let Err(why) = probe_bytes(loader, dir.path(), name, &bytes) {
                panic!("{}: {why}", path.display());
            }
            replayed += 1;
        }
    }
    assert!(
        replayed > 0,
        "no kept input under tests/data/fuzz-regressions"
    );
}
