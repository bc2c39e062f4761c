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
    for fault in portloss::thesis::faults::ThesisFault::ALL {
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
    let claims = r["claims"].as_array().unwrap();
    assert!(claims.len() >= 7, "{claims:?}");
    for c in claims {
        let v = c["verdict"].as_str().unwrap();
        assert!(
            ["holds", "does not hold", "holds in part"].contains(&v),
            "{c}"
        );
    }
    assert_eq!(r["tess_levels"].as_array().unwrap().len(), 7);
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
