//! GLSL ES 1.00 cases from the Khronos WebGL conformance suite (`tests/data/webgl1-cts/`, MIT
//! licence, attribution in its README): every case goes through the function `portloss check`
//! runs on a file (`webgl1::check::check_source`: ANGLE's validation and translation, then the
//! count of the uniforms it uses, what a browser's link counts) under every built-in tier with
//! the case's extensions granted and enabled, as `portloss check --ext` does, and the verdict
//! (compiles or is rejected) is compared with the suite's. The cases are part of the
//! repository: a missing file is a failure, not a skip.

use portloss::profile::{Extension, Tier};
use portloss::webgl1::angle::{page_origin, translate, Stage};
use portloss::webgl1::check::{check_files, check_source};
use portloss::webgl1::interface;
use portloss::webgl1::link::{check_uniforms, UniformCount};

const CASES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/webgl1-cts/cases.jsonl"
);

/// Every built-in tier agrees with the suite (and with Chromium 156, which passes these cases) on
/// every case, `__` identifiers included: WebGL 1.0 §6.44 allows them, and portloss hides them
/// from the older ANGLE in mozangle, which does not (`webgl1::underscores`).
#[test]
fn webgl1_conformance_cases_agree_with_the_suite_at_every_tier() {
    for name in Tier::BUILT_IN {
        let (agree, total, exceptions) = agreement(&Tier::resolve(name).unwrap());
        println!(
            "WebGL 1 CTS at tier {name}: {agree}/{total} agree, {} exceptions",
            exceptions.len()
        );
        for e in &exceptions {
            println!("  {e}");
        }
        assert!(total > 0, "no cases in {CASES}");
        assert!(exceptions.is_empty(), "{name}: {exceptions:#?}");
        assert_eq!(agree, total, "{name}");
    }
}

/// (cases agreeing, cases, one line per disagreement) under `base` with each case's
/// extensions granted and enabled.
fn agreement(base: &Tier) -> (usize, usize, Vec<String>) {
    let text = std::fs::read_to_string(CASES).unwrap_or_else(|e| {
        panic!("{CASES}: {e} (the conformance cases ship with the repository)")
    });
    let mut total = 0usize;
    let mut agree = 0usize;
    let mut exceptions = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let case: serde_json::Value =
            serde_json::from_str(line).unwrap_or_else(|e| panic!("{CASES}:{}: {e}", n + 1));
        let field = |k: &str| {
            case[k]
                .as_str()
                .unwrap_or_else(|| panic!("line {}: no '{k}'", n + 1))
        };
        let id = field("id");
        let stage = Stage::parse(field("stage")).unwrap_or_else(|| panic!("{id}: bad stage"));
        let expect_compile = match field("expect") {
            "compile" => true,
            "reject" => false,
            other => panic!("{id}: bad expect '{other}'"),
        };
        let exts: Vec<Extension> = case["extensions"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|e| {
                        let name = e.as_str().unwrap_or_default();
                        Extension::from_name(name)
                            .unwrap_or_else(|| panic!("{id}: unknown extension '{name}'"))
                    })
                    .collect()
            })
            .unwrap_or_default();
        let tier = base.clone().with_extensions(&exts);
        let result = check_source(stage, id, field("source"), &tier, &exts);
        total += 1;
        // Every accepted case's own source is read too, as the link checks read it.
        if result.is_ok() {
            if let Err(e) = interface::parse(field("source"), stage, &page_origin(&tier, &exts)) {
                exceptions.push(format!(
                    "{id} ({}): the page's source unread: {e}",
                    field("path")
                ));
            }
        }
        // Every accepted case's translation is read in full.
        if let Some(w) = result.as_ref().ok().and_then(UniformCount::warning) {
            exceptions.push(format!("{id} ({}): {w}", field("path")));
        }
        if result.is_ok() == expect_compile {
            agree += 1;
        } else {
            let why = match &result {
                Ok(_) => "ANGLE accepts it".to_string(),
                Err(e) => format!("ANGLE rejects it: {e}"),
            };
            exceptions.push(format!(
                "{id} ({}, {} {}, expect {}): {why}",
                field("path"),
                field("kind"),
                stage,
                field("expect"),
            ));
        }
    }
    (agree, total, exceptions)
}

/// `conformance/ogles/GL/build/CorrectFull_vert.vert` declares more uniforms than `min`'s 128
/// vertex uniform vectors hold (8 `mat4` texture matrices, 8 light structs, ...) but uses few
/// enough; browsers count only the used ones, at link, so `portloss check --tier min` accepts it.
#[test]
fn correct_full_passes_check_at_min() {
    let text = std::fs::read_to_string(CASES).unwrap();
    let case = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|c| c["path"] == "conformance/ogles/GL/build/CorrectFull_vert.vert")
        .expect("the case ships with the repository");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("CorrectFull_vert.vert");
    std::fs::write(&path, case["source"].as_str().unwrap()).unwrap();
    let mut out = Vec::new();
    let ok = check_files(
        std::slice::from_ref(&path),
        None,
        &Tier::min(),
        &[],
        &mut out,
    )
    .unwrap();
    let line = String::from_utf8(out).unwrap();
    assert!(ok, "{line}");
    assert_eq!(line, format!("{}: ok (vertex, tier min)\n", path.display()));
    // What it uses (measured: 61 rows).
    let t = translate(
        Stage::Vertex,
        "c",
        case["source"].as_str().unwrap(),
        &Tier::min(),
        &[],
    )
    .unwrap();
    let count = check_uniforms(Stage::Vertex, "c", &t.code, &Tier::min()).unwrap();
    let used = count.used().expect("ANGLE's translation read");
    println!(
        "CorrectFull_vert.vert at min: {} of 128 rows used",
        used.rows_used
    );
}
