//! `report.html`: written beside every run, one section per scene with a verdict row per pass
//! (and per AO method), every value escaped, self-contained, reproduced by `portloss report`
//! from the folder, merging runs; and in headless Chromium every image decodes, every plot is
//! drawn and the console stays empty.
//!
//! The browser test is compiled as ignored, with the reason, where build.rs found no Chromium
//! (`cfg(portloss_no_chromium)`, as in browser.rs).

use crate::support::browser_page::{assert_loads_cleanly, check_in_chromium};
use portloss::browser::chromium;
use portloss::cli::run::{run, RunOptions};
use portloss::profile::Tier;
use portloss::report::page::EMBED_WIDTH;
use portloss::report::{self, REPORT_HTML};
use portloss::rig::frames::FrameOptions;
use portloss::scene::{Scene, Size};
use std::path::Path;
use std::process::Command;

/// A run of `scene` under both profiles at 160×90, one warm-up and one measured frame; the
/// truth (for AO scenes) traced into `cache`.
fn small_run(out: &Path, scene: &str, tier: &str, cache: &Path) -> String {
    sized_run(out, scene, tier, cache, (160, 90))
}

/// [`small_run`] at `(width, height)`.
fn sized_run(out: &Path, scene: &str, tier: &str, cache: &Path, (w, h): (u32, u32)) -> String {
    let mut args = RunOptions {
        scene: Some(Scene::resolve(scene).unwrap()),
        tier: Tier::resolve(tier).unwrap(),
        size: Some(Size::new(w, h).unwrap()),
        out: out.to_path_buf(),
        frames: FrameOptions {
            frames: 1,
            warmup: 1,
        },
        quiet: true,
        ..RunOptions::default()
    };
    args.truth.cache_dir = Some(cache.to_path_buf());
    run(&args).unwrap();
    std::fs::read_to_string(out.join(REPORT_HTML)).expect("report.html beside the run")
}

/// Standard base64 decoded (the page's data URIs).
fn unbase64(text: &str) -> Vec<u8> {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let data: Vec<u8> = chunk.iter().copied().filter(|&c| c != b'=').collect();
        let n = data.iter().enumerate().fold(0u32, |n, (i, c)| {
            let v = ALPHABET
                .iter()
                .position(|a| a == c)
                .expect("a base64 digit") as u32;
            n | v << (18 - 6 * i)
        });
        out.extend((0..data.len() - 1).map(|i| (n >> (16 - 8 * i)) as u8));
    }
    out
}

/// Check every figure of `html`, a page written in `page_dir`: it links a full-resolution PNG
/// that is there (the link relative to the page), and its embedded image is that image at most
/// [`EMBED_WIDTH`] wide, as the `img` says, in proportion. Returns how many were reduced.
fn assert_figures_link_full_pngs(html: &str, page_dir: &Path) -> usize {
    let mut reduced = 0;
    let figures: Vec<&str> = html.split("<figure><a href=\"").skip(1).collect();
    assert_eq!(
        figures.len(),
        html.matches("<figure>").count(),
        "a figure without a link"
    );
    for f in figures {
        let href = &f[..f.find('"').unwrap()];
        assert!(!href.contains("..") && !href.starts_with('/'), "{href}");
        let full = page_dir.join(href.replace("%2B", "+"));
        let full = image::open(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()));
        let img = &f[f.find("<img src=\"data:image/png;base64,").expect(href)..];
        let attr = |name: &str| -> u32 {
            let at = img.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
            img[at..at + img[at..].find('"').unwrap()].parse().unwrap()
        };
        let b64 = &img[img.find(',').unwrap() + 1..img.find("\" ").unwrap()];
        let shown = image::load_from_memory(&unbase64(b64)).unwrap();
        assert_eq!(
            (shown.width(), shown.height()),
            (attr("width"), attr("height")),
            "{href}"
        );
        assert!(shown.width() <= EMBED_WIDTH.min(full.width()), "{href}");
        let aspect = |w: u32, h: u32| w as f64 / h as f64;
        let (a, b) = (
            aspect(shown.width(), shown.height()),
            aspect(full.width(), full.height()),
        );
        assert!((a - b).abs() < 0.02 * b, "{href}: {a} against {b}");
        if shown.width() < full.width() {
            reduced += 1;
        }
    }
    reduced
}

/// The text between `<table class="NAME">` and its `</table>`.
fn table<'a>(html: &'a str, class: &str) -> &'a str {
    let start = html
        .find(&format!("<table class=\"{class}\">"))
        .unwrap_or_else(|| panic!("no {class} table"));
    let end = start + html[start..].find("</table>").unwrap();
    &html[start..end]
}

/// Body rows of a table whose cell in `column` (from 0) is `text`.
fn rows_where<'a>(table: &'a str, column: usize, text: &str) -> Vec<&'a str> {
    let cell = format!("<td>{text}</td>");
    table
        .split("<tr>")
        .filter(|r| r.split_inclusive("</td>").nth(column) == Some(&cell))
        .collect()
}

/// The verdict rows of `pass` (one run: the first column).
fn rows_of<'a>(table: &'a str, pass: &str) -> Vec<&'a str> {
    rows_where(table, 0, pass)
}

#[test]
fn an_ao_runs_report_has_every_section_a_row_per_pass_and_reads_back_from_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("desktop");
    let html = small_run(&out, "blob-ao", "desktop", &dir.path().join("cache"));
    for section in [
        "<h2>Scene blob-ao (160×90)</h2>",
        "<h3>Verdict, pass by pass</h3>",
        "<h3>Passes left out</h3>",
        "<h3>Images</h3>",
        "<h3>Error against time</h3>",
        "<h3>Time per pass</h3>",
        "<h3>What the port changes</h3>",
        "<h2>The machine</h2>",
        "<h3>Tiers</h3>",
    ] {
        assert!(html.contains(section), "{section} missing");
    }
    // The verdict: tessellate and geometry once, each AO pass once per method.
    let verdict = table(&html, "verdict");
    for (pass, count) in [
        ("tessellate", 1),
        ("geometry", 1),
        ("linearize-depth", 3),
        ("ssao", 1),
        ("hbao", 1),
        ("hbao+", 1),
        ("blur", 3),
        ("composite", 3),
    ] {
        assert_eq!(rows_of(verdict, pass).len(), count, "{pass} rows");
    }
    // Each method's own row says what it lost against gl4 and against the truth.
    for m in ["ssao", "hbao", "hbao+"] {
        let row = rows_of(verdict, m)
            .into_iter()
            .find(|r| r.contains("AO image (after the blur): FLIP"))
            .unwrap_or_else(|| panic!("{m}: no AO quality in {verdict}"));
        assert!(row.contains("truth: gl4 0."), "{m}: {row}");
    }
    assert!(html.contains("shade: AO scenes end in the composite pass"));
    // The tessellation fallback and what forced it.
    let tess = rows_of(verdict, "tessellate")[0];
    assert!(
        tess.contains("webgl1 itself, at every tier: no tessellation shaders"),
        "{tess}"
    );
    assert!(tess.contains("evaluated on the CPU"), "{tess}");
    // Self-contained: every image inline, nothing fetched.
    let images = html.matches("<img ").count();
    assert_eq!(
        images,
        html.matches("<img src=\"data:image/png;base64,").count()
    );
    // Final, normals, depth: gl4 | webgl1 | heat map; per method the two truths, gl4's AO and
    // its FLIP map against the truth, webgl1's AO and its maps against gl4 and the truth, and
    // the two composites.
    assert_eq!(images, 3 * 3 + 3 * (2 + 2 + 3 + 2), "images");
    // 160 wide, narrower than shown: each embedded as it is, each linking its PNG.
    assert_eq!(assert_figures_link_full_pngs(&html, &out), 0);
    // The composite row shows each method's final image (not the AO before the blur).
    for m in ["ssao", "hbao", "hbao%2B"] {
        assert!(
            html.contains(&format!("<a href=\"gl4/final-{m}.png\">")),
            "{m}"
        );
        assert!(
            html.contains(&format!("<a href=\"webgl1/final-{m}.png\">")),
            "{m}"
        );
    }
    for remote in ["src=\"http", "href=\"http", "url(", "@import"] {
        assert!(!html.contains(remote), "{remote}");
    }
    assert_eq!(html.matches("<svg class=\"plot\"").count(), 2);
    // `portloss report DIR` makes the same page from the folder.
    let again = report::render(&[report::load(&out).unwrap()], &out.join(REPORT_HTML)).unwrap();
    assert!(
        again == html,
        "report DIR differs from the run's report.html"
    );
}

#[test]
fn a_large_runs_images_are_embedded_at_the_size_shown_each_linking_its_full_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wide");
    let html = sized_run(
        &out,
        "blob",
        "desktop",
        &dir.path().join("cache"),
        (800, 450),
    );
    // Final, normals, depth: gl4 | webgl1 | heat map, every one reduced from 800 wide.
    assert_eq!(assert_figures_link_full_pngs(&html, &out), 9);
    assert!(html.contains(&format!("width=\"{EMBED_WIDTH}\"")));
    // The folder moved, the page still finds them: its links are relative.
    let moved = dir.path().join("moved");
    std::fs::rename(&out, &moved).unwrap();
    assert_figures_link_full_pngs(&html, &moved);
}

#[test]
fn merged_runs_sit_side_by_side_pass_by_pass() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let (a, b) = (dir.path().join("desk"), dir.path().join("low"));
    small_run(&a, "blob", "desktop", &cache);
    small_run(&b, "blob", "min", &cache);
    let page = dir.path().join("merged.html");
    let out = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args(["report", a.to_str().unwrap(), b.to_str().unwrap(), "--out"])
        .arg(&page)
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let html = std::fs::read_to_string(&page).unwrap();
    // Each image links its run's full-resolution PNG, relative to the merged page (gl4 shown
    // once, from the first run).
    assert!(html.contains("<a href=\"desk/gl4/final.png\">"));
    assert!(html.contains("<a href=\"low/webgl1/final.png\">"));
    assert_figures_link_full_pngs(&html, dir.path());
    let verdict = table(&html, "verdict");
    let geometry = rows_where(verdict, 1, "geometry");
    assert_eq!(geometry.len(), 2, "{verdict}");
    assert!(geometry[0].starts_with("<td>desk</td>") && geometry[1].starts_with("<td>low</td>"));
    // min has no float targets: its G-buffer is packed into RGBA8, and the page says why.
    assert!(
        geometry[1].contains("no float colour targets"),
        "{}",
        geometry[1]
    );
    assert!(html.contains("float targets → values packed into RGBA8"));
    // One machine table row per profile of each run, both tiers described.
    assert_eq!(table(&html, "contexts").matches("<tr>").count(), 1 + 4);
    assert!(table(&html, "tiers").contains("<th>desktop</th><th>min</th>"));
}

#[test]
fn a_scene_named_script_is_escaped_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("<script>.toml");
    std::fs::write(
        &file,
        "name = \"<script>alert('x')</script>\"\n[mesh]\nbuiltin = \"blob\"\n",
    )
    .unwrap();
    let html = small_run(
        &dir.path().join("out"),
        file.to_str().unwrap(),
        "desktop",
        &dir.path().join("cache"),
    );
    // The page's own script is the only one.
    assert_eq!(html.matches("<script").count(), 1, "a raw tag got through");
    assert!(
        html.contains("<h2>Scene &lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; (160×90)</h2>")
    );
    assert!(
        html.contains("&lt;script&gt;.toml"),
        "the file name is shown, escaped"
    );
    // A folder named so is escaped too.
    let odd = dir.path().join("<b>run");
    std::fs::rename(dir.path().join("out"), &odd).unwrap();
    let merged = report::render(&[report::load(&odd).unwrap()], &odd.join(REPORT_HTML)).unwrap();
    assert!(!merged.contains("<b>run") && merged.contains("&lt;b&gt;run"));
}

#[test]
fn report_refuses_a_folder_without_a_record_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .arg("report")
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("none of run.json, sweep.json, stiff.json")
            && stderr.contains(&*dir.path().to_string_lossy()),
        "{stderr}"
    );
    std::fs::write(dir.path().join("run.json"), "{\"scene\": 1}").unwrap();
    let e = report::load(dir.path()).err().unwrap();
    assert!(format!("{e:#}").contains("not a run record"), "{e:#}");
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_report_loads_in_chromium_with_every_image_and_plot_and_no_console_message() {
    let dir = tempfile::tempdir().unwrap();
    let html = small_run(
        &dir.path().join("run"),
        "blob-ao",
        "min",
        &dir.path().join("cache"),
    );
    assert_loads_cleanly(&html, dir.path(), "report", 2);
    // The check sees a broken image and a console error when there is one.
    let broken = html.replace(
        "</body>",
        "<img alt=\"broken\" src=\"data:image/png;base64,AAAA\"><script>nosuch();</script></body>",
    );
    let (found, stderr) = check_in_chromium(&broken, dir.path(), "broken");
    assert_eq!(found["failed"], serde_json::json!(["broken"]), "{found}");
    assert_eq!(chromium::page_messages(&stderr).warnings.len(), 1);
}
