//! `portloss stiff`: the built-in catalogue passes under both profiles and every tier; a case
//! whose expectation the code does not meet makes the command exit 1; a broken catalogue is
//! refused naming the file, the case and the field.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn stiff(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_portloss"))
        .arg("stiff")
        .args(args)
        .output()
        .unwrap()
}

fn rows_of(out: &Output) -> Vec<Value> {
    let stdout = String::from_utf8_lossy(&out.stdout);
    let rows: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    rows.as_array().unwrap().clone()
}

fn write_catalogue(dir: &Path, text: &str) -> String {
    let path = dir.join("catalogue.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn the_built_in_catalogue_passes_under_every_profile_and_tier() {
    let out = stiff(&["--json", "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let rows = rows_of(&out);
    let failed: Vec<&Value> = rows.iter().filter(|r| r["pass"] != true).collect();
    assert!(failed.is_empty(), "failing rows: {failed:#?}\n{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let profiles_and_tiers: std::collections::BTreeSet<String> = rows
        .iter()
        .map(|r| format!("{} {}", r["profile"], r["tier"]))
        .collect();
    assert_eq!(
        profiles_and_tiers.len(),
        6,
        "gl4, webgl1 at min, desktop, mobile, webgl2 at desktop, webgpu at default: \
         {profiles_and_tiers:?}"
    );
    let case = |name: &str| -> Vec<&Value> { rows.iter().filter(|r| r["case"] == name).collect() };
    // Each kind of expectation is exercised, and observed as such.
    let finite = case("offset-1e6");
    assert_eq!(finite.len(), 6);
    assert!(finite
        .iter()
        .all(|r| r["nonfinite"] == 0 && r["error"].is_null()));
    let mut error = case("size-over-max-texture");
    error.extend(case("size-over-max-texture-webgpu"));
    assert_eq!(error.len(), 6, "every profile at each tier");
    for r in error {
        let message = r["error"].as_str().unwrap();
        let named = match r["profile"].as_str().unwrap() {
            "gl4" | "webgl2" => "is outside 1..=GL_MAX_TEXTURE_SIZE",
            "webgl1" => "is larger than MAX_TEXTURE_SIZE",
            _ => "is outside 1..=maxTextureDimension2D",
        };
        assert!(message.contains(named), "{r}");
    }
    // The web profiles' lattices refuse a level past 8 alike, naming it.
    let lattice = case("tess-level-64-lattice");
    assert_eq!(lattice.len(), 5, "webgl1 at each tier, webgl2, webgpu");
    for r in lattice {
        let message = r["error"].as_str().unwrap();
        assert!(message.contains("lattice tessellation level 64"), "{r}");
    }
    for r in case("pn-offset-1e6-vs-f64") {
        let e = r["metric"].as_f64().unwrap();
        assert!(e > 0.0 && e <= 2e-2, "{r}");
    }
    // The 2-million-triangle lattice on `min` is drawn in 16-bit split draws.
    let big = case("two-million-triangles-min");
    assert_eq!(big.len(), 1);
    assert!(
        big[0]["observed"]
            .as_str()
            .unwrap()
            .contains("draws of 16-bit indices"),
        "{}",
        big[0]
    );
}

#[test]
fn a_case_that_breaks_its_expectation_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_catalogue(
        dir.path(),
        r#"
[defaults]
size = [16, 16]
profiles = ["gl4"]
tiers = ["min"]

[[case]]
name = "renders-but-expects-an-error"
scene = "blob"
expect = { error = "no such message" }
why = "a deliberately wrong expectation"

[[case]]
name = "nan-level-expected-finite"
scene = "blob"
level = nan
expect = "finite"
why = "a deliberately wrong expectation"

[[case]]
name = "holds"
scene = "blob"
expect = "finite"
why = "the one expectation that holds"
"#,
    );
    let out = stiff(&["--catalogue", &file, "--json", "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = rows_of(&out);
    let verdicts: Vec<(&str, bool)> = rows
        .iter()
        .map(|r| (r["case"].as_str().unwrap(), r["pass"].as_bool().unwrap()))
        .collect();
    assert_eq!(
        verdicts,
        [
            ("renders-but-expects-an-error", false),
            ("nan-level-expected-finite", false),
            ("holds", true)
        ]
    );
    assert!(rows[1]["error"]
        .as_str()
        .unwrap()
        .contains("tessellation level NaN"));
    // The table says FAIL where the JSON says false.
    let table = stiff(&["--catalogue", &file, "--quiet"]);
    assert_eq!(table.status.code(), Some(1));
    let text = String::from_utf8_lossy(&table.stdout);
    assert_eq!(
        text.lines().filter(|l| l.ends_with("FAIL")).count(),
        2,
        "{text}"
    );
    assert!(text.lines().next().unwrap().starts_with("case"), "{text}");
}

#[test]
fn a_broken_catalogue_is_refused_naming_the_file_the_case_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let head = "[defaults]\nsize = [16, 16]\nprofiles = [\"gl4\"]\ntiers = [\"min\"]\n\n";
    for (case, wanted) in [
        (
            "[[case]]\nname = \"typo\"\nscene = \"blob\"\nsizee = [1, 1]\nexpect = \"finite\"\nwhy = \"x\"\n",
            vec!["case `typo`", "unknown field `sizee`"],
        ),
        (
            "[[case]]\nname = \"bad-metric\"\nscene = \"blob\"\nexpect = { metric = \"flip\", max = 1 }\nwhy = \"x\"\n",
            vec!["case `bad-metric`", "metric `flip` is not one of"],
        ),
        (
            "[[case]]\nname = \"bad-mesh\"\nmesh = \"teapot\"\nexpect = \"finite\"\nwhy = \"x\"\n",
            vec!["case `bad-mesh`", "unknown variant `teapot`"],
        ),
        (
            "[[case]]\nname = \"no-expect\"\nscene = \"blob\"\nwhy = \"x\"\n",
            vec!["case `no-expect`", "missing field `expect`"],
        ),
        (
            "[[case]]\nname = \"depth-on-gl4\"\nscene = \"blob\"\nexpect = { metric = \"depth_rel_vs_gl4\", max = 1 }\nwhy = \"x\"\n",
            vec!["case `depth-on-gl4`", "needs profiles = [\"webgl1\"]"],
        ),
        (
            "[[case]]\nname = \"unknown-tier\"\nscene = \"blob\"\ntiers = [\"phone\"]\nexpect = \"finite\"\nwhy = \"x\"\n",
            vec!["case `unknown-tier`", "tiers: `phone`"],
        ),
        (
            "[[case]]\nname = \"unknown-webgl2-tier\"\nscene = \"blob\"\nprofiles = [\"webgl2\"]\nwebgl2_tiers = [\"phone\"]\nexpect = \"finite\"\nwhy = \"x\"\n",
            vec!["case `unknown-webgl2-tier`", "webgl2_tiers: `phone`"],
        ),
        (
            "[[case]]\nname = \"no-webgpu-tier\"\nscene = \"blob\"\nprofiles = [\"webgpu\"]\nwebgpu_tiers = []\nexpect = \"finite\"\nwhy = \"x\"\n",
            vec!["case `no-webgpu-tier`", "webgpu_tiers is empty but the case runs under webgpu"],
        ),
    ] {
        let file = write_catalogue(dir.path(), &format!("{head}{case}"));
        let out = stiff(&["--catalogue", &file, "--quiet"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(out.stdout.is_empty(), "nothing runs: {}", String::from_utf8_lossy(&out.stdout));
        assert!(stderr.contains(&format!("stiff catalogue {file}")), "{stderr}");
        for w in wanted {
            assert!(stderr.contains(w), "`{w}` missing from: {stderr}");
        }
    }
    let missing = dir.path().join("absent.toml").display().to_string();
    let out = stiff(&["--catalogue", &missing]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains(&missing));
}

#[test]
fn the_report_shows_a_scenes_stiff_rows_beside_its_run() {
    let dir = tempfile::tempdir().unwrap();
    let (stiff_dir, run_dir) = (dir.path().join("stiff"), dir.path().join("run"));
    let out = stiff(&[
        "--scene",
        "blob",
        "--tier",
        "min",
        "--quiet",
        "--json",
        "--out",
        stiff_dir.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = rows_of(&out);
    assert!(rows
        .iter()
        .all(|r| r["scene"] == "blob" && r["tier"] != "desktop"));
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(stiff_dir.join("stiff.json")).unwrap())
            .unwrap();
    assert_eq!(record["format"], "portloss-stiff");
    assert_eq!(record["rows"].as_array().unwrap().len(), rows.len());

    let portloss = || Command::new(env!("CARGO_BIN_EXE_portloss"));
    let run = portloss()
        .args([
            "run",
            "--scene",
            "blob",
            "--size",
            "32x32",
            "--no-truth",
            "--quiet",
        ])
        .args(["--frames", "1", "--warmup", "0", "--out"])
        .arg(&run_dir)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let page = dir.path().join("report.html");
    let report = portloss()
        .arg("report")
        .args([&run_dir, &stiff_dir])
        .arg("--out")
        .arg(&page)
        .output()
        .unwrap();
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    let html = std::fs::read_to_string(&page).unwrap();
    let section = html
        .split("<h3>Stiff cases of blob</h3>")
        .nth(1)
        .expect("the blob's stiff section")
        .split("</section>")
        .next()
        .unwrap();
    // One table row per stiff row, plus the header.
    assert_eq!(section.matches("<tr").count(), rows.len() + 1, "{section}");
    assert!(section.contains("offset-1e6") && section.contains("known loss"));

    // A stiff.json of another format is refused, naming it.
    std::fs::write(
        stiff_dir.join("stiff.json"),
        r#"{"format": "other", "portloss_version": "0", "catalogue": "x", "rows": []}"#,
    )
    .unwrap();
    let refused = portloss().arg("report").arg(&stiff_dir).output().unwrap();
    assert_eq!(refused.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("stiff.json: format `other`"), "{stderr}");
}
