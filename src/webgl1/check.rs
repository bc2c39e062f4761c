//! `portloss check FILE... [--stage vertex|fragment] [--tier min|desktop|mobile|FILE] [--ext NAME]...`:
//! GLSL ES 1.00 validation as a WebGL 1 page sees it, one line per file. `#include "name"` is
//! expanded as the renderer expands it (beside the file, then the embedded `glsl_shared/`), and
//! errors name the original file and line.
//!
//! Each `--ext NAME` grants the extension on top of the tier *and* enables it, as a page calling
//! `getExtension(NAME)` would. Extensions the tier grants but no `--ext` names are not enabled: a
//! shader that needs one is rejected, as it is on a page that never asked for it.

use super::angle::{self, ShaderError, Stage};
use super::link;
use super::link::{link_error_in_sources, LinkInfo};
use crate::profile::{Extension, Tier};
use crate::shaders;
use crate::shaders::include::ShaderSource;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `vertex` or `fragment` (also `vert`, `vs`, `frag`, `fs`).
pub fn parse_stage(s: &str) -> anyhow::Result<Stage> {
    Stage::parse(s).ok_or_else(|| anyhow::anyhow!("unknown stage '{s}': use vertex or fragment"))
}

/// An extension by the name a page passes to `getExtension`.
pub fn parse_extension(s: &str) -> anyhow::Result<Extension> {
    Extension::from_name(s).ok_or_else(|| {
        let known: Vec<&str> = Extension::ALL.iter().map(|e| e.name()).collect();
        anyhow::anyhow!("unknown extension '{s}': use one of {}", known.join(", "))
    })
}

/// A built-in tier by name or a tier TOML file.
pub fn parse_tier(s: &str) -> anyhow::Result<Tier> {
    Tier::resolve(s)
}

/// The outcome for one file.
#[derive(Debug)]
pub enum FileOutcome {
    Ok(Accepted),
    Rejected(ShaderError),
    /// Not read or stage unknown: the reason.
    Unusable(String),
}

/// An accepted shader: its stage, and what portloss could not check, if anything
/// ([`link::UniformCount::warning`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Accepted {
    pub stage: Stage,
    pub warning: Option<String>,
}

pub fn stage_of(path: &Path, stage: Option<Stage>) -> Result<Stage, String> {
    stage.or_else(|| Stage::from_path(path)).ok_or_else(|| {
        "cannot infer the stage from the file name (use .vert or .frag, or --stage vertex|fragment)"
            .to_string()
    })
}

/// How `portloss check` finds `#include "name"`: beside the including file, then in the
/// embedded library (`glsl_shared/`). Files of the embedded library include only each other.
fn resolve_include(including: &str, name: &str) -> Option<(String, String)> {
    let embedded = shaders::library_files().any(|(_, label, _)| label == including);
    if !embedded {
        let path = Path::new(including)
            .parent()
            .unwrap_or(Path::new(""))
            .join(name);
        if let Ok(text) = std::fs::read_to_string(&path) {
            return Some((path.display().to_string(), text));
        }
    }
    shaders::resolve_library(including, name)
}

/// `path` read and its `#include`s expanded (see [`resolve_include`]).
pub fn read_expanded(path: &Path) -> Result<ShaderSource, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
    ShaderSource::expand(&path.display().to_string(), &text, &resolve_include)
        .map_err(|e| e.to_string())
}

/// Check one file: read it, expand its includes, infer its stage, translate it. Errors name
/// the original file and line. `tier` must already grant `exts`.
pub fn check_file(
    path: &Path,
    stage: Option<Stage>,
    tier: &Tier,
    exts: &[Extension],
) -> FileOutcome {
    let stage = match stage_of(path, stage) {
        Ok(s) => s,
        Err(e) => return FileOutcome::Unusable(e),
    };
    let source = match read_expanded(path) {
        Ok(s) => s,
        Err(e) => return FileOutcome::Unusable(e),
    };
    match check_source(stage, &source.label, &source.text, tier, exts) {
        Ok(count) => FileOutcome::Ok(Accepted {
            stage,
            warning: count.warning(),
        }),
        Err(e) => FileOutcome::Rejected(e.in_sources(&source.lines)),
    }
}

/// Check the text of one shader (includes already expanded) as `portloss check` does: ANGLE's
/// validation and translation under `tier` with `exts` enabled, then the uniforms it uses
/// counted as a link would count them (no program here: they are the same in every program the
/// shader is linked into). Lines are lines of `text`. `tier` must already grant `exts`.
pub fn check_source(
    stage: Stage,
    label: &str,
    text: &str,
    tier: &Tier,
    exts: &[Extension],
) -> Result<link::UniformCount, ShaderError> {
    let t = angle::translate(stage, label, text, tier, exts)?;
    link::check_uniforms(stage, label, &t.code, tier).map_err(|e| e.to_shader_error(stage))
}

/// The text after `PATH: rejected: ` for a shader error in file `checked`: line (`line N`, or
/// `line N of FILE` in an included file), ANGLE's message and the rule.
pub fn describe_error(e: &ShaderError, checked: &str) -> String {
    let mut s = match e.line {
        Some(l) if e.file == checked => format!("line {l}: {}", e.message),
        Some(l) => format!("line {l} of {}: {}", e.file, e.message),
        None => e.message.clone(),
    };
    if let Some(rule) = e.rule {
        s.push_str(&format!(" [rule: {rule}]"));
    }
    s
}

/// Check each file and write one line per file to `out`: `PATH: ok (vertex, tier min)` or
/// `PATH: rejected: <why>`, and after an accepted one that portloss could not check in full, a
/// line `PATH: warning: <what was not checked>`. `stage` overrides the stage the file extension gives. Each of `exts`
/// is granted on top of `tier` and enabled. Returns whether every file was accepted.
pub fn check_files(
    files: &[PathBuf],
    stage: Option<Stage>,
    tier: &Tier,
    exts: &[Extension],
    out: &mut impl Write,
) -> anyhow::Result<bool> {
    let tier = tier.clone().with_extensions(exts);
    let mut all_ok = true;
    for path in files {
        let line = match check_file(path, stage, &tier, exts) {
            FileOutcome::Ok(a) => {
                let ok = format!("{}: ok ({}, tier {})", path.display(), a.stage, tier.name);
                match a.warning {
                    Some(w) => format!("{ok}\n{}: warning: {w}", path.display()),
                    None => ok,
                }
            }
            FileOutcome::Rejected(e) => {
                all_ok = false;
                let checked = path.display().to_string();
                format!("{checked}: rejected: {}", describe_error(&e, &checked))
            }
            FileOutcome::Unusable(why) => {
                all_ok = false;
                format!("{}: rejected: {why}", path.display())
            }
        };
        writeln!(out, "{line}")?;
    }
    Ok(all_ok)
}

/// Check a vertex + fragment pair as one program: both shaders (as [`check_files`] would), then
/// the link checks (varyings, varying packing, samplers, attributes). Writes one line:
/// `VS + FS: link ok (...)` or `VS + FS: rejected: <why>` (after a `PATH: warning: ...` line for
/// a shader portloss could not check in full). Returns whether the program links.
pub fn check_program(
    vs: &Path,
    fs: &Path,
    tier: &Tier,
    exts: &[Extension],
    out: &mut impl Write,
) -> anyhow::Result<bool> {
    let tier = tier.clone().with_extensions(exts);
    let both = format!("{} + {}", vs.display(), fs.display());
    let mut sources = Vec::new();
    for (path, stage) in [(vs, Stage::Vertex), (fs, Stage::Fragment)] {
        match check_file(path, Some(stage), &tier, exts) {
            FileOutcome::Ok(a) => {
                if let Some(w) = a.warning {
                    writeln!(out, "{}: warning: {w}", path.display())?;
                }
                sources.push(read_expanded(path).map_err(anyhow::Error::msg)?)
            }
            FileOutcome::Rejected(e) => {
                let checked = path.display().to_string();
                writeln!(
                    out,
                    "{both}: rejected: {checked}: {}",
                    describe_error(&e, &checked)
                )?;
                return Ok(false);
            }
            FileOutcome::Unusable(why) => {
                writeln!(out, "{both}: rejected: {}: {why}", path.display())?;
                return Ok(false);
            }
        }
    }
    let (vs, fs) = (&sources[0], &sources[1]);
    match link::check_link(&vs.label, &vs.text, &fs.label, &fs.text, &tier, exts) {
        Ok(LinkInfo {
            unread: Some(why), ..
        }) => {
            writeln!(out, "{both}: warning: {why}")?;
            Ok(true)
        }
        Ok(info) => {
            writeln!(
                out,
                "{both}: link ok (tier {}: {} of {} varying rows, samplers {} vertex + {} fragment, {} attribute slots)",
                tier.name,
                info.varying_rows,
                tier.max_varying_vectors,
                info.vertex_samplers,
                info.fragment_samplers,
                info.attribute_slots
            )?;
            Ok(true)
        }
        Err(e) => {
            writeln!(
                out,
                "{both}: rejected: {}",
                link_error_in_sources(e, vs, fs)
            )?;
            Ok(false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_per_file_with_reasons() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.vert");
        std::fs::write(
            &good,
            "attribute vec4 p;\nvoid main() { gl_Position = p; }\n",
        )
        .unwrap();
        let bad = dir.path().join("bad.frag");
        std::fs::write(
            &bad,
            "precision mediump float;\nvoid main() {\n  int i = 0;\n  while (i < 4) { i++; }\n  gl_FragColor = vec4(1.0);\n}\n",
        )
        .unwrap();
        let odd = dir.path().join("odd.glsl");
        std::fs::write(&odd, "void main() {}\n").unwrap();
        let missing = dir.path().join("missing.frag");

        let mut out = Vec::new();
        let ok = check_files(
            &[good.clone(), bad.clone(), odd.clone(), missing.clone()],
            None,
            &Tier::min(),
            &[],
            &mut out,
        )
        .unwrap();
        assert!(!ok);
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4, "{text}");
        assert_eq!(
            lines[0],
            format!("{}: ok (vertex, tier min)", good.display())
        );
        assert!(
            lines[1].starts_with(&format!("{}: rejected: line 4: 'while'", bad.display())),
            "{text}"
        );
        assert!(
            lines[1].contains("[rule: loops-for-only (GLSL ES 1.00 Appendix A §4"),
            "{text}"
        );
        assert!(lines[2].contains("cannot infer the stage"), "{text}");
        assert!(lines[3].contains("cannot read"), "{text}");

        let mut out = Vec::new();
        assert!(check_files(&[odd], Some(Stage::Vertex), &Tier::min(), &[], &mut out).unwrap());
    }

    #[test]
    fn includes_expand_beside_the_file_then_from_the_library() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("lib.glsl"),
            "// a helper\nfloat twice(float x) { return x * 2.0 + undefinedName; }\n",
        )
        .unwrap();
        let main = |include: &str| {
            format!("precision mediump float;\n#include \"{include}\"\nvoid main() {{ gl_FragColor = vec4(0.0); }}\n")
        };
        let broken = dir.path().join("broken.frag");
        std::fs::write(&broken, main("lib.glsl")).unwrap();
        let library = dir.path().join("library.frag");
        std::fs::write(&library, main("packing.glsl")).unwrap();
        let missing = dir.path().join("missing.frag");
        std::fs::write(&missing, main("nope.glsl")).unwrap();
        let mut out = Vec::new();
        let ok = check_files(
            &[broken.clone(), library.clone(), missing.clone()],
            None,
            &Tier::min(),
            &[],
            &mut out,
        )
        .unwrap();
        assert!(!ok);
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let lib = dir.path().join("lib.glsl");
        assert!(
            lines[0].starts_with(&format!(
                "{}: rejected: line 2 of {}: 'undefinedName' : undeclared identifier",
                broken.display(),
                lib.display()
            )),
            "{text}"
        );
        assert_eq!(
            lines[1],
            format!("{}: ok (fragment, tier min)", library.display())
        );
        assert_eq!(
            lines[2],
            format!(
                "{}: rejected: {}:2: #include \"nope.glsl\": no such file",
                missing.display(),
                missing.display()
            )
        );
    }

    #[test]
    fn two_argument_atan_is_accepted_in_both_stages() {
        let dir = tempfile::tempdir().unwrap();
        let fs = dir.path().join("polar.frag");
        std::fs::write(
            &fs,
            "precision mediump float;\nvarying vec2 v;\nvoid main() { gl_FragColor = vec4(atan(v.y, v.x)); }\n",
        )
        .unwrap();
        let vs = dir.path().join("polar.vert");
        std::fs::write(
            &vs,
            "attribute vec4 p;\nvarying vec2 v;\nvoid main() { v = vec2(atan(p.y, p.x)); gl_Position = p; }\n",
        )
        .unwrap();
        for tier in Tier::BUILT_IN {
            let tier = Tier::resolve(tier).unwrap();
            let mut out = Vec::new();
            let files = [fs.clone(), vs.clone()];
            let ok = check_files(&files, None, &tier, &[], &mut out).unwrap();
            let text = String::from_utf8(out).unwrap();
            assert!(ok, "{text}");
            assert_eq!(text.lines().count(), 2, "no warning: {text}");
            let mut out = Vec::new();
            assert!(check_program(&vs, &fs, &tier, &[], &mut out).unwrap());
        }
    }

    #[test]
    fn ext_grants_and_enables() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("d.frag");
        std::fs::write(
            &f,
            "#extension GL_OES_standard_derivatives : require\nprecision mediump float;\nvarying vec2 v;\nvoid main() { gl_FragColor = vec4(dFdx(v), 0.0, 1.0); }\n",
        )
        .unwrap();
        let mut out = Vec::new();
        assert!(!check_files(std::slice::from_ref(&f), None, &Tier::min(), &[], &mut out).unwrap());
        let ext = parse_extension("OES_standard_derivatives").unwrap();
        let mut out = Vec::new();
        assert!(check_files(&[f], None, &Tier::min(), &[ext], &mut out).unwrap());
        assert!(parse_extension("GL_nope").is_err());
        assert_eq!(parse_stage("fragment").unwrap(), Stage::Fragment);
    }
}
