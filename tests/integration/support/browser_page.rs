//! Loading a page in headless Chromium and reading back what a script in it found: for a report
//! page, how many images decoded, which failed, how many plots were drawn (report.rs,
//! thesis.rs); for a script's own page, the JSON it logs (webgl2.rs, webgpu.rs).

use portloss::browser::chromium::{self, COMMON_FLAGS};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Run in the page at its load event (every image fetched): draw each image (which decodes
/// it) and read a pixel back, measure every plot, and write the findings into the DOM for
/// `--dump-dom`.
const CHECK_SCRIPT: &str = r#"<script>
window.addEventListener('load', () => {
  const ctx = document.createElement('canvas').getContext('2d', {willReadFrequently: true});
  const failed = [...document.images].filter(img => {
    if (!img.complete || img.naturalWidth === 0) return true;
    try { ctx.drawImage(img, 0, 0, 1, 1); return ctx.getImageData(0, 0, 1, 1).data[3] === 0; }
    catch (e) { return true; }
  }).map(img => img.alt);
  const plots = [...document.querySelectorAll('svg.plot')];
  const drawn = plots.filter(p => { const b = p.getBBox(); return b.width > 0 && b.height > 0
    && p.querySelectorAll('circle, rect').length > 1; }).length;
  const out = document.createElement('pre');
  out.id = 'portloss-check';
  out.textContent = JSON.stringify({images: document.images.length, failed, plots: plots.length,
    drawn});
  document.body.append(out);
});
</script>"#;

/// The check's findings on `html` as Chromium loaded it, and Chromium's stderr.
pub fn check_in_chromium(html: &str, dir: &Path, name: &str) -> (serde_json::Value, Vec<String>) {
    let page = dir.join(format!("{name}.html"));
    std::fs::write(
        &page,
        html.replace("</body>", &format!("{CHECK_SCRIPT}\n</body>")),
    )
    .unwrap();
    let (dom, stderr) = dump_dom(&page, &dir.join(format!("{name}-profile")));
    const MARK: &str = "<pre id=\"portloss-check\">";
    let start = dom
        .find(MARK)
        .unwrap_or_else(|| panic!("the check did not run: {}", stderr.join("\n")))
        + MARK.len();
    let json = &dom[start..start + dom[start..].find("</pre>").unwrap()];
    (
        serde_json::from_str(&json.replace("&quot;", "\"")).unwrap(),
        stderr,
    )
}

/// Chromium's DOM of `page` once loaded (`--dump-dom`; virtual time lets the check's promises
/// settle first), and its stderr (where `--enable-logging=stderr` puts the console).
fn dump_dom(page: &Path, profile: &Path) -> (String, Vec<String>) {
    const TIMEOUT: Duration = Duration::from_secs(120);
    let exe = chromium::locate(None).unwrap();
    let out = dir_of(page).join("dom.html");
    let err = dir_of(page).join("chromium.log");
    let mut child = Command::new(exe)
        .args(COMMON_FLAGS)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--virtual-time-budget=20000", "--dump-dom"])
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > TIMEOUT {
            child.kill().ok();
            child.wait().ok();
            panic!("Chromium did not finish within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let stderr = std::fs::read_to_string(&err).unwrap();
    (
        std::fs::read_to_string(&out).unwrap(),
        stderr.lines().map(str::to_string).collect(),
    )
}

fn dir_of(p: &Path) -> &Path {
    p.parent().unwrap()
}

/// Load `html` in Chromium and assert what a user relies on: every image decodes, every plot
/// (at least `min_plots`) is drawn, and the console stays empty.
pub fn assert_loads_cleanly(html: &str, dir: &Path, name: &str, min_plots: u64) {
    let (found, stderr) = check_in_chromium(html, dir, name);
    assert_eq!(
        found["images"],
        html.matches("<img ").count() as u64,
        "{found}"
    );
    assert_eq!(found["failed"], serde_json::json!([]), "{found}");
    let plots = html.matches("<svg class=\"plot\"").count() as u64;
    assert!(plots >= min_plots, "{plots} plots");
    assert_eq!(found["plots"], plots, "{found}");
    assert_eq!(found["drawn"], plots, "{found}");
    let messages = chromium::page_messages(&stderr);
    assert!(
        messages.warnings.is_empty(),
        "console: {:?}",
        messages.warnings
    );
}

/// Load a page running `script` in headless Chromium started with `flags` beside the common
/// ones, and return what the script logged after `PORTLOSS_RESULT ` (JSON).
pub fn script_result(script: &str, flags: &[&str]) -> serde_json::Value {
    use std::io::{BufRead, BufReader};
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("page.html");
    std::fs::write(&page, format!("<!doctype html><script>{script}</script>")).unwrap();
    let mut child = Command::new(chromium::locate(None).unwrap())
        .args(COMMON_FLAGS)
        .args(flags)
        .arg(format!(
            "--user-data-dir={}",
            dir.path().join("profile").display()
        ))
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut log = Vec::new();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    let result = loop {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        match rx.recv_timeout(left) {
            Ok(line) => {
                if let Some(at) = line.find("PORTLOSS_RESULT ") {
                    let json = &line[at + 16..];
                    let json = &json[..json.rfind("\", source:").unwrap_or(json.len())];
                    break serde_json::from_str::<serde_json::Value>(json).unwrap();
                }
                log.push(line);
            }
            Err(_) => {
                child.kill().ok();
                panic!("no result from the page:\n{}", log.join("\n"));
            }
        }
    };
    child.kill().ok();
    child.wait().ok();
    result
}

/// How far a browser's raw AO may be from portloss's on the same inputs (webgl2.rs, webgpu.rs
/// print what they measured): SSAO exact to 1e-5 (it is bit-identical here); HBAO and HBAO+,
/// whose cos, sin and atan may round differently in their last bits so that a sample at the
/// angle bias flips, within 1e-4 on average with at most 0.1 % of the pixels past 0.01.
pub const SSAO_BROWSER_MAX_ABS: f64 = 1e-5;
pub const HBAO_BROWSER_MEAN_ABS: f64 = 1e-4;
pub const HBAO_BROWSER_SHARE_OVER_1E2: f64 = 1e-3;

/// Assert a page's comparison (`pixels`, `max_abs`, `mean_abs`, `over_1e2`, or `error`) of
/// `method`'s raw AO over `pixels` pixels is within those bounds.
pub fn assert_browser_ao_agrees(
    method: portloss::scene::AoMethod,
    result: &serde_json::Value,
    pixels: u32,
) {
    assert!(result.get("error").is_none(), "{method}: {result}");
    assert_eq!(result["pixels"], pixels as u64, "{result}");
    let figure = |k: &str| result[k].as_f64().unwrap();
    if method == portloss::scene::AoMethod::Ssao {
        assert!(figure("max_abs") <= SSAO_BROWSER_MAX_ABS, "{result}");
    } else {
        assert!(figure("mean_abs") <= HBAO_BROWSER_MEAN_ABS, "{result}");
        let share = figure("over_1e2") / pixels as f64;
        assert!(share <= HBAO_BROWSER_SHARE_OVER_1E2, "{result}");
    }
}

/// A page function the AO pages share: channel 0 of `got` (every `stride`-th float) against
/// `expected`, the statistics [`assert_browser_ao_agrees`] reads.
pub const COMPARE_JS: &str = r#"
function compareAo(got, expected, stride) {
  let maxAbs = 0, differing = 0, over1e3 = 0, over1e2 = 0, sum = 0;
  for (let i = 0; i < expected.length; i++) {
    const d = Math.abs(got[stride * i] - expected[i]);
    maxAbs = Math.max(maxAbs, d);
    if (d > 0) differing++;
    if (d > 1e-3) over1e3++;
    if (d > 1e-2) over1e2++;
    sum += d;
  }
  return {pixels: expected.length, max_abs: maxAbs, differing, over_1e3: over1e3,
    over_1e2: over1e2, mean_abs: sum / expected.length};
}
"#;
