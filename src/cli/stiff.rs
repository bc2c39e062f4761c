//! `portloss stiff`: the stiff-case catalogue ([`crate::stiff`]) under every profile and tier,
//! one row per case, profile and tier; exit 1 when any case breaks its expectation.

use crate::output::StagedDir;
use crate::rig::Progress;
use crate::stiff::catalogue::Catalogue;
use crate::stiff::{run_cases, StiffRecord, StiffRow, STIFF_FORMAT, STIFF_JSON};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct StiffArgs {
    /// Only the cases that draw this built-in scene or stiff mesh (e.g. blob, sliver).
    #[arg(long)]
    pub scene: Option<String>,
    /// Only these tiers of the web profiles, by name (repeatable; default: each case's tiers):
    /// `min` keeps webgl1's min, `desktop` webgl1's and webgl2's, `default` webgpu's.
    #[arg(long = "tier")]
    pub tier: Vec<String>,
    /// A catalogue file instead of the built-in assets/stiff.toml.
    #[arg(long, value_name = "FILE")]
    pub catalogue: Option<PathBuf>,
    /// Also write the rows as DIR/stiff.json (the folder replaced whole), for `portloss report`:
    /// the report shows a scene's rows beside its runs.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Print the rows as a JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn execute(args: &StiffArgs) -> Result<ExitCode> {
    let catalogue = match &args.catalogue {
        Some(path) => Catalogue::from_file(path)?,
        None => Catalogue::built_in()?,
    };
    let cases: Vec<_> = catalogue
        .cases
        .iter()
        .filter(|c| args.scene.as_deref().is_none_or(|s| c.source.name() == s))
        .cloned()
        .collect();
    if cases.is_empty() {
        bail!(
            "stiff catalogue {}: no case draws `{}`",
            catalogue.label,
            args.scene.as_deref().unwrap_or_default()
        );
    }
    let known: Vec<&str> = catalogue
        .cases
        .iter()
        .flat_map(|c| {
            let webgl1 = c.tiers.iter().map(|t| t.name.as_str());
            let webgl2 = c.webgl2_tiers.iter().map(|t| t.name.as_str());
            webgl1
                .chain(webgl2)
                .chain(c.webgpu_tiers.iter().map(|t| t.name.as_str()))
        })
        .collect();
    if let Some(t) = args.tier.iter().find(|t| !known.contains(&t.as_str())) {
        bail!(
            "--tier {t}: no case of {} runs under it (its tiers: {})",
            catalogue.label,
            dedup(known).join(", ")
        );
    }
    let rows = run_cases(&cases, &args.tier, Progress { on: !args.quiet });
    if let Some(dir) = &args.out {
        let record = StiffRecord {
            format: STIFF_FORMAT,
            portloss_version: env!("CARGO_PKG_VERSION"),
            catalogue: &catalogue.label,
            rows: &rows,
        };
        let staged = StagedDir::new(dir)?;
        let json = serde_json::to_string_pretty(&record).context("cannot serialize stiff.json")?;
        staged.write(STIFF_JSON, json.as_bytes())?;
        eprintln!(
            "portloss: wrote {}",
            staged.commit()?.join(STIFF_JSON).display()
        );
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        eprintln!(
            "portloss: stiff catalogue {}: {} cases, {} rows",
            catalogue.label,
            cases.len(),
            rows.len()
        );
        print!("{}", format_table(&rows));
    }
    let failed = rows.iter().filter(|r| !r.pass).count();
    if failed > 0 {
        eprintln!("portloss: {failed} of {} rows FAIL", rows.len());
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn dedup(mut names: Vec<&str>) -> Vec<&str> {
    names.sort_unstable();
    names.dedup();
    names
}

/// The rows as an aligned table: case, profile, tier, expected, observed, verdict.
pub fn format_table(rows: &[StiffRow]) -> String {
    let header = ["case", "profile", "tier", "expected", "observed", "verdict"];
    let cells: Vec<[String; 6]> = rows
        .iter()
        .map(|r| {
            [
                r.case.clone(),
                r.profile.name().to_owned(),
                r.tier.clone().unwrap_or_else(|| "-".into()),
                r.expected.clone(),
                r.observed.clone(),
                r.verdict().to_owned(),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &cells {
        for (w, c) in widths.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut out = String::new();
        for (k, (c, w)) in cells.iter().zip(widths).enumerate() {
            if k + 1 == cells.len() {
                out += c;
            } else {
                out += &format!("{c:<w$}  ");
            }
        }
        out.trim_end().to_owned() + "\n"
    };
    let mut out = line(&header.map(String::from));
    for row in &cells {
        out += &line(row);
    }
    out
}
