//! WGSL as a WebGPU page's `createShaderModule` would take it: parsed and validated by naga (the
//! WGSL front end and validator of wgpu and Firefox) with WebGPU's baseline — no capability
//! beyond the core language — and every validation stage on, then WGSL's uniformity analysis
//! as a browser runs it ([`super::uniformity`]: naga 31 leaves the fragment stage's derivative
//! uniformity unchecked, a test below pins that).
//! An error names the file, the line and column, the message, and the rule of the WGSL
//! specification it breaks.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use std::path::Path;

use crate::shaders::ShaderSource;

/// Why a WGSL file was refused.
#[derive(Debug, Clone, PartialEq)]
pub struct WgslError {
    pub file: String,
    /// 1-based line and column, where naga places the error.
    pub line: Option<u32>,
    pub column: Option<u32>,
    pub message: String,
    /// The WGSL specification's rule (its section's title).
    pub rule: &'static str,
}

impl std::fmt::Display for WgslError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "{}:{l}:{c}: {}", self.file, self.message)?,
            _ => write!(f, "{}: {}", self.file, self.message)?,
        }
        write!(f, " [rule: {}]", self.rule)
    }
}

/// What a valid module holds, for the check's line.
#[derive(Debug, Clone, PartialEq)]
pub struct WgslModule {
    /// Entry points as `stage name`, e.g. `fragment main`.
    pub entry_points: Vec<String>,
}

/// The WebGPU baseline validator: every check, no capability past WGSL's core.
fn validator() -> Validator {
    Validator::new(ValidationFlags::all(), Capabilities::empty())
}

/// Parse and validate `source` (named `file` in errors).
pub fn check_source(file: &str, source: &str) -> Result<WgslModule, WgslError> {
    let (module, _) = validated(file, source)?;
    Ok(WgslModule {
        entry_points: entry_points(&module),
    })
}

/// `source` parsed and validated with WebGPU's baseline: the module and what validation
/// learned about it (what naga's back ends translate), or the error.
pub fn validated(
    file: &str,
    source: &str,
) -> Result<(naga::Module, naga::valid::ModuleInfo), WgslError> {
    validated_at(file, source, &|_| None)
}

/// [`validated`], with `origin` placing a line of `source` in the file it came from (for the
/// lines an error's notes name).
fn validated_at(
    file: &str,
    source: &str,
    origin: &dyn Fn(u32) -> Option<(String, u32)>,
) -> Result<(naga::Module, naga::valid::ModuleInfo), WgslError> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| {
        let at = e.location(source);
        WgslError {
            file: file.to_string(),
            line: at.map(|l| l.line_number),
            column: at.map(|l| l.line_position),
            message: e.message().to_string(),
            rule: "WGSL grammar and type checking (§ Grammar, § Type Checking)",
        }
    })?;
    let info = validator().validate(&module).map_err(|e| {
        let at = e.location(source);
        WgslError {
            file: file.to_string(),
            line: at.map(|l| l.line_number),
            column: at.map(|l| l.line_position),
            message: error_chain(e.as_inner()),
            rule: rule_of(e.as_inner()),
        }
    })?;
    super::uniformity::check(&module).map_err(|e| {
        let at = e.span.location(source);
        let notes: Vec<String> = e
            .notes
            .iter()
            .map(|(span, note)| {
                let line = span.location(source).line_number;
                match origin(line) {
                    Some((f, l)) if f != file => format!("line {l} of {f}: {note}"),
                    Some((_, l)) => format!("line {l}: {note}"),
                    None => format!("line {line}: {note}"),
                }
            })
            .collect();
        WgslError {
            file: file.to_string(),
            line: Some(at.line_number),
            column: Some(at.line_position),
            message: if notes.is_empty() {
                e.message
            } else {
                format!("{} ({})", e.message, notes.join("; "))
            },
            rule: super::uniformity::RULE,
        }
    })?;
    Ok((module, info))
}

/// An expanded source (its `#include "name.wgsl"` lines replaced by the library files, as
/// [`ShaderSource::expand`] does for GLSL) validated, with errors placed in the file and line
/// they came from.
pub fn validated_expanded(
    source: &ShaderSource,
) -> Result<(naga::Module, naga::valid::ModuleInfo), WgslError> {
    let origin = |l: u32| {
        source
            .lines
            .origin(l)
            .map(|(file, line)| (file.to_string(), line))
    };
    validated_at(&source.label, &source.text, &origin).map_err(|mut e| {
        if let Some((file, line)) = e.line.and_then(|l| source.lines.origin(l)) {
            e.file = file.to_string();
            e.line = Some(line);
        }
        e
    })
}

/// Read and check one file, its `#include`s resolved in its own folder (where the library
/// files of `wgsl/` sit beside the entry files).
pub fn check_file(path: &Path) -> Result<WgslModule, WgslError> {
    let file = path.display().to_string();
    let unreadable = |e: String| WgslError {
        file: file.clone(),
        line: None,
        column: None,
        message: e,
        rule: "none (the file could not be read)",
    };
    let text =
        std::fs::read_to_string(path).map_err(|e| unreadable(format!("cannot read: {e}")))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let resolve = |_: &str, name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p)
            .ok()
            .map(|t| (p.display().to_string(), t))
    };
    let source =
        ShaderSource::expand(&file, &text, &resolve).map_err(|e| unreadable(format!("{e:#}")))?;
    let (module, _) = validated_expanded(&source)?;
    Ok(WgslModule {
        entry_points: entry_points(&module),
    })
}

fn entry_points(module: &naga::Module) -> Vec<String> {
    module
        .entry_points
        .iter()
        .map(|ep| format!("{} {}", stage_name(ep.stage), ep.name))
        .collect()
}

fn stage_name(stage: naga::ShaderStage) -> &'static str {
    match stage {
        naga::ShaderStage::Vertex => "vertex",
        naga::ShaderStage::Fragment => "fragment",
        naga::ShaderStage::Compute => "compute",
        _ => "other",
    }
}

/// The error and its causes, outermost first, as one line.
fn error_chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut parts = vec![e.to_string()];
    let mut cause = e.source();
    while let Some(c) = cause {
        parts.push(c.to_string());
        cause = c.source();
    }
    parts.join(": ")
}

/// The specification rule a validation error breaks: the uniformity analysis where naga reports
/// a requirement of uniform control flow broken; otherwise the validation rules.
fn rule_of(e: &naga::valid::ValidationError) -> &'static str {
    if error_chain(e).to_lowercase().contains("uniformity") {
        super::uniformity::RULE
    } else {
        "WGSL validation (§ Type Checking and the rules of each declaration)"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULLSCREEN: &str = "@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {\n    let x = f32(i32(i & 1u) * 4 - 1);\n    let y = f32(i32(i >> 1u) * 4 - 1);\n    return vec4f(x, y, 0.0, 1.0);\n}\n";

    #[test]
    fn a_valid_module_lists_its_entry_points() {
        let m = check_source("ok.wgsl", FULLSCREEN).unwrap();
        assert_eq!(m.entry_points, ["vertex vs"]);
    }

    #[test]
    fn a_syntax_error_names_file_line_and_column() {
        let e = check_source("bad.wgsl", "fn f() -> f32 {\n    return 1.0\n}\n").unwrap_err();
        assert_eq!(e.file, "bad.wgsl");
        assert!(e.line.is_some() && e.column.is_some(), "{e}");
        assert!(e.rule.contains("Grammar"), "{e}");
    }

    const NON_UNIFORM_SAMPLE: &str = "@group(0) @binding(0) var t: texture_2d<f32>;\n\
                   @group(0) @binding(1) var s: sampler;\n\
                   @fragment fn fs(@location(0) uv: vec2f) -> @location(0) vec4f {\n\
                   \x20   if (uv.x > 0.5) {\n\
                   \x20       return textureSample(t, s, uv);\n\
                   \x20   }\n\
                   \x20   return vec4f(0.0);\n\
                   }\n";

    /// naga 31 leaves the fragment stage's derivative uniformity unchecked (its analyzer's
    /// DISABLE_UNIFORMITY_REQ_FOR_FRAGMENT_STAGE), and passed a workgroupBarrier() under an `if`
    /// on local_invocation_index too: a sample in non-uniform control flow, which WGSL's
    /// derivative_uniformity diagnostic makes an error in a browser, passes naga's validator.
    /// Asserted so that the day naga checks it, this test fails and portloss's own analysis
    /// ([`super::super::uniformity`]) can be reconsidered.
    #[test]
    fn naga_does_not_check_the_fragment_stages_derivative_uniformity() {
        let module = naga::front::wgsl::parse_str(NON_UNIFORM_SAMPLE).unwrap();
        assert!(validator().validate(&module).is_ok());
    }

    /// What naga lets pass, portloss refuses as a browser does: the line of the sample, the
    /// condition it depends on, the input that is not uniform, and the rule.
    #[test]
    fn a_sample_in_non_uniform_control_flow_is_refused_with_line_and_rule() {
        let e = check_source("nonuniform.wgsl", NON_UNIFORM_SAMPLE).unwrap_err();
        assert_eq!((e.line, e.column), (Some(5), Some(16)), "{e}");
        assert!(
            e.message
                .starts_with("'textureSample' must only be called from uniform control flow"),
            "{e}"
        );
        assert!(e.message.contains("line 4: control flow depends"), "{e}");
        assert!(e.message.contains("line 3: user-defined input 'uv'"), "{e}");
        assert!(e.rule.contains("§ 15.2 Uniformity"), "{e}");
    }
}
