//! The `portloss` command line: one file per subcommand, each owning its arguments, its
//! execution and its printing. No command's file imports another's; the flag groups and value
//! parsers they share are in [`args`], the work below them ([`crate::rig`], [`crate::measure`],
//! [`crate::output`]), which never uses this module or clap: a command turns its flags into the
//! library's plain option structs.

pub mod args;
pub mod bench;
pub mod browser_check;
pub mod check;
pub mod exec;
pub mod report;
pub mod run;
pub mod stiff;
pub mod sweep;
pub mod tess;
pub mod thesis;
pub mod tier;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "portloss",
    version,
    about = "Render one pipeline under desktop GL 4.5 and emulated WebGL 1, WebGL 2 and WebGPU profiles, and report what the port costs"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene under the profiles (gl4 and webgl1 by default; webgl2 and webgpu with
    /// --profile webgl2, webgpu or all) and write images, a side-by-side, run.json and
    /// report.html.
    // Boxed: the WebGL 1 and WebGL 2 tiers make it the largest variant by far.
    Run(Box<run::RunArgs>),
    /// Sweep an AO method's quality parameter under gl4 and webgl1 (webgl2, webgpu with their
    /// tier flags): sweep.csv and sweep.json, one row per configuration and profile, AO time
    /// against error with the Pareto front.
    Sweep(sweep::SweepArgs),
    /// PN tessellation accuracy against cost: one row per profile, mode and level.
    Tess(tess::TessArgs),
    /// Benchmarks: `bench tess` (CPU PN tessellation against the memory-write floor) and
    /// `bench ao` (per-pass times of SSAO, HBAO and HBAO+ under gl4 and webgl1, webgl2 and
    /// webgpu with their tier flags) and `bench truth` (the ground truth's rays/s against
    /// Embree's).
    Bench(bench::BenchArgs),
    /// Merge the folders of runs and sweeps into one HTML report (e.g. one run per tier).
    Report(report::ReportArgs),
    /// Validate shaders as a web page would: GLSL ES 1.00 (WebGL 1), GLSL ES 3.00 (--profile
    /// webgl2) or WGSL (.wgsl, WebGPU) (exit 1 if any is rejected).
    Check(check::CheckArgs),
    /// Replay a run's trace (`run --trace`) in headless Chromium and compare every pass with the
    /// emulator's (exit 1 on any WebGL error or warning, 2 when the page cannot run).
    BrowserCheck(browser_check::BrowserCheckArgs),
    /// Run the stiff-case catalogue (assets/stiff.toml) under every profile and tier, each
    /// case against its expectation (exit 1 if any breaks it).
    Stiff(stiff::StiffArgs),
    /// Reproduce the 2017 thesis' Chapter 5 (Suzanne with and without tessellation, Sibenik;
    /// SSAO, HBAO, HBAO+; gl4 and webgl1 desktop and min) into one report, thesis.html, with
    /// the thesis' figures and claims beside portloss's and the share of each of its faults.
    Thesis(thesis::ThesisArgs),
    /// Tier files: `tier import CAPS.json --out TIER.toml` makes one from a browser's WebGL 1
    /// capabilities (browser/replay.html?caps).
    Tier(tier::TierArgs),
    /// Run a native GLES 2 + EGL program with every GL ES call through the WebGL 1 gate of a
    /// tier: exec.json and report.html with its calls, the WebGL rules it breaks and the limits
    /// it queried (`portloss exec --tier min --frames 20 -- es2gears_x11`).
    Exec(exec::ExecArgs),
}

impl Command {
    /// Run the command, printing what it reports; the exit code on success.
    pub fn execute(self) -> Result<ExitCode> {
        match self {
            Command::Run(args) => run::execute(&args),
            Command::Sweep(args) => sweep::execute(&args),
            Command::Tess(args) => tess::execute(&args),
            Command::Bench(args) => bench::execute(&args),
            Command::Report(args) => report::execute(&args),
            Command::Check(args) => check::execute(&args),
            Command::BrowserCheck(args) => browser_check::execute(&args),
            Command::Stiff(args) => stiff::execute(&args),
            Command::Thesis(args) => thesis::execute(&args),
            Command::Tier(args) => tier::execute(&args),
            Command::Exec(args) => exec::execute(&args),
        }
    }
}
