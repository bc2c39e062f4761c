//! `portloss check`: validate GLSL ES 1.00 files as a WebGL 1 page would
//! ([`crate::webgl1::check`]), GLSL ES 3.00 files as a WebGL 2 page would (`--profile webgl2`,
//! [`crate::webgl2::check`]) and `.wgsl` files as a WebGPU page would ([`crate::webgpu::wgsl`]),
//! one line per file.

use super::args;
use crate::profile::{Extension, Tier};
use crate::webgl1::angle::Stage;
use crate::webgl2::tier::Webgl2Tier;
use anyhow::Result;
use clap::builder::PossibleValue;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// Shader files: GLSL ES 1.00, or 3.00 with --profile webgl2 (the stage from .vert / .frag
    /// unless --stage is given), or WGSL (.wgsl: naga's validation with WebGPU's baseline, the
    /// uniformity analysis included).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Which page's rules the GLSL files are checked by: webgl1 (GLSL ES 1.00, WebGL 1) or
    /// webgl2 (GLSL ES 3.00, WebGL 2; --webgl2-tier).
    #[arg(long, value_enum, default_value_t = CheckProfile::Webgl1)]
    pub profile: CheckProfile,
    /// WebGL 2 tier (with --profile webgl2): min, desktop, or a tier TOML file.
    #[arg(long, default_value = "min", value_parser = args::webgl2_tier)]
    pub webgl2_tier: Webgl2Tier,
    /// The stage of every file, whatever its extension.
    #[arg(long, value_enum)]
    pub stage: Option<Stage>,
    /// WebGL 1 tier: min, desktop, mobile, or a tier TOML file.
    #[arg(long, default_value = "min", value_parser = args::webgl1_tier)]
    pub tier: Tier,
    /// Grant and enable an extension, as getExtension(NAME) would. Repeatable.
    #[arg(long = "ext", value_enum, value_name = "NAME")]
    pub ext: Vec<Extension>,
}

/// `check --profile`: the web profiles whose shader rules `check` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CheckProfile {
    Webgl1,
    Webgl2,
}

/// `--stage`: a shader stage by its name.
impl clap::ValueEnum for Stage {
    fn value_variants<'a>() -> &'a [Self] {
        &[Stage::Vertex, Stage::Fragment]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

/// `--ext`: an extension by the name a page passes to `getExtension`.
impl clap::ValueEnum for Extension {
    fn value_variants<'a>() -> &'a [Self] {
        &Extension::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()))
    }
}

/// Exit 0 when every file is valid, 1 when any is not.
pub fn execute(args: &CheckArgs) -> Result<ExitCode> {
    if args.profile == CheckProfile::Webgl2 && !args.ext.is_empty() {
        anyhow::bail!(
            "--ext grants WebGL 1 extensions; with --profile webgl2 the tier (--webgl2-tier) says \
             what the page has"
        );
    }
    let mut all_ok = true;
    let mut out = std::io::stdout();
    // In the order given, each file by its kind.
    for file in &args.files {
        let is_wgsl = file.extension().is_some_and(|e| e == "wgsl");
        if is_wgsl {
            all_ok &= check_wgsl(file, &mut out)?;
        } else if args.profile == CheckProfile::Webgl2 {
            all_ok &= crate::webgl2::check::check_files(
                std::slice::from_ref(file),
                args.stage,
                &args.webgl2_tier,
                &mut out,
            )?;
        } else {
            all_ok &= crate::webgl1::check::check_files(
                std::slice::from_ref(file),
                args.stage,
                &args.tier,
                &args.ext,
                &mut out,
            )?;
        }
    }
    Ok(if all_ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// One `.wgsl` file's line: `PATH: ok (wgsl, WebGPU baseline: vertex vs, fragment fs)` or
/// `PATH: rejected: line L[ of LIBRARY], column C: why [rule: ...]`. Whether it was accepted.
fn check_wgsl(path: &std::path::Path, out: &mut impl std::io::Write) -> Result<bool> {
    match crate::webgpu::wgsl::check_file(path) {
        Ok(m) => {
            writeln!(
                out,
                "{}: ok (wgsl, WebGPU baseline: {})",
                path.display(),
                if m.entry_points.is_empty() {
                    "no entry points".to_string()
                } else {
                    m.entry_points.join(", ")
                }
            )?;
            Ok(true)
        }
        Err(e) => {
            // An error in an included library file names that file.
            let of = if e.file == path.display().to_string() {
                String::new()
            } else {
                format!(" of {}", e.file)
            };
            let at = match (e.line, e.column) {
                (Some(l), Some(c)) => format!("line {l}{of}, column {c}: "),
                _ => String::new(),
            };
            writeln!(
                out,
                "{}: rejected: {at}{} [rule: {}]",
                path.display(),
                e.message,
                e.rule
            )?;
            Ok(false)
        }
    }
}
