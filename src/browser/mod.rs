//! Replaying a run's trace in a real browser (`portloss browser-check`) and reading a browser's
//! WebGL 1 capabilities (`browser-check --caps`), in Chromium or Firefox.
//!
//! [`server`] serves the page kept in `browser/` and the trace folder on 127.0.0.1 and receives
//! the page's results (any browser can use it); [`chromium`] starts headless Chromium on it and
//! [`firefox`] Firefox under an Xvfb of its own, each kept off the network, collecting what the
//! browser logs about the page; [`process`] holds what both need of their processes;
//! [`compare`] compares each pass output the browser read back with the emulator's read-back
//! stored in the trace, apart from coverage: [`coverage`] finds the pixels the two G-buffers show
//! different surfaces at and what they reach in each pass, and a second replay with every output
//! set to the emulator's read-back (`&inputs=emulator`) gives each pass's own shading.

pub mod chromium;
pub mod compare;
pub mod coverage;
pub mod firefox;
pub mod process;
pub mod server;

use crate::measure::coverage::Mask;
use crate::output::StagedDir;
use crate::rig::run_folder::TRACE_DIR;
use crate::scene::PassId;
use crate::webgl1::trace::{TraceFile, WebglVersion};
use anyhow::{Context, Result};
use chromium::Backend;
use compare::ViewComparison;
use serde::{Deserialize, Serialize};
use server::{Event, Server};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// portloss's bar for agreeing images: FLIP mean at most this. `browser-check` judges a whole
/// image by it only where it cannot tell coverage apart (no G-buffer of the frame).
pub const FLIP_MEAN_BAR: f64 = 0.01;

/// Which browser shows the page.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Browser {
    /// Headless Chromium, whose WebGL is ANGLE, on one of ANGLE's backends.
    Chromium(Backend),
    /// Firefox, whose WebGL is Gecko's on the desktop GL driver, under an Xvfb of portloss's own.
    Firefox,
}

impl Browser {
    /// `chromium` or `firefox`.
    pub fn name(self) -> &'static str {
        match self {
            Browser::Chromium(_) => "chromium",
            Browser::Firefox => "firefox",
        }
    }

    /// The folder of its read-backs below `browser/`: Chromium's backend, or `firefox`.
    pub fn label(self) -> &'static str {
        match self {
            Browser::Chromium(backend) => backend.name(),
            Browser::Firefox => "firefox",
        }
    }

    /// Chromium's ANGLE backend; None for Firefox, which has none.
    pub fn backend(self) -> Option<Backend> {
        match self {
            Browser::Chromium(backend) => Some(backend),
            Browser::Firefox => None,
        }
    }

    /// Whether its WebGL draws with this machine's GL driver, so that what it computes is that
    /// driver's as much as the browser's (SwiftShader is Chromium's own).
    pub fn on_the_gl_driver(self) -> bool {
        matches!(self, Browser::Chromium(Backend::GlesEgl) | Browser::Firefox)
    }
}

/// `browser-check`'s bar for a pass's shading: FLIP mean over the pixels no coverage difference
/// reaches at most this. Coverage differences are reported as a count and a share, not judged.
pub const SHADING_FLIP_MEAN_BAR: f64 = 0.001;

/// How to run the browser.
#[derive(Debug, Clone)]
pub struct BrowserOptions {
    pub browser: Browser,
    /// The browser's executable; None: looked up in PATH ([`chromium::locate`],
    /// [`firefox::locate`]).
    pub executable: Option<PathBuf>,
    /// How long the page may take before it counts as not running.
    pub timeout: Duration,
}

/// The browser as started, for the report.
#[derive(Debug, Clone, Serialize)]
pub struct BrowserInfo {
    /// `chromium` or `firefox`.
    pub browser: &'static str,
    /// What `EXECUTABLE --version` printed (e.g. `Mozilla Firefox 153.9.0esr`).
    pub browser_version: String,
    pub executable: String,
    /// Chromium's ANGLE backend; absent for Firefox.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backend: Option<Backend>,
}

/// What a browser logged about the page.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct PageMessages {
    /// Its console lines about the page (the page itself logs nothing, so each is the browser
    /// speaking about it: WebGL's warnings, deprecations, GL errors ...): each one a defect.
    pub warnings: Vec<String>,
    /// What is caused by the replay's own machinery, not by the trace's calls (Chromium's GL
    /// driver performance notes about the read-backs, Firefox's notice about the extension the
    /// page's context description uses): listed, failing nothing.
    pub notes: Vec<String>,
}

/// A started browser showing the page.
enum Running {
    Chromium(chromium::Chromium),
    Firefox(firefox::Firefox),
}

impl Running {
    fn exited(&mut self) -> Option<std::process::ExitStatus> {
        match self {
            Running::Chromium(b) => b.exited(),
            Running::Firefox(b) => b.exited(),
        }
    }

    /// Stop it and return everything it wrote to stderr.
    fn stop(self) -> Vec<String> {
        match self {
            Running::Chromium(b) => b.stop(),
            Running::Firefox(b) => b.stop(),
        }
    }
}

/// Find the browser of `opts`, read its version and start it on `server`'s page with `query`.
fn launch(opts: &BrowserOptions, server: &Server, query: &str) -> Result<(Running, BrowserInfo)> {
    let exe = match opts.browser {
        Browser::Chromium(_) => chromium::locate(opts.executable.as_deref())?,
        Browser::Firefox => firefox::locate(opts.executable.as_deref())?,
    };
    let info = BrowserInfo {
        browser: opts.browser.name(),
        browser_version: process::version(&exe)?,
        executable: exe.display().to_string(),
        backend: opts.browser.backend(),
    };
    let url = server.page_url(query);
    let running = match opts.browser {
        Browser::Chromium(backend) => {
            Running::Chromium(chromium::Chromium::launch(&exe, backend, &url)?)
        }
        Browser::Firefox => Running::Firefox(firefox::Firefox::launch(&exe, &url)?),
    };
    Ok((running, info))
}

/// What `browser` wrote to stderr about the page served from `server`.
fn page_messages(browser: Browser, server: &Server, stderr: &[String]) -> PageMessages {
    match browser {
        Browser::Chromium(_) => chromium::page_messages(stderr),
        Browser::Firefox => firefox::page_messages(stderr, &server.origin()),
    }
}

/// A `getError` the browser reported after call `i`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WebglError {
    pub i: usize,
    #[serde(rename = "fn")]
    pub call: String,
    pub error: String,
}

/// A call the browser refused in another way (compile or link failure, an inactive uniform, an
/// incomplete framebuffer, an extension it lacks, an exception), or a call the page could not
/// read from the trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    pub i: usize,
    #[serde(rename = "fn")]
    pub call: String,
    pub message: String,
}

/// What the page POSTs to `done`.
#[derive(Debug, Default, Deserialize)]
struct PageSummary {
    #[serde(default)]
    fatal: Option<String>,
    #[serde(default)]
    context: serde_json::Value,
    #[serde(default)]
    calls: usize,
    #[serde(default)]
    webgl_errors: Vec<WebglError>,
    #[serde(default)]
    failures: Vec<Failure>,
}

/// One view of one pass output, browser against emulator.
#[derive(Debug, Clone, Serialize)]
pub struct PassRow {
    /// The mark's place among the marks, and its call index in the trace.
    pub mark: usize,
    pub i: usize,
    pub pass: PassId,
    pub section: Option<String>,
    pub output: usize,
    #[serde(flatten)]
    pub figures: Option<ViewComparison>,
    /// Why there are no figures (the browser sent no read-back for this output).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing: Option<String>,
}

impl PassRow {
    /// `pass (section)`, e.g. `blur (hbao)`.
    pub fn label(&self) -> String {
        match &self.section {
            Some(s) if s != self.pass.name() => format!("{} ({s})", self.pass),
            _ => self.pass.name().to_string(),
        }
    }
}

/// How the check ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "kebab-case")]
pub enum Outcome {
    /// The page replayed the trace and the browser reported no WebGL error or warning.
    NoWebglErrors,
    /// The browser reported WebGL errors, failed calls or console warnings: gate defects.
    WebglErrors,
    /// The page could not run the replay; `reason` says why.
    PageCouldNotRun { reason: String },
}

/// `browser-check.json`.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    pub run: String,
    pub trace: String,
    /// The context the trace replays in (webgl1 or webgl2).
    pub webgl: WebglVersion,
    pub tier: String,
    /// Which browser, its version and executable, and Chromium's backend.
    #[serde(flatten)]
    pub browser: BrowserInfo,
    #[serde(flatten)]
    pub outcome: Outcome,
    /// The browser's WebGL context (VERSION, RENDERER, ...), as the page read it.
    pub context: serde_json::Value,
    pub calls_in_trace: usize,
    pub calls_replayed: usize,
    pub webgl_errors: Vec<WebglError>,
    pub failures: Vec<Failure>,
    /// What the browser logged about the page (Chromium: its console and GL errors; Firefox:
    /// the JavaScript warnings and errors it writes to stderr, WebGL's among them): each a
    /// defect.
    pub console: Vec<String>,
    /// What it logged that the replay's own machinery causes ([`PageMessages::notes`]).
    pub console_notes: Vec<String>,
    pub flip_mean_bar: f64,
    pub shading_flip_mean_bar: f64,
    /// What to keep in mind reading the figures (the browser has fragment highp and the tier
    /// has not; the browser draws with this machine's GL driver).
    pub notes: Vec<String>,
    pub passes: Vec<PassRow>,
    /// The browser's final image (the first composite, or the shade pass) against the run's
    /// final image of the traced profile ([`CheckReport::final_png`]).
    pub final_image: Option<ViewComparison>,
    /// Where the browser's read-backs are (`browser/<label>/`, [`Browser::label`], named as the
    /// references).
    pub read_backs: Option<String>,
    /// The last lines the browser wrote to stderr, when the page could not run.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stderr_tail: Vec<String>,
}

impl CheckReport {
    /// The run's final image of the traced profile, relative to the run folder.
    pub fn final_png(&self) -> String {
        final_png(self.webgl)
    }

    /// Rows over their bar ([`ViewComparison::over_bar`]).
    pub fn over_bar(&self) -> Vec<&PassRow> {
        self.passes
            .iter()
            .filter(|r| r.figures.as_ref().is_some_and(ViewComparison::over_bar))
            .collect()
    }
}

/// Replay `run_dir`'s trace in the browser and compare every pass output.
pub fn check(run_dir: &Path, opts: &BrowserOptions) -> Result<CheckReport> {
    let trace_dir = run_dir.join(TRACE_DIR);
    if !trace_dir.join("trace.json").is_file() {
        anyhow::bail!(
            "{}: no trace (trace/trace.json): make one with `portloss run --trace --out {}`",
            run_dir.display(),
            run_dir.display()
        );
    }
    let trace = TraceFile::read(&trace_dir)?;
    let server = Server::start(Some(&trace_dir))?;
    let replay = |query: &str| -> Result<_> {
        let (browser, info) = launch(
            opts,
            &server,
            &format!("trace={TRACE_DIR}/trace.json&report{query}"),
        )?;
        let (done, results, stderr) = collect(&server, browser, &info, opts.timeout);
        Ok((done, results, stderr, info))
    };
    let (done, results, stderr, info) = replay("")?;
    let messages = page_messages(opts.browser, &server, &stderr);
    let mut report = CheckReport {
        run: run_dir.display().to_string(),
        trace: trace_dir.join("trace.json").display().to_string(),
        webgl: trace.webgl,
        tier: trace.tier.clone(),
        browser: info,
        outcome: Outcome::NoWebglErrors,
        context: serde_json::Value::Null,
        calls_in_trace: trace.calls.len(),
        calls_replayed: 0,
        webgl_errors: vec![],
        failures: vec![],
        console: messages.warnings,
        console_notes: messages.notes,
        flip_mean_bar: FLIP_MEAN_BAR,
        shading_flip_mean_bar: SHADING_FLIP_MEAN_BAR,
        notes: vec![],
        passes: vec![],
        final_image: None,
        read_backs: None,
        stderr_tail: vec![],
    };
    let summary = match done {
        Err(reason) => None.ok_or(reason),
        Ok(json) => match serde_json::from_str::<PageSummary>(&json) {
            Ok(PageSummary {
                fatal: Some(reason),
                ..
            }) => Err(reason),
            Ok(s) => Ok(s),
            Err(e) => Err(format!("the page's summary is not what it should be: {e}")),
        },
    };
    let summary = match summary {
        Ok(s) => s,
        Err(reason) => {
            report.outcome = Outcome::PageCouldNotRun { reason };
            report.stderr_tail = stderr.iter().rev().take(30).rev().cloned().collect();
            return Ok(report);
        }
    };
    let browser_highp = summary
        .context
        .get("fragment_highp")
        .and_then(|v| v.as_bool());
    if browser_highp == Some(true) && !trace.fragment_precision_high {
        report.notes.push(format!(
            "this browser gives fragment shaders highp and tier `{}` does not: shaders that choose \
             their precision by GL_FRAGMENT_PRECISION_HIGH (all of portloss's) ran at highp here \
             and at mediump in the emulator, so the images differ by that precision too",
            trace.tier
        ));
    }
    if opts.browser.on_the_gl_driver() {
        let renderer = ["UNMASKED_RENDERER_WEBGL", "RENDERER"]
            .iter()
            .find_map(|k| summary.context.get(*k).and_then(|v| v.as_str()))
            .unwrap_or("a renderer the page could not name");
        report.notes.push(format!(
            "{} draws with this machine's GL driver ({renderer}): what it computes is that \
             driver's as much as the browser's, so these figures hold for this driver",
            match opts.browser {
                Browser::Firefox => "Firefox",
                Browser::Chromium(_) => "Chromium's ANGLE on gles-egl",
            }
        ));
    }
    report.context = summary.context;
    report.calls_replayed = summary.calls;
    report.webgl_errors = summary.webgl_errors;
    report.failures = summary.failures;
    // Again with every pass on the emulator's inputs: what each pass differs by then is its own.
    let (own_done, own_results, _, _) = replay("&inputs=emulator")?;
    let own = match own_done.map(|json| serde_json::from_str::<PageSummary>(&json)) {
        Ok(Ok(s)) if s.fatal.is_none() && s.webgl_errors.is_empty() && s.failures.is_empty() => {
            Some(own_results)
        }
        other => {
            let why = match other {
                Err(reason) => reason,
                Ok(Ok(PageSummary {
                    fatal: Some(reason),
                    ..
                })) => reason,
                Ok(Ok(s)) => format!(
                    "{} WebGL errors, {} failed calls (first: {:?})",
                    s.webgl_errors.len(),
                    s.failures.len(),
                    s.failures.first().map(|f| &f.message)
                ),
                Ok(Err(e)) => format!("its summary is not what it should be: {e}"),
            };
            report.notes.push(format!(
                "the replay on the emulator's inputs did not run through ({why}): no shading \
                 figures of the passes' own"
            ));
            None
        }
    };
    let (passes, reach) = compare_passes(&trace_dir, &trace, &results, own.as_ref())?;
    report.passes = passes;
    report.final_image = compare_final(run_dir, &trace, &results, own.as_ref(), &reach)?;
    report.read_backs = Some(write_read_backs(run_dir, opts.browser, &trace, &results)?);
    if !(report.webgl_errors.is_empty() && report.failures.is_empty() && report.console.is_empty())
    {
        report.outcome = Outcome::WebglErrors;
    }
    Ok(report)
}

type Results = HashMap<(usize, usize), Vec<u8>>;

/// Wait for the page: its read-backs, then its summary (or why none came), then stop the
/// browser.
fn collect(
    server: &Server,
    mut browser: Running,
    info: &BrowserInfo,
    timeout: Duration,
) -> (Result<String, String>, Results, Vec<String>) {
    let start = Instant::now();
    let mut results = HashMap::new();
    let done = loop {
        match server.next_event(Duration::from_millis(200)) {
            Some(Event::Result {
                mark,
                output,
                bytes,
            }) => {
                results.insert((mark, output), bytes);
            }
            Some(Event::Done(json)) => break Ok(json),
            Some(Event::Caps(_)) => {}
            None => {
                if let Some(status) = browser.exited() {
                    break Err(format!(
                        "{} exited ({status}) before the page finished",
                        info.browser_version
                    ));
                }
                if start.elapsed() > timeout {
                    break Err(format!(
                        "no result from the page after {} s (--timeout)",
                        timeout.as_secs()
                    ));
                }
            }
        }
    };
    (done, results, browser.stop())
}

/// Per mark: the frame's surface differences and what they reach in the mark's output.
type Reach = Vec<Option<(Mask, Mask)>>;

/// The rows, and what [`frame_coverage`] found; `own`: the read-backs of the replay on the
/// emulator's inputs.
fn compare_passes(
    trace_dir: &Path,
    trace: &TraceFile,
    results: &Results,
    own: Option<&Results>,
) -> Result<(Vec<PassRow>, Reach)> {
    // Every output as the emulator and the browser read it back (or why the browser's is not
    // there), then the frame's coverage, then the figures.
    let marks: Vec<_> = trace.marks().collect();
    let mut decoded = Vec::with_capacity(marks.len());
    for (mark, (_, _, _, outputs)) in marks.iter().enumerate() {
        let mut per_output = Vec::with_capacity(outputs.len());
        for (k, out) in outputs.iter().enumerate() {
            let reference_file = trace_dir.join(&out.reference);
            let reference = std::fs::read(&reference_file)
                .with_context(|| format!("cannot read {}", reference_file.display()))?;
            let reference = compare::decode(&reference, out.ty, out.width, out.height)
                .with_context(|| reference_file.display().to_string())?;
            let browser = match results.get(&(mark, k)) {
                None => Err("the browser sent no read-back (see the failures)".to_string()),
                Some(bytes) => compare::decode(bytes, out.ty, out.width, out.height)
                    .map_err(|e| format!("the browser's read-back: {e}")),
            };
            per_output.push((reference, browser));
        }
        decoded.push(per_output);
    }
    let reach = frame_coverage(trace_dir, trace, &decoded)?;
    let mut rows = Vec::new();
    for (mark, (i, pass, section, outputs)) in marks.iter().enumerate() {
        for (k, out) in outputs.iter().enumerate() {
            let row = |figures, missing| PassRow {
                mark,
                i: *i,
                pass: **pass,
                section: section.map(str::to_string),
                output: k,
                figures,
                missing,
            };
            let (reference, browser) = &decoded[mark][k];
            let browser = match browser {
                Ok(b) => b,
                Err(why) => {
                    rows.push(row(None, Some(why.clone())));
                    continue;
                }
            };
            let own = own
                .and_then(|o| o.get(&(mark, k)))
                .map(|bytes| compare::decode(bytes, out.ty, out.width, out.height))
                .transpose()
                .context("the read-back of the replay on the emulator's inputs")?;
            let none = Mask::empty(out.width, out.height);
            let coverage = reach[mark]
                .as_ref()
                .map(|(differ, reached)| compare::CoverageInput {
                    differ,
                    reached,
                    // The full-screen passes draw every pixel in both: on equal inputs they
                    // cover alike.
                    own: own.as_deref().map(|o| {
                        (
                            o,
                            if **pass == PassId::Geometry {
                                differ
                            } else {
                                &none
                            },
                        )
                    }),
                });
            for view in compare::views(**pass, k, out.ty) {
                let figures = compare::compare_view(
                    view, out.width, out.height, reference, browser, coverage,
                )?;
                rows.push(row(Some(figures), None));
            }
        }
    }
    Ok((rows, reach))
}

/// Per mark and output: the emulator's read-back, the browser's or why there is none.
type Decoded = Vec<Vec<(Vec<f32>, std::result::Result<Vec<f32>, String>)>>;

/// Per mark: the frame's surface differences and the pixels they reach in that pass's output
/// (None before a geometry mark, or when the browser's G-buffer is missing). A pass reads what
/// reached its inputs: the G-buffer's differences for the passes that read the G-buffer alone
/// (geometry, linearize-depth, shade), else what reached the pass before it (an AO pass reads
/// the linearized depth, the blur that AO, the composite the blurred AO and the G-buffer).
fn frame_coverage(trace_dir: &Path, trace: &TraceFile, decoded: &Decoded) -> Result<Reach> {
    let settings = coverage::pass_settings(trace_dir, trace)?;
    let mut out = Vec::with_capacity(decoded.len());
    // The frame's differences and the emulator's depth; what reached the previous pass.
    let mut frame: Option<(Mask, Vec<f32>)> = None;
    let mut previous: Option<Mask> = None;
    for (mark, (i, pass, _, outputs)) in trace.marks().enumerate() {
        if *pass == PassId::Geometry {
            frame = None;
            previous = None;
            let browser: Option<Vec<&[f32]>> = decoded[mark]
                .iter()
                .map(|(_, b)| b.as_ref().ok().map(Vec::as_slice))
                .collect();
            if let (Some(browser), Some(first)) = (browser, outputs.first()) {
                let reference: Vec<&[f32]> =
                    decoded[mark].iter().map(|(r, _)| r.as_slice()).collect();
                let float = first.ty == glow::FLOAT;
                let far = if float {
                    1.0
                } else {
                    settings[mark]
                        .uniform_f32("uFar")
                        .with_context(|| format!("the trace's geometry pass at call {i}"))?
                };
                frame = Some(coverage::surfaces_differ(
                    first.width,
                    first.height,
                    &reference,
                    &browser,
                    float,
                    far,
                )?);
            }
        }
        let Some((differ, depth)) = &frame else {
            out.push(None);
            continue;
        };
        let input = match (pass, &previous) {
            (PassId::Geometry | PassId::LinearizeDepth | PassId::Shade, _) | (_, None) => differ,
            (_, Some(p)) => p,
        };
        let reached = coverage::footprint(*pass, &settings[mark], i)?.reach(input, depth)?;
        previous = Some(reached.clone());
        out.push(Some((differ.clone(), reached)));
    }
    Ok(out)
}

/// Keep the browser's read-backs as `run_dir/browser/<label>/` ([`Browser::label`]), each under
/// its reference's file name (`MMM-K.bin`), replacing that folder whole.
fn write_read_backs(
    run_dir: &Path,
    browser: Browser,
    trace: &TraceFile,
    results: &Results,
) -> Result<String> {
    let rel = format!("browser/{}", browser.label());
    let staged = StagedDir::new(&run_dir.join(&rel))?;
    for (mark, (_, _, _, outputs)) in trace.marks().enumerate() {
        for (k, out) in outputs.iter().enumerate() {
            if let Some(bytes) = results.get(&(mark, k)) {
                let name = Path::new(&out.reference)
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| format!("{mark:03}-{k}.bin"));
                staged.write(&name, bytes)?;
            }
        }
    }
    staged.commit()?;
    Ok(rel)
}

/// The run's final image of the profile a `webgl` trace is of (`webgl2/final.png`).
fn final_png(webgl: WebglVersion) -> String {
    format!("{}/final.png", webgl.profile().name())
}

/// The browser's final image against the run's final image of the traced profile: the output
/// of the first composite mark (AO scenes end in the composite of their first method) or of the
/// shade mark.
fn compare_final(
    run_dir: &Path,
    trace: &TraceFile,
    results: &Results,
    own: Option<&Results>,
    reach: &[Option<(Mask, Mask)>],
) -> Result<Option<ViewComparison>> {
    let png = run_dir.join(final_png(trace.webgl));
    let Some((mark, out)) = trace
        .marks()
        .enumerate()
        .find(|(_, (_, pass, _, _))| matches!(pass, PassId::Composite | PassId::Shade))
        .and_then(|(m, (_, _, _, outputs))| outputs.first().map(|o| (m, o)))
    else {
        return Ok(None);
    };
    let (Ok(bytes), Some(browser)) = (std::fs::read(&png), results.get(&(mark, 0))) else {
        return Ok(None);
    };
    let image = image::load_from_memory(&bytes)
        .with_context(|| format!("{}: not a PNG", png.display()))?
        .to_rgba8();
    if (image.width(), image.height()) != (out.width, out.height) {
        anyhow::bail!(
            "{} is {}x{}, the trace's final target {}x{}",
            png.display(),
            image.width(),
            image.height(),
            out.width,
            out.height
        );
    }
    // The PNG is top-down; read-backs are bottom-up.
    let row = out.width as usize * 4;
    let reference: Vec<f32> = image
        .as_raw()
        .chunks_exact(row)
        .rev()
        .flatten()
        .map(|&b| b as f32 / 255.0)
        .collect();
    let browser = compare::decode(browser, out.ty, out.width, out.height)?;
    let own = own
        .and_then(|o| o.get(&(mark, 0)))
        .map(|bytes| compare::decode(bytes, out.ty, out.width, out.height))
        .transpose()?;
    let none = Mask::empty(out.width, out.height);
    Ok(Some(compare::compare_view(
        compare::View::Color,
        out.width,
        out.height,
        &reference,
        &browser,
        reach[mark]
            .as_ref()
            .map(|(differ, reached)| compare::CoverageInput {
                differ,
                reached,
                own: own.as_deref().map(|o| (o, &none)),
            }),
    )?))
}

/// This browser's WebGL 1 capabilities as the page reports them (`replay.html?caps`), as JSON,
/// and the browser that reported them.
pub fn capabilities(opts: &BrowserOptions) -> Result<(String, BrowserInfo)> {
    let server = Server::start(None)?;
    let (mut browser, info) = launch(opts, &server, "caps&report")?;
    let start = Instant::now();
    loop {
        match server.next_event(Duration::from_millis(200)) {
            Some(Event::Caps(json)) => {
                browser.stop();
                return Ok((json, info));
            }
            Some(Event::Done(json)) => {
                let stderr = browser.stop();
                anyhow::bail!(
                    "the capability page could not run: {json}\n{}",
                    stderr.join("\n")
                );
            }
            Some(Event::Result { .. }) => {}
            None => {
                if let Some(status) = browser.exited() {
                    anyhow::bail!(
                        "{} exited ({status}) before the page answered",
                        info.browser_version
                    );
                }
                if start.elapsed() > opts.timeout {
                    anyhow::bail!(
                        "no answer from the capability page after {} s",
                        opts.timeout.as_secs()
                    );
                }
            }
        }
    }
}
