//! The port-loss report: one self-contained HTML page (images inline as data URIs at the size
//! they are shown, each linking its full-resolution PNG in the run's folder; plots as inline
//! SVG; no network) built from run records (`run.json`), sweep records (`sweep.json`)
//! and stiff-case records (`stiff.json`: a scene's rows are shown with it). `portloss run`
//! writes one beside its outputs (`report.html`); `portloss report DIR...` merges several
//! folders, e.g. one run per tier, scene by scene.
//!
//! [`data`] reads the records, [`model`] concludes from them (so far: what the port changes),
//! [`views`] shows those conclusions section by section, [`page`] lays out the rest of the
//! sections, [`html`] escapes and embeds, [`svg`] draws the plots.

pub mod data;
pub mod html;
pub mod model;
pub mod page;
pub mod svg;
pub mod views;

use anyhow::{bail, Context, Result};
use data::{RunData, StiffData, SweepData};
use std::path::{Path, PathBuf};

/// The report's file name in a run's folder.
pub const REPORT_HTML: &str = "report.html";

/// What a folder holds.
pub enum Record {
    Run(Box<RunData>),
    Sweep(Box<SweepData>),
    Stiff(Box<StiffData>),
}

/// One folder's record, where its images are, and the name the report gives it.
pub struct Input {
    pub label: String,
    pub dir: PathBuf,
    pub record: Record,
}

/// The name a folder goes by in the report: its last component (as given, else as resolved).
pub fn label_of(dir: &Path) -> String {
    let named = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned());
    named(dir)
        .or_else(|| dir.canonicalize().ok().as_deref().and_then(named))
        .unwrap_or_else(|| dir.display().to_string())
}

/// Read `dir`'s run.json, sweep.json or stiff.json.
pub fn load(dir: &Path) -> Result<Input> {
    let read = |name: &str| -> Result<Option<String>> {
        let path = dir.join(name);
        match std::fs::read_to_string(&path) {
            Ok(text) => Ok(Some(text)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("cannot read {}", path.display())),
        }
    };
    let record = if let Some(text) = read("run.json")? {
        Record::Run(Box::new(serde_json::from_str(&text).with_context(
            || {
                format!(
                    "{}: not a run record of this portloss",
                    dir.join("run.json").display()
                )
            },
        )?))
    } else if let Some(text) = read("sweep.json")? {
        Record::Sweep(Box::new(serde_json::from_str(&text).with_context(
            || {
                format!(
                    "{}: not a sweep record of this portloss",
                    dir.join("sweep.json").display()
                )
            },
        )?))
    } else if let Some(text) = read(crate::output::STIFF_JSON)? {
        let path = dir.join(crate::output::STIFF_JSON);
        let data: StiffData = serde_json::from_str(&text).with_context(|| {
            format!(
                "{}: not a stiff-case record of this portloss",
                path.display()
            )
        })?;
        if data.format != crate::output::STIFF_FORMAT {
            bail!(
                "{}: format `{}`, not `{}`",
                path.display(),
                data.format,
                crate::output::STIFF_FORMAT
            );
        }
        Record::Stiff(Box::new(data))
    } else if !dir.is_dir() {
        bail!("{}: no such folder", dir.display());
    } else {
        bail!(
            "{}: none of run.json, sweep.json, stiff.json in it (give folders written by \
             `portloss run`, `portloss sweep` or `portloss stiff --out`)",
            dir.display()
        );
    };
    Ok(Input {
        label: label_of(dir),
        dir: dir.to_path_buf(),
        record,
    })
}

/// The report of a run whose `run.json` text is `json` and whose images are in `dir`: read
/// as `portloss report DIR` reads the folder, so both give the same page.
pub fn for_run(label: &str, dir: &Path, json: &str) -> Result<String> {
    let data: RunData = serde_json::from_str(json).context("the run record does not read back")?;
    // The page is written in the folder: its links are the images' own paths.
    page::render(
        &[Input {
            label: label.to_string(),
            dir: dir.to_path_buf(),
            record: Record::Run(Box::new(data)),
        }],
        &[PathBuf::new()],
    )
}

/// The report of several folders, scene by scene, to be written as the file `page` (its
/// links to the full-resolution images are relative to where it is).
pub fn render(inputs: &[Input], page: &Path) -> Result<String> {
    let at = match page.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let links = inputs
        .iter()
        .map(|i| html::relative_path(at, &i.dir))
        .collect::<Result<Vec<_>>>()
        .with_context(|| {
            format!(
                "cannot write {}: its folder is needed for the links to the images",
                page.display()
            )
        })?;
    page::render(inputs, &links)
}
