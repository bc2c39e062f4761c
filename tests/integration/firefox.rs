//! `browser-check --browser firefox`: a traced run replays in Firefox — a second WebGL
//! implementation, Gecko's on the desktop GL driver (Mesa llvmpipe here), under an Xvfb portloss
//! starts and stops — within the bar and without WebGL errors; a call WebGL refuses is reported
//! by index and name and by Firefox's own warning; the capability page works there; and the
//! flags that are Chromium's, or a missing Firefox, are refused with a clear error.
//!
//! The tests that start Firefox are compiled as ignored, with the reason, where build.rs found
//! no Firefox or no Xvfb (`cfg(portloss_no_firefox)`; `bash scripts/setup.sh` installs them).

use super::browser::{check_a_refused_call, expected_marks, over_bar, traced_run, traced_run_of};
use portloss::browser::firefox::{self, Firefox};
use portloss::browser::server::{Event, Server};
use portloss::browser::{check, Browser, BrowserOptions, Outcome, FLIP_MEAN_BAR};
use portloss::profile::ProfileChoice;
use portloss::webgl1::trace::WebglVersion;
use std::process::Command;
use std::time::Duration;

fn firefox() -> BrowserOptions {
    BrowserOptions {
        browser: Browser::Firefox,
        executable: None,
        timeout: Duration::from_secs(300),
    }
}

#[test]
#[cfg_attr(
    portloss_no_firefox,
    ignore = "Firefox or Xvfb is not installed: bash scripts/setup.sh installs them"
)]
fn a_small_ao_run_replays_in_firefox_within_the_bar_without_webgl_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run(&out, "blob-ao", "desktop", 160, 90);
    let report = check(&out, &firefox()).unwrap();
    assert_eq!(report.outcome, Outcome::NoWebglErrors, "{report:#?}");
    assert_eq!(report.browser.browser, "firefox");
    assert!(
        report.browser.browser_version.contains("Firefox"),
        "{:?}",
        report.browser
    );
    assert_eq!(report.browser.backend, None);
    assert_eq!(report.calls_replayed, report.calls_in_trace);
    // Firefox is driver-bound, and the report says so, naming the renderer.
    assert!(
        report
            .notes
            .iter()
            .any(|n| n.starts_with("Firefox draws with this machine's GL driver")),
        "{:?}",
        report.notes
    );
    assert_eq!(
        report.passes.len(),
        1 + expected_marks(&["ssao", "hbao", "hbao+"]).len()
    );
    assert!(
        report.passes.iter().all(|r| r.figures.is_some()),
        "{report:#?}"
    );
    assert!(
        over_bar(&report).is_empty(),
        "over FLIP mean {FLIP_MEAN_BAR}: {:?}",
        over_bar(&report)
    );
    let fin = report.final_image.as_ref().expect("final image compared");
    assert!(fin.flip_mean <= FLIP_MEAN_BAR, "{fin:?}");
    assert!(out.join("browser/firefox/000-0.bin").is_file());
    let json: serde_json::Value = serde_json::to_value(&report).expect("the report serializes");
    assert_eq!(json["browser"], "firefox");
    assert!(json.get("backend").is_none(), "{json}");
}

/// A webgl2 trace replays in Firefox's WebGL 2 context: every call, no error, every pass (the
/// texture arrays and one-channel targets of HBAO+ included) within the bars.
#[test]
#[cfg_attr(
    portloss_no_firefox,
    ignore = "Firefox or Xvfb is not installed: bash scripts/setup.sh installs them"
)]
fn a_small_webgl2_ao_run_replays_in_firefox_within_the_bar_without_webgl_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run_of(ProfileChoice::Webgl2, &out, "blob-ao", "desktop", 160, 90);
    let report = check(&out, &firefox()).unwrap();
    assert_eq!(report.webgl, WebglVersion::Webgl2);
    assert_eq!(report.outcome, Outcome::NoWebglErrors, "{report:#?}");
    assert_eq!(report.calls_replayed, report.calls_in_trace);
    let version = report.context["VERSION"].as_str().unwrap_or_default();
    assert!(version.starts_with("WebGL 2.0"), "{}", report.context);
    assert_eq!(
        report.passes.len(),
        1 + expected_marks(&["ssao", "hbao", "hbao+"]).len()
    );
    assert!(
        report.passes.iter().all(|r| r.figures.is_some()),
        "{report:#?}"
    );
    assert!(over_bar(&report).is_empty(), "{:?}", over_bar(&report));
    assert_eq!(report.final_png(), "webgl2/final.png");
    let fin = report.final_image.as_ref().expect("final image compared");
    assert!(fin.flip_mean <= FLIP_MEAN_BAR, "{fin:?}");
}

#[test]
#[cfg_attr(
    portloss_no_firefox,
    ignore = "Firefox or Xvfb is not installed: bash scripts/setup.sh installs them"
)]
fn a_call_firefox_refuses_is_reported_by_index_name_and_its_own_warning() {
    let (_, json) = check_a_refused_call(&["--browser", "firefox"]);
    // Firefox's own warning about it, read from its stderr, and nothing else.
    let console: Vec<&str> = json["console"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(console.len(), 1, "{console:?}");
    assert!(
        console[0].contains("WebGL warning: bindTexture") && console[0].contains("0x8c1a"),
        "{console:?}"
    );
    // Firefox has fragment highp, the min tier not: the report says what that does.
    let notes = json["notes"].to_string();
    assert!(
        notes.contains("highp") && notes.contains("`min`"),
        "{notes}"
    );
}

#[test]
#[cfg_attr(
    portloss_no_firefox,
    ignore = "Firefox or Xvfb is not installed: bash scripts/setup.sh installs them"
)]
fn the_capability_page_works_in_firefox() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("caps.json");
    let output = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args(["browser-check", "--browser", "firefox", "--caps"])
        .arg(&file)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    assert!(
        stdout.contains("Firefox") && stdout.contains("Xvfb"),
        "{stdout}"
    );
    let caps: serde_json::Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    assert_eq!(caps["format"], "portloss-webgl1-caps");
    assert!(
        caps["userAgent"].as_str().unwrap().contains("Firefox/"),
        "{}",
        caps["userAgent"]
    );
    assert_eq!(caps["context"]["VERSION"], "WebGL 1.0");
    for limit in [
        "MAX_TEXTURE_IMAGE_UNITS",
        "MAX_FRAGMENT_UNIFORM_VECTORS",
        "MAX_VARYING_VECTORS",
        "MAX_TEXTURE_SIZE",
        "MAX_DRAW_BUFFERS_WEBGL",
    ] {
        assert!(
            caps["limits"][limit].as_u64().is_some_and(|v| v > 0),
            "{limit}: {caps}"
        );
    }
    // The formats meet what a WebGL 1 implementation must offer (GLSL ES 1.00 §4.5.2), and
    // what each qualifier computes was measured.
    for stage in ["VERTEX_SHADER", "FRAGMENT_SHADER"] {
        for (ty, min) in [
            ("HIGH_FLOAT", [62, 62, 16]),
            ("MEDIUM_FLOAT", [14, 14, 10]),
            ("LOW_FLOAT", [1, 1, 8]),
        ] {
            let f = &caps["precision"][stage][ty];
            let got = ["rangeMin", "rangeMax", "precision"].map(|k| f[k].as_u64().unwrap());
            assert!(
                got.iter().zip(min).all(|(g, m)| *g >= m),
                "{stage} {ty}: {got:?} below {min:?}"
            );
            let measured = caps["measured_precision"][stage][ty]["precision"]
                .as_u64()
                .unwrap();
            assert!((8..=24).contains(&measured), "{stage} {ty}: {measured}");
        }
    }
    // `tier import` takes what Firefox reports.
    let tier_file = dir.path().join("firefox.toml");
    let status = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args(["tier", "import"])
        .arg(&file)
        .arg("--out")
        .arg(&tier_file)
        .status()
        .unwrap();
    assert!(status.success());
}

/// A WebGL 2 page: a `#version 300 es` program with a vertex array object and a `uint` uniform
/// (WebGL 2 only) draws the 1×1 canvas; it POSTs the context's version, the pixel read back and
/// `getError` to `done`.
const WEBGL2_PROBE: &str = r#"<!doctype html><canvas width="1" height="1"></canvas><script>
(async () => {
  let out;
  try {
    const gl = document.querySelector('canvas').getContext('webgl2', {antialias: false});
    if (!gl) throw new Error('no webgl2 context');
    const shader = (type, text) => {
      const s = gl.createShader(type); gl.shaderSource(s, text); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    };
    const p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER, '#version 300 es\nin vec2 pos;\nvoid main() { gl_Position = vec4(pos, 0.0, 1.0); }'));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER, '#version 300 es\nprecision highp float;\nuniform uint u;\nout vec4 color;\nvoid main() { color = vec4(float(u) / 255.0, 0.5, 0.25, 1.0); }'));
    gl.bindAttribLocation(p, 0, 'pos');
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    gl.useProgram(p);
    gl.bindVertexArray(gl.createVertexArray());
    gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 3, -1, -1, 3]), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
    gl.uniform1ui(gl.getUniformLocation(p, 'u'), 200);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    const px = new Uint8Array(4);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    out = {version: gl.getParameter(gl.VERSION), pixel: Array.from(px), error: gl.getError()};
  } catch (e) {
    out = {fatal: String(e)};
  }
  await fetch('/done', {method: 'POST', body: JSON.stringify(out)});
})();
</script>"#;

#[test]
#[cfg_attr(
    portloss_no_firefox,
    ignore = "Firefox or Xvfb is not installed: bash scripts/setup.sh installs them"
)]
fn firefox_as_portloss_starts_it_gives_a_page_webgl_2() {
    // The replay page asks for the context its trace needs; this page, served from the trace
    // folder, asks for WebGL 2 itself.
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace");
    std::fs::create_dir_all(&trace).unwrap();
    std::fs::write(trace.join("probe.html"), WEBGL2_PROBE).unwrap();
    let server = Server::start(Some(&trace)).unwrap();
    let exe = firefox::locate(None).unwrap();
    let browser = Firefox::launch(&exe, &format!("{}trace/probe.html", server.origin())).unwrap();
    assert!(browser.display().starts_with(':'), "{}", browser.display());
    let done = loop {
        match server.next_event(Duration::from_secs(120)) {
            Some(Event::Done(json)) => break json,
            Some(_) => {}
            None => panic!("no answer from the page: {:?}", browser.stop()),
        }
    };
    let stderr = browser.stop();
    let done: serde_json::Value = serde_json::from_str(&done).unwrap();
    assert_eq!(
        done,
        serde_json::json!({"version": "WebGL 2.0", "pixel": [200, 128, 64, 255], "error": 0}),
        "{stderr:?}"
    );
    let messages = firefox::page_messages(&stderr, &server.origin());
    assert!(messages.warnings.is_empty(), "{:?}", messages.warnings);
}

/// `browser-check ARGS...`'s exit code and stderr.
fn refused(args: &[&str]) -> (Option<i32>, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .arg("browser-check")
        .args(args)
        .output()
        .unwrap();
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn a_missing_firefox_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let caps = dir.path().join("caps.json");
    let (code, stderr) = refused(&[
        "--browser",
        "firefox",
        "--firefox",
        "/nonexistent/firefox",
        "--caps",
        caps.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("--firefox /nonexistent/firefox: no such file"),
        "{stderr}"
    );
    assert!(!caps.exists());
}

#[test]
fn chromiums_flags_are_refused_with_firefox_and_firefoxs_with_chromium() {
    let (code, stderr) = refused(&[
        "--browser",
        "firefox",
        "--backend",
        "gles-egl",
        "--caps",
        "x.json",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("--backend gles-egl is Chromium's")
            && stderr.contains("leave --backend out"),
        "{stderr}"
    );
    let (code, stderr) = refused(&[
        "--browser",
        "firefox",
        "--chromium",
        "/usr/bin/chromium",
        "--caps",
        "x.json",
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--firefox PATH"), "{stderr}");
    let (code, stderr) = refused(&["--firefox", "/usr/bin/firefox-esr", "--caps", "x.json"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--browser firefox"), "{stderr}");
}
