//! `portloss check --profile webgl2 FILE...`: GLSL ES 3.00 (or 1.00) validation as a WebGL 2
//! page sees it, one line per file: ANGLE with the WebGL 2 spec and the tier's limits
//! ([`super::validate`]). Includes expand as for webgl1's check; errors name the original file
//! and line and the rule.

use super::{Webgl2Tier, NO_TESSELLATION};
use crate::webgl1::angle::Stage;
use crate::webgl1::check::{describe_error, read_expanded, stage_of};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Shader stages WebGL 2 does not have, by file extension.
const MISSING_STAGES: [(&str, &str); 4] = [
    ("tesc", "tessellation control"),
    ("tese", "tessellation evaluation"),
    ("geom", "geometry"),
    ("comp", "compute"),
];

/// One file's line after `PATH: `, and whether it was accepted.
fn check_file(path: &Path, stage: Option<Stage>, tier: &Webgl2Tier) -> (String, bool) {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if let Some((_, name)) = MISSING_STAGES.iter().find(|(e, _)| *e == ext) {
        let why = format!("a {name} shader: WebGL 2 has no such stage [rule: {NO_TESSELLATION}]");
        return (format!("rejected: {why}"), false);
    }
    let stage = match stage_of(path, stage) {
        Ok(s) => s,
        Err(e) => return (format!("rejected: {e}"), false),
    };
    let source = match read_expanded(path) {
        Ok(s) => s,
        Err(e) => return (format!("rejected: {e}"), false),
    };
    match super::validate(stage, &source, tier) {
        Ok(()) => (format!("ok ({stage}, webgl2 tier {})", tier.name), true),
        Err(e) => {
            let checked = path.display().to_string();
            (format!("rejected: {}", describe_error(&e, &checked)), false)
        }
    }
}

/// Check each file and write `PATH: ok (fragment, webgl2 tier desktop)` or `PATH: rejected:
/// <why>` for it. Whether every file was accepted.
pub fn check_files(
    files: &[PathBuf],
    stage: Option<Stage>,
    tier: &Webgl2Tier,
    out: &mut impl Write,
) -> anyhow::Result<bool> {
    let mut all_ok = true;
    for path in files {
        let (line, ok) = check_file(path, stage, tier);
        all_ok &= ok;
        writeln!(out, "{}: {line}", path.display())?;
    }
    Ok(all_ok)
}
