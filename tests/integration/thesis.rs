//! `portloss thesis` as a fresh clone runs it (the repository's scene files, no sibenik.obj: the
//! built-in hall stands in for the church), at a small size: thesis.html has the grid of 27
//! images, the tables beside the thesis' own figures, the plots, the claims with verdicts and
//! the fault section; thesis.json holds what it shows; and in headless Chromium every image
//! decodes, every plot is drawn and the console stays empty.

use crate::support::browser_page::assert_loads_cleanly;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

/// One reproduction shared by the tests of this file: (its folder's parent, its folder).
fn reproduction() -> &'static (tempfile::TempDir, PathBuf) {
    static THESIS: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    THESIS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        // The scene files a fresh clone has (sibenik.obj is not shipped).
        let assets = dir.path().join("assets");
        std::fs::create_dir(&assets).unwrap();
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
        for f in [
            "suzanne.obj",
            "suzanne.toml",
            "suzanne-tess.toml",
            "sibenik.toml",
        ] {
            std::fs::copy(repo.join(f), assets.join(f)).unwrap();
        }
        let out = dir.path().join("thesis");
        let status = Command::new(env!("CARGO_BIN_EXE_portloss"))
            .arg("thesis")
            .arg("--assets")
            .arg(&assets)
            .args(["--size", "160x90", "--budget-size", "160x90"])
            .args(["--fault-size", "96x54", "--frames", "1", "--warmup", "0"])
            .args(["--budget-frames", "1", "--quiet", "--cache-dir"])
            .arg(dir.path().join("cache"))
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .status()
            .unwrap();
        assert!(status.success(), "portloss thesis failed");
        (dir, out)
    })
}

fn html() -> String {
    std::fs::read_to_string(reproduction().1.join("thesis.html")).unwrap()
}

fn record() -> serde_json::Value {
    let text = std::fs::read_to_string(reproduction().1.join("thesis.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn the_thesis_page_has_the_grid_the_tables_beside_the_thesis_figures_and_the_plots() {
    let html = html();
    for id in [
        "setup", "grid", "quality", "times", "copies", "claims", "faults", "machine",
    ] {
        assert!(
            html.contains(&format!("<section id=\"{id}\">")),
            "section {id}"
        );
    }
    // Table 1: 3 scenes x 3 methods x 3 profiles, every image inline.
    let grid = &html[html.find("id=\"grid\"").unwrap()..html.find("id=\"quality\"").unwrap()];
    assert_eq!(
        grid.matches("<img src=\"data:image/png;base64,").count(),
        27
    );
    assert!(
        html.contains("standing in for Sibenik"),
        "the hall stand-in is said"
    );
    // The thesis' own figures beside portloss's: Table 2's WebGL HBAO+ score, Table 3's 250
    // FPS (4.0 ms), Table 4's 1374 copies.
    for (table, figure) in [
        ("quality", "4.4"),
        ("times", "4.0 (250)"),
        ("copies", "1374"),
    ] {
        let start = html.find(&format!("<table class=\"{table}\">")).unwrap();
        let t = &html[start..start + html[start..].find("</table>").unwrap()];
        assert!(t.contains(figure), "{table} has the thesis' {figure}");
    }
    for plot in [
        "thesis-error-time",
        "thesis-times-hall",
        "thesis-times-suzanne-tess",
        "thesis-times-suzanne",
        "thesis-copies-suzanne",
        "thesis-copies-suzanne-tess",
    ] {
        assert!(html.contains(&format!("id=\"{plot}\"")), "plot {plot}");
    }
    for fault in portloss::faults::ThesisFault::ALL {
        assert!(
            html.contains(fault.name()),
            "the fault section names {fault}"
        );
    }
}

#[test]
fn the_thesis_record_has_every_cell_budget_fault_run_and_claim() {
    let r = record();
    let cells = r["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 27);
    for c in cells {
        assert!(c["frame_ms"].as_f64().unwrap() > 0.0, "{c}");
        assert!(c["ao_ms"].as_f64().unwrap() > 0.0, "{c}");
        // Every cell against the truth; webgl1's against gl4 too.
        assert!(c["flip_vs_truth"].as_f64().is_some(), "{c}");
        assert!(c["occlusion_mae"].as_f64().unwrap() < 0.2, "{c}");
        let webgl1 = c["profile"].as_str().unwrap().starts_with("webgl1");
        assert_eq!(c["flip_vs_gl4"].as_f64().is_some(), webgl1, "{c}");
    }
    // Copies: Suzanne with and without tessellation under gl4 and webgl1, from one copy up.
    let budgets = r["budgets"].as_array().unwrap();
    assert_eq!(budgets.len(), 4);
    for b in budgets {
        assert_eq!(b["points"][0]["copies"], 1, "{b}");
        assert_eq!(b["copies"].as_array().unwrap().len(), 3, "{b}");
    }
    // Faults: every scene with none, each fault and all.
    assert_eq!(r["attribution"]["runs"].as_array().unwrap().len(), 3 * 11);
    assert_eq!(r["tess_levels"].as_array().unwrap().len(), 7);
    // The webgl2 profile's HBAO+ runs on texture arrays.
    let w = &r["webgl2_hbao_plus"];
    assert_eq!(w["texture_arrays"], true, "{w}");
    assert!(w["fallback"].is_null(), "{w}");
}

/// gl4 renders each scene once for both webgl1 tiers: the rigs' own counts say so (one entry
/// per scene: gl4's frames and references once, each tier's webgl1 once), and both tiers' run
/// folders hold that one rendering, down to gl4's measured times.
#[test]
fn gl4_and_its_references_render_once_per_scene_for_both_tiers() {
    let r = record();
    let renders = r["grid_renders"].as_array().unwrap();
    let scenes: Vec<&str> = r["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        renders
            .iter()
            .map(|s| s["scene"].as_str().unwrap())
            .collect::<Vec<_>>(),
        scenes
    );
    for s in renders {
        let rigs = s["rigs"].as_array().unwrap();
        let of = |rig: &str| {
            rigs.iter()
                .find(|r| r["rig"] == rig)
                .unwrap_or_else(|| panic!("no {rig} in {s}"))
        };
        assert_eq!(rigs.len(), 3, "{s}");
        assert_eq!(of("gl4")["frames"], 1, "{s}");
        assert_eq!(of("gl4")["references"], 1, "{s}");
        for tier in ["webgl1 (desktop)", "webgl1 (min)"] {
            assert_eq!(of(tier)["frames"], 1, "{s}");
            assert_eq!(of(tier)["references"], 0, "{s}");
        }
        let run = |tier: &str| -> serde_json::Value {
            let path = reproduction().1.join(format!(
                "runs/{}-{tier}/run.json",
                s["scene"].as_str().unwrap()
            ));
            serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
        };
        let gl4 = |run: &serde_json::Value| run["profiles"][0].clone();
        let (desktop, min) = (run("desktop"), run("min"));
        assert_eq!(gl4(&desktop)["profile"], "gl4");
        assert_eq!(gl4(&desktop), gl4(&min), "{}: gl4 differs", s["scene"]);
        assert_eq!(desktop["ao_truth"], min["ao_truth"]);
    }
}

/// The fault runs render each scene once per set of the faults acting on a profile: gl4 twice
/// (none, doubled passes), webgl1 ten times (doubled passes alone leave it as with none), on one
/// rig each; and the figures show that the shared renderings are the right ones (doubled passes
/// change gl4's image, so its FLIP against webgl1 moves; a webgl1 fault moves it too).
#[test]
fn the_fault_runs_render_gl4_twice_and_webgl1_ten_times_per_scene() {
    let r = record();
    let a = &r["attribution"];
    let scenes = r["scenes"].as_array().unwrap().len() as u64;
    let renders = a["renders"].as_array().unwrap();
    let of = |rig: &str| {
        renders
            .iter()
            .find(|x| x["rig"] == rig)
            .unwrap_or_else(|| panic!("no {rig} in {a}"))
    };
    assert_eq!(renders.len(), 2, "{a}");
    assert_eq!(of("gl4")["frames"], 2 * scenes);
    assert_eq!(of("webgl1 (min)")["frames"], 10 * scenes);
    assert_eq!(of("gl4")["references"], 0);
    let runs = a["runs"].as_array().unwrap();
    let flips = |scene: &serde_json::Value, faults: &str| -> Vec<f64> {
        let run = runs
            .iter()
            .find(|x| x["scene"] == *scene && x["faults"] == faults)
            .unwrap_or_else(|| panic!("no run {scene} with {faults}"));
        run["flip_vs_gl4"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m[1].as_f64().unwrap())
            .collect()
    };
    for s in r["scenes"].as_array().unwrap() {
        let scene = &s["name"];
        let none = flips(scene, "none");
        assert_ne!(flips(scene, "doubled-passes"), none, "{scene}");
        assert_ne!(flips(scene, "radius-x4"), none, "{scene}");
    }
}

/// Mean of a cell figure over the record's cells of one profile (and scene, and method).
fn mean(
    cells: &[serde_json::Value],
    profile: &str,
    scene: Option<&str>,
    method: Option<&str>,
    key: &str,
) -> Option<f64> {
    let v: Vec<f64> = cells
        .iter()
        .filter(|c| c["profile"] == profile)
        .filter(|c| scene.is_none_or(|s| c["scene"] == s))
        .filter(|c| method.is_none_or(|m| c["method"] == m))
        .filter_map(|c| c[key].as_f64())
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// A claim read in parts, `held` of `of` holding, as thesis.json writes its verdict.
fn parts(held: usize, of: usize) -> &'static str {
    assert!(of > 0);
    match held {
        0 => "does_not_hold",
        n if n == of => "holds",
        _ => "holds_in_part",
    }
}

/// Every verdict, computed here from the record's figures by the rules `src/thesis/claims.rs`
/// states (its thresholds taken from there), against the verdict the record gives.
#[test]
fn every_thesis_verdict_is_the_one_its_figures_imply() {
    use portloss::thesis::claims::{
        FRAME_AT_60_HZ_MS, MUCH_WORSE, SAME_TIME, SCRIPT_BUDGET_MS, THESIS_LEVEL_CAP,
    };
    let r = record();
    let cells = r["cells"].as_array().unwrap();
    let profiles = ["gl4", "webgl1 (desktop)", "webgl1 (min)"];
    let web = &profiles[1..];
    let ao = |p, m| mean(cells, p, None, Some(m), "ao_ms").unwrap();
    let faster = |a, b| {
        parts(
            profiles
                .iter()
                .filter(|p| ao(p, b) > SAME_TIME * ao(p, a))
                .count(),
            3,
        )
    };
    let loss = |p, m| mean(cells, p, None, Some(m), "flip_vs_gl4").unwrap();
    let much_worse = web
        .iter()
        .filter(|p| loss(p, "hbao+") > MUCH_WORSE * loss(p, "ssao").max(loss(p, "hbao")))
        .count();
    let mae = |p, m| mean(cells, p, None, Some(m), "occlusion_mae").unwrap();
    let better = profiles
        .iter()
        .filter(|p| mae(p, "hbao") < mae(p, "ssao") && mae(p, "hbao+") < mae(p, "ssao"))
        .count();
    let samples = &r["ssao_samples"];
    let ms = |k: &str| samples[k].as_f64().unwrap();
    // The level cap: levels 0-6 measured, later ones 4x a level from level 6.
    let levels = r["tess_levels"].as_array().unwrap();
    let lattice = |l: usize| match levels.get(l) {
        Some(t) => t["cpu_ms"].as_f64().unwrap(),
        None => levels[6]["cpu_ms"].as_f64().unwrap() * 4f64.powi(l as i32 - 6),
    };
    let fits = (0..=9)
        .take_while(|&l| lattice(l) <= SCRIPT_BUDGET_MS)
        .count();
    let cap = match fits.checked_sub(1) {
        Some(l) if THESIS_LEVEL_CAP.contains(&(l as u32)) => "holds",
        Some(9) => "does_not_hold",
        _ => "holds_in_part",
    };
    // The tessellation's cost: per webgl1 tier a level change and a frame.
    let frame = |p, s| mean(cells, p, Some(s), None, "frame_ms").unwrap();
    let extra = |p| frame(p, "suzanne-tess") - frame(p, "suzanne");
    let tess_held: usize = web
        .iter()
        .map(|p| {
            let cpu = mean(cells, p, Some("suzanne-tess"), None, "cpu_tessellation_ms").unwrap();
            let per_frame = extra(p) > MUCH_WORSE * extra("gl4").max(0.0)
                && extra(p) > (SAME_TIME - 1.0) * frame(p, "suzanne");
            (cpu > FRAME_AT_60_HZ_MS) as usize + per_frame as usize
        })
        .sum();
    let w = &r["webgl2_hbao_plus"];
    let arrays = match (
        w["texture_arrays"].as_bool().unwrap(),
        w["flip_vs_gl4"].as_f64().unwrap() <= portloss::browser::FLIP_MEAN_BAR,
    ) {
        (false, _) => "holds",
        (true, true) => "does_not_hold",
        (true, false) => "holds_in_part",
    };
    let expected = [
        ("hbao-plus-faster-than-hbao", faster("hbao+", "hbao")),
        ("ssao-faster-than-hbao", faster("ssao", "hbao")),
        ("hbao-plus-much-worse-on-webgl", parts(much_worse, 2)),
        ("hbao-better-than-ssao", parts(better, 3)),
        (
            "ssao-64-samples-faster",
            parts((ms("ms_16") > SAME_TIME * ms("ms_64")) as usize, 1),
        ),
        ("cpu-tessellation-level-cap", cap),
        ("cpu-tessellation-much-worse", parts(tess_held, 4)),
        ("webgl2-lacks-array-textures", arrays),
    ];
    let claims = r["claims"].as_array().unwrap();
    assert_eq!(claims.len(), expected.len(), "{claims:#?}");
    for (c, (id, verdict)) in claims.iter().zip(expected) {
        eprintln!("{id}: {} — {}", c["verdict"], c["measured"]);
        assert_eq!(c["id"], id, "{c}");
        assert_eq!(c["verdict"], verdict, "{c}");
    }
    // The page prints the verdicts as words.
    let html = html();
    let start = html.find("<table class=\"claims\">").unwrap();
    let table = &html[start..start + html[start..].find("</table>").unwrap()];
    for raw in ["does_not_hold", "holds_in_part"] {
        assert!(!table.contains(raw), "{table}");
    }
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_thesis_page_loads_in_chromium_with_every_image_and_plot_and_no_console_message() {
    let html = html();
    let dir = tempfile::tempdir().unwrap();
    assert_loads_cleanly(&html, dir.path(), "thesis", 6);
}
