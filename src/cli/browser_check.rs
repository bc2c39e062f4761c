//! `portloss browser-check RUN_DIR`: replay a run's trace (`run --trace`) in headless Chromium
//! or in Firefox (`--browser firefox`, under an Xvfb portloss starts) and compare each pass's
//! output with the emulator's; a table on stdout and `RUN_DIR/browser-check.json`. Exit 0: no
//! WebGL error or warning; 1: the browser reported some (gate defects); 2: the page could not
//! run. `--caps FILE` instead writes the browser's WebGL 1 capabilities (the page's `?caps`
//! JSON).

use crate::browser::chromium::Backend;
use crate::browser::compare::{ShadingFigures, ViewComparison};
use crate::browser::{
    self, Browser, BrowserOptions, CheckReport, Outcome, FLIP_MEAN_BAR, SHADING_FLIP_MEAN_BAR,
};
use crate::output::write_file_atomically;
use anyhow::{bail, Result};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, Clone, clap::Args)]
pub struct BrowserCheckArgs {
    /// A run's output folder holding a trace (`portloss run --trace --out RUN_DIR`).
    #[arg(required_unless_present = "caps")]
    pub run_dir: Option<PathBuf>,
    /// The browser that shows the page.
    #[arg(long, value_enum, default_value_t = BrowserArg::Chromium)]
    pub browser: BrowserArg,
    /// Chromium's executable (default: chromium, chromium-browser or google-chrome in PATH).
    #[arg(long, value_name = "PATH")]
    pub chromium: Option<PathBuf>,
    /// Firefox's executable (default: firefox-esr or firefox in PATH).
    #[arg(long, value_name = "PATH")]
    pub firefox: Option<PathBuf>,
    /// Chromium's WebGL backend (default swiftshader); Chromium's only: refused with
    /// --browser firefox.
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// Seconds the page may take before it counts as not running.
    #[arg(long, default_value_t = 300, value_name = "SECONDS")]
    pub timeout: u64,
    /// Print the check's report as JSON (as browser-check.json has it) instead of the table.
    #[arg(long, conflicts_with = "caps")]
    pub json: bool,
    /// Instead of a check: write the browser's WebGL 1 capabilities (replay.html?caps) to FILE.
    #[arg(long, value_name = "FILE", conflicts_with = "run_dir")]
    pub caps: Option<PathBuf>,
}

/// `--browser`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BrowserArg {
    /// Headless Chromium: WebGL by ANGLE, on the --backend
    Chromium,
    /// Firefox under an Xvfb portloss starts: Gecko's WebGL on the desktop GL driver (Mesa
    /// llvmpipe here)
    Firefox,
}

/// The browser options of `args`, refusing the other browser's flags.
fn options(args: &BrowserCheckArgs) -> Result<BrowserOptions> {
    let (browser, executable) = match args.browser {
        BrowserArg::Chromium => {
            if let Some(p) = &args.firefox {
                bail!(
                    "--firefox {} names Firefox's executable, and the browser is Chromium: add \
                     --browser firefox, or name Chromium's with --chromium PATH",
                    p.display()
                );
            }
            (
                Browser::Chromium(args.backend.unwrap_or(Backend::Swiftshader)),
                args.chromium.clone(),
            )
        }
        BrowserArg::Firefox => {
            if let Some(b) = args.backend {
                bail!(
                    "--backend {} is Chromium's (which of ANGLE's backends its WebGL runs on); \
                     Firefox has none — its WebGL draws with the desktop GL driver under Xvfb — \
                     so leave --backend out with --browser firefox",
                    b.name()
                );
            }
            if let Some(p) = &args.chromium {
                bail!(
                    "--chromium {} names Chromium's executable, and the browser is Firefox: \
                     name Firefox's with --firefox PATH",
                    p.display()
                );
            }
            (Browser::Firefox, args.firefox.clone())
        }
    };
    Ok(BrowserOptions {
        browser,
        executable,
        timeout: Duration::from_secs(args.timeout),
    })
}

pub fn execute(args: &BrowserCheckArgs) -> Result<ExitCode> {
    let opts = options(args)?;
    if let Some(file) = &args.caps {
        let (json, info) = browser::capabilities(&opts)?;
        write_file_atomically(file, json.as_bytes())?;
        println!("wrote {} ({})", file.display(), browser_words(&info));
        return Ok(ExitCode::SUCCESS);
    }
    let run_dir = args
        .run_dir
        .as_ref()
        .expect("clap requires RUN_DIR without --caps");
    let report = browser::check(run_dir, &opts)?;
    let json = serde_json::to_string_pretty(&report)?;
    let out = run_dir.join("browser-check.json");
    write_file_atomically(&out, json.as_bytes())?;
    if args.json {
        println!("{json}");
        eprintln!("portloss: wrote {}", out.display());
    } else {
        print_report(&report);
        println!("wrote {}", out.display());
    }
    Ok(match &report.outcome {
        Outcome::NoWebglErrors => ExitCode::SUCCESS,
        Outcome::WebglErrors => ExitCode::from(1),
        Outcome::PageCouldNotRun { .. } => ExitCode::from(2),
    })
}

/// `Chromium 156.0… (backend swiftshader)` or `Mozilla Firefox 153.9.0esr (under Xvfb)`.
fn browser_words(info: &browser::BrowserInfo) -> String {
    match info.backend {
        Some(b) => format!("{}, backend {}", info.browser_version, b.name()),
        None => format!("{}, under Xvfb", info.browser_version),
    }
}

fn renderer(report: &CheckReport) -> String {
    let c = &report.context;
    c.get("UNMASKED_RENDERER_WEBGL")
        .and_then(|v| v.as_str())
        .or_else(|| c.get("RENDERER").and_then(|v| v.as_str()))
        .unwrap_or("(no context)")
        .to_string()
}

fn figures(f: &ViewComparison) -> String {
    format!(
        "{:<15} {:>9.5} {:>9.5} {:>10.3e} {:>5}/{}",
        f.view.name(),
        f.flip_mean,
        f.flip_p99,
        f.max_abs,
        f.nonfinite_emulator,
        f.nonfinite_browser
    )
}

/// Coverage apart from shading: the surface differences and what they reach (count, share),
/// then the figures over the other pixels.
fn coverage_figures(f: &ViewComparison) -> Option<String> {
    let c = f.coverage.as_ref()?;
    let shading = |s: &Option<ShadingFigures>| match s {
        Some(s) => format!(
            "{:>7} {:>9.5} {:>9.5} {:>10.3e}",
            s.pixels, s.flip_mean, s.flip_p99, s.max_abs
        ),
        None => format!("{:>7} {:>9} {:>9} {:>10}", 0, "-", "-", "-"),
    };
    Some(format!(
        "{:<15} {:>6} {:>6.2}% {:>7} {:>6.2}% | {} | {}",
        f.view.name(),
        c.surfaces_differ,
        100.0 * c.surfaces_differ_share,
        c.reached,
        100.0 * c.reached_share,
        shading(&c.outside_reach),
        shading(&c.shading)
    ))
}

fn print_report(report: &CheckReport) {
    println!(
        "browser-check {} ({} trace, tier {}) in {}: {}",
        report.run,
        report.webgl.profile(),
        report.tier,
        browser_words(&report.browser),
        renderer(report)
    );
    if let Outcome::PageCouldNotRun { reason } = &report.outcome {
        println!("THE PAGE COULD NOT RUN: {reason}");
        for line in &report.stderr_tail {
            println!("  {}: {line}", report.browser.browser);
        }
        return;
    }
    let count = |n: usize, what: &str| match n {
        0 => format!("no {what}"),
        1 => format!("1 {what}"),
        n => format!("{n} {what}s"),
    };
    println!(
        "replayed {} of {} calls: {}, {}, {}",
        report.calls_replayed,
        report.calls_in_trace,
        count(report.webgl_errors.len(), "WebGL error"),
        count(report.failures.len(), "failed call"),
        count(report.console.len(), "console warning")
    );
    for note in &report.notes {
        println!("note: {note}");
    }
    for note in &report.console_notes {
        println!("  (console note, from the replay's own machinery, not a failure: {note})");
    }
    println!();
    println!(
        "{:<26} {:>3} {:<15} {:>9} {:>9} {:>10} {:>7}",
        "pass", "out", "view", "FLIP mean", "FLIP p99", "max abs", "NaN e/b"
    );
    for row in &report.passes {
        let label = row.label();
        match (&row.figures, &row.missing) {
            (Some(f), _) => println!("{label:<26} {:>3} {}", row.output, figures(f)),
            (None, Some(why)) => println!("{label:<26} {:>3} {why}", row.output),
            (None, None) => {}
        }
    }
    if let Some(f) = &report.final_image {
        println!(
            "{:<26} {:>3} {}",
            format!("final ({})", report.final_png()),
            "",
            figures(f)
        );
    }
    let split: Vec<(String, String)> = report
        .passes
        .iter()
        .filter_map(|r| Some((r.label(), r.output, r.figures.as_ref()?)))
        .map(|(label, k, f)| (format!("{label:<26} {k:>3}"), f))
        .chain(report.final_image.iter().map(|f| {
            (
                format!(
                    "{:<26} {:>3}",
                    format!("final ({})", report.final_png()),
                    ""
                ),
                f,
            )
        }))
        .filter_map(|(head, f)| Some((head, coverage_figures(f)?)))
        .collect();
    if !split.is_empty() {
        println!(
            "\ncoverage apart from shading: pixels where the G-buffers show different surfaces \
             (depth or normal beyond one pixel's change), those the pass reaches from them \
             (its footprint); the replay's figures outside the reach; the pass's own shading \
             (on the emulator's inputs, over the pixels it draws alike)"
        );
        let figures = ["pixels", "FLIP mean", "FLIP p99", "max abs"];
        println!(
            "{:<26} {:>3} {:<15} {:>6} {:>7} {:>7} {:>7} | {:>7} {:>9} {:>9} {:>10} | {:>7} {:>9} \
             {:>9} {:>10}",
            "pass",
            "out",
            "view",
            "differ",
            "share",
            "reached",
            "share",
            figures[0],
            figures[1],
            figures[2],
            figures[3],
            figures[0],
            figures[1],
            figures[2],
            figures[3],
        );
        println!(
            "{:<26} {:>3} {:<15} {:>31} | {:^39} | {:^39}",
            "", "", "", "", "outside the reach", "own shading (the bar)"
        );
        for (head, line) in &split {
            println!("{head} {line}");
        }
    }
    let over = report.over_bar();
    if over.is_empty() {
        println!(
            "\nevery pass within shading FLIP mean {SHADING_FLIP_MEAN_BAR} (whole images without \
             a G-buffer: FLIP mean {FLIP_MEAN_BAR})"
        );
    } else {
        let names: Vec<String> = over
            .iter()
            .map(|r| {
                format!(
                    "{} {}",
                    r.label(),
                    r.figures.as_ref().map(|f| f.view.name()).unwrap_or("")
                )
            })
            .collect();
        println!(
            "\nover shading FLIP mean {SHADING_FLIP_MEAN_BAR} (whole images without a G-buffer: \
             FLIP mean {FLIP_MEAN_BAR}): {}",
            names.join(", ")
        );
    }
    if report.outcome == Outcome::WebglErrors {
        println!("\nTHE BROWSER REPORTED WEBGL ERRORS OR WARNINGS (each a gate defect):");
        for e in &report.webgl_errors {
            println!("  call {} {}: {}", e.i, e.call, e.error);
        }
        for f in &report.failures {
            println!("  call {} {}: {}", f.i, f.call, f.message);
        }
        for c in &report.console {
            println!("  console: {c}");
        }
    }
}
