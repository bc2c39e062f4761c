//! `portloss report DIR... [--out FILE.html]`: one HTML page from the folders of several runs
//! and sweeps (e.g. one run per tier), scene by scene, written atomically. Each run already has
//! its own (`report.html` in its folder); this merges them.

use crate::output::write_file_atomically;
use crate::report;
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Folders written by `portloss run` (run.json) or `portloss sweep` (sweep.json).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The page to write (self-contained: images inline, each linking its full-resolution PNG
    /// in its folder, relative to the page; no network).
    #[arg(long, value_name = "FILE.html", default_value = "portloss-report.html")]
    pub out: PathBuf,
}

pub fn execute(args: &ReportArgs) -> Result<ExitCode> {
    let inputs = args
        .dirs
        .iter()
        .map(|d| report::load(d))
        .collect::<Result<Vec<_>>>()?;
    let html = report::render(&inputs, &args.out)?;
    write_file_atomically(&args.out, html.as_bytes())?;
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
