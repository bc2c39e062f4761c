//! Validation and translation of one GLSL ES 1.00 source as a WebGL 1 page sees it: ANGLE's
//! shader translator (crate `mozangle`) with `SH_WEBGL_SPEC`, ESSL output, the tier's limits as
//! `ShBuiltInResources`, and the compile options browsers use.

use super::essl::Origin;
use super::interface::{self, Qualifier};
use super::rules::{self, Rule};
use super::underscores::Renaming;
use crate::profile::{Extension, Tier};
use crate::shaders::include::LineMap;
use mozangle::shaders::{BuiltInResources, CompileOptions, Output, ShaderSpec, ShaderValidator};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;
use std::sync::OnceLock;

/// A shader stage of WebGL 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    Vertex,
    Fragment,
}

impl Stage {
    pub fn name(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::Fragment => "fragment",
        }
    }

    /// `vertex`/`vert`/`vs` or `fragment`/`frag`/`fs`.
    pub fn parse(s: &str) -> Option<Stage> {
        match s.to_ascii_lowercase().as_str() {
            "vertex" | "vert" | "vs" => Some(Stage::Vertex),
            "fragment" | "frag" | "fs" => Some(Stage::Fragment),
            _ => None,
        }
    }

    /// From a file extension: `.vert`/`.vs` or `.frag`/`.fs`.
    pub fn from_extension(ext: &str) -> Option<Stage> {
        match ext {
            "vert" | "vs" => Some(Stage::Vertex),
            "frag" | "fs" => Some(Stage::Fragment),
            _ => None,
        }
    }

    /// From a path's extension (`foo.vert`, `foo.frag`; `foo.frag.glsl` too).
    pub fn from_path(path: &Path) -> Option<Stage> {
        let ext = path.extension()?.to_str()?;
        Stage::from_extension(ext).or_else(|| {
            if ext == "glsl" {
                Stage::from_path(Path::new(path.file_stem()?))
            } else {
                None
            }
        })
    }

    /// The GL enum ANGLE takes (`GL_VERTEX_SHADER`, `GL_FRAGMENT_SHADER`).
    pub fn gl_enum(self) -> u32 {
        match self {
            Stage::Vertex => 0x8B31,
            Stage::Fragment => 0x8B30,
        }
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A translated shader, ready for the ES 2.0 driver.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Translated {
    /// ESSL source ANGLE produced.
    pub code: String,
    /// Uniform names: as the page wrote them -> as they are in `code`.
    pub uniform_names: HashMap<String, String>,
    /// ANGLE's info log (warnings), usually empty.
    pub info_log: String,
}

/// A shader ANGLE rejected, as a WebGL 1 page would see `getShaderInfoLog`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShaderError {
    pub file: String,
    pub stage: Stage,
    /// Source line of the first error, when the log gives one.
    pub line: Option<u32>,
    /// The first error, as ANGLE wrote it after `ERROR: 0:LINE: ` (`'while' : This type of loop
    /// is not allowed`).
    pub message: String,
    /// The whole info log.
    pub log: String,
    /// The WebGL 1 / GLSL ES 1.00 rule broken, when the message is one portloss knows.
    pub rule: Option<&'static Rule>,
}

impl fmt::Display for ShaderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.file, line, self.message)?,
            None => write!(f, "{}: {}", self.file, self.message)?,
        }
        if let Some(rule) = self.rule {
            write!(f, " [rule: {rule}]")?;
        }
        Ok(())
    }
}

impl std::error::Error for ShaderError {}

impl ShaderError {
    /// The error in the coordinates of the files an expanded source came from (`lines`, the
    /// source's line map: `#include`d files and inserted `#define`s): the first error's file and
    /// line, and every `0:LINE` of the log.
    pub fn in_sources(mut self, lines: &LineMap) -> ShaderError {
        if let Some((file, line)) = self.line.and_then(|l| lines.origin(l)) {
            self.file = file.to_string();
            self.line = Some(line);
        }
        self.log = lines.rewrite_log(&self.log);
        self
    }
}

/// ESSL 3.00 built-in functions that do not exist in ESSL 1.00.
const ES3_BUILTINS: &[&str] = &[
    "texture",
    "textureProj",
    "textureLod",
    "textureProjLod",
    "textureOffset",
    "textureProjOffset",
    "textureLodOffset",
    "textureProjLodOffset",
    "textureGrad",
    "textureGradOffset",
    "textureProjGrad",
    "textureProjGradOffset",
    "textureSize",
    "texelFetchOffset",
    "round",
    "roundEven",
    "trunc",
    "modf",
    "isnan",
    "isinf",
    "sinh",
    "cosh",
    "tanh",
    "asinh",
    "acosh",
    "atanh",
    "floatBitsToInt",
    "floatBitsToUint",
    "intBitsToFloat",
    "uintBitsToFloat",
    "packSnorm2x16",
    "unpackSnorm2x16",
    "packUnorm2x16",
    "unpackUnorm2x16",
    "packHalf2x16",
    "unpackHalf2x16",
    "outerProduct",
    "transpose",
    "determinant",
    "inverse",
];

/// What an index error on a source line indexes: the first identifier followed by `[` that is a
/// sampler uniform, else a uniform or varying, else anything.
fn index_rule(source: &str, line: Option<u32>, stage: Stage, origin: &Origin) -> &'static Rule {
    let Some(text) = line.and_then(|l| source.lines().nth(l.saturating_sub(1) as usize)) else {
        return &rules::ARRAY_INDEX_CONSTANT;
    };
    let iface = interface::parse(source, stage, origin).unwrap_or_default();
    let indexed: Vec<&str> = {
        let b = text.as_bytes();
        let mut names = Vec::new();
        let mut i = 0;
        while i < b.len() {
            if b[i].is_ascii_alphabetic() || b[i] == b'_' {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                let mut j = i;
                while j < b.len() && b[j] == b' ' {
                    j += 1;
                }
                if j < b.len() && b[j] == b'[' {
                    names.push(&text[start..i]);
                }
            } else {
                i += 1;
            }
        }
        names
    };
    let find = |q: Qualifier| {
        indexed
            .iter()
            .filter_map(|n| iface.get(q, n))
            .collect::<Vec<_>>()
    };
    let uniforms = find(Qualifier::Uniform);
    if uniforms.iter().any(|v| v.ty.is_sampler()) {
        return &rules::SAMPLER_INDEX_CONSTANT;
    }
    if stage == Stage::Fragment && (!uniforms.is_empty() || !find(Qualifier::Varying).is_empty()) {
        return &rules::FRAGMENT_INDEX_CONSTANT;
    }
    &rules::ARRAY_INDEX_CONSTANT
}

/// Whether `token`, called on `line` of `source`, is a built-in only the other stage has
/// (GLSL ES 1.00 §8.7; the derivatives and `…LodEXT` lookups of the WebGL 1 extensions are
/// fragment-only, their `…GradEXT` lookups exist in both stages): a `…Lod` lookup in a fragment shader, a derivative, an
/// extension lookup or a lookup with a bias in a vertex shader.
fn other_stages_builtin(token: &str, stage: Stage, source: &str, line: Option<u32>) -> bool {
    const VERTEX_ONLY: [&str; 3] = ["texture2DLod", "texture2DProjLod", "textureCubeLod"];
    const FRAGMENT_ONLY: [&str; 6] = [
        "dFdx",
        "dFdy",
        "fwidth",
        "texture2DLodEXT",
        "texture2DProjLodEXT",
        "textureCubeLodEXT",
    ];
    const WITH_BIAS: [&str; 3] = ["texture2D", "texture2DProj", "textureCube"];
    match stage {
        Stage::Fragment => VERTEX_ONLY.contains(&token),
        Stage::Vertex => {
            FRAGMENT_ONLY.contains(&token)
                || WITH_BIAS.contains(&token)
                    && line
                        .and_then(|l| source.lines().nth(l as usize - 1))
                        .is_some_and(|text| call_arguments(text, token) == Some(3))
        }
    }
}

/// How many arguments the first call of `name` on `text` has (commas outside brackets), when
/// the call closes on that line.
fn call_arguments(text: &str, name: &str) -> Option<usize> {
    let at = text.match_indices(name).find_map(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + name.len()..].trim_start();
        (!before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') && after.starts_with('('))
            .then(|| i + name.len() + (text[i + name.len()..].len() - after.len()) + 1)
    })?;
    let (mut depth, mut args) = (0usize, 1usize);
    for c in text[at..].chars() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' if depth == 0 => return Some(args),
            ')' | ']' => depth -= 1,
            ',' if depth == 0 => args += 1,
            _ => {}
        }
    }
    None
}

/// The rule a first error breaks, from ANGLE's message (`token`: the quoted token of the error).
/// `page`: the macros ANGLE defined for a WebGL 1 source, which is then read to tell what an index
/// error indexed; None for a source that is not WebGL 1's.
fn rule_for(
    token: &str,
    message: &str,
    stage: Stage,
    source: &str,
    line: Option<u32>,
    page: Option<&Origin>,
) -> Option<&'static Rule> {
    let m = message;
    if m.contains("This type of loop is not allowed") {
        return Some(&rules::LOOPS_FOR_ONLY);
    }
    const FOR_FORM: &[&str] = &[
        "Missing init declaration",
        "Invalid init declaration",
        "Invalid type for loop index",
        "Loop index cannot be",
        "Missing condition",
        "Invalid condition",
        "Expected loop index",
        "Invalid relational operator",
        "Missing expression",
        "Invalid expression",
    ];
    if FOR_FORM.iter().any(|s| m.contains(s)) {
        return Some(&rules::LOOP_FORM);
    }
    if m.contains("Index expression must be constant") {
        return Some(match page {
            Some(origin) => index_rule(source, line, stage, origin),
            None => &rules::ARRAY_INDEX_CONSTANT,
        });
    }
    if m.contains("no matching overloaded function found") {
        if other_stages_builtin(token, stage, source, line) {
            return Some(&rules::BUILTIN_STAGE);
        }
        return match token {
            "texelFetch" => Some(&rules::NO_TEXEL_FETCH),
            "dFdx" | "dFdy" | "fwidth" => Some(&rules::EXT_STANDARD_DERIVATIVES),
            "texture2DLodEXT"
            | "texture2DProjLodEXT"
            | "textureCubeLodEXT"
            | "texture2DGradEXT"
            | "texture2DProjGradEXT"
            | "textureCubeGradEXT" => Some(&rules::EXT_SHADER_TEXTURE_LOD),
            t if ES3_BUILTINS.contains(&t) => Some(&rules::NO_ES3_BUILTINS),
            _ => None,
        };
    }
    if token == "gl_FragDepthEXT" {
        return Some(&rules::EXT_FRAG_DEPTH);
    }
    if m.contains("No precision specified") {
        return Some(&rules::FRAGMENT_PRECISION_REQUIRED);
    }
    if token == "highp" && m.contains("precision is not supported") {
        return Some(&rules::FRAGMENT_HIGHP);
    }
    if m.contains("extension is not supported") || m.contains("extension") && m.contains("disabled")
    {
        return Some(if m.contains("gl_FragData") {
            &rules::FRAG_DATA_DRAW_BUFFERS
        } else {
            &rules::SHADER_EXTENSION
        });
    }
    if m.contains("gl_FragData") || token.starts_with("gl_FragData") {
        return Some(&rules::FRAG_DATA_DRAW_BUFFERS);
    }
    if m.contains("unsupported shader version") || m.contains("version number not supported") {
        return Some(&rules::GLSL_VERSION);
    }
    if m.contains("reserved built-in name") {
        return Some(&rules::RESERVED_IDENTIFIERS);
    }
    if token == "varying" && m.contains("cannot be bool or int") {
        return Some(&rules::VARYING_TYPES);
    }
    if m.contains("Expression too complex") || m.contains("Call stack too deep") {
        return Some(&rules::SHADER_COMPLEXITY);
    }
    None
}

/// The first `ERROR:` line of an ANGLE log: (line, message after the location, token).
fn first_error(log: &str) -> Option<(Option<u32>, String, String)> {
    let line = log.lines().find(|l| l.starts_with("ERROR: "))?;
    let rest = &line["ERROR: ".len()..];
    // "0:12: 'while' : message"
    let (line_no, rest) = match rest.split_once(": ") {
        Some((loc, tail)) => match loc.split_once(':') {
            Some((_, n)) => match n.trim().parse::<u32>() {
                Ok(n) => (Some(n), tail),
                Err(_) => (None, rest),
            },
            None => (None, rest),
        },
        None => (None, rest),
    };
    let token = rest
        .strip_prefix('\'')
        .and_then(|t| t.split_once("' : "))
        .map(|(tok, _)| tok.to_string())
        .unwrap_or_default();
    Some((line_no, rest.trim_end().to_string(), token))
}

fn initialize() {
    static INIT: OnceLock<Result<(), &'static str>> = OnceLock::new();
    if let Err(e) = INIT.get_or_init(mozangle::shaders::initialize) {
        panic!("ANGLE: {e}");
    }
}

/// The extensions ANGLE will see: granted by the tier and enabled by the page.
fn active(tier: &Tier, enabled: &[Extension], ext: Extension) -> bool {
    tier.has(ext) && enabled.contains(&ext)
}

/// The macros ANGLE defines for a page's shader under `tier` with `enabled` (the same facts as
/// [`resources`]): `GL_FRAGMENT_PRECISION_HIGH` when the tier has fragment highp, and the macro
/// of each extension the page can use. For reading the page's source ([`super::interface`]).
pub fn page_origin(tier: &Tier, enabled: &[Extension]) -> Origin {
    let extension_macros = [
        (
            Extension::OES_standard_derivatives,
            "GL_OES_standard_derivatives",
        ),
        (Extension::EXT_frag_depth, "GL_EXT_frag_depth"),
        (
            Extension::EXT_shader_texture_lod,
            "GL_EXT_shader_texture_lod",
        ),
        (Extension::WEBGL_draw_buffers, "GL_EXT_draw_buffers"),
    ]
    .into_iter()
    .filter(|(ext, _)| active(tier, enabled, *ext))
    .map(|(_, name)| name)
    .collect();
    Origin::Page {
        fragment_precision_high: tier.fragment_precision_high,
        extension_macros,
    }
}

/// `ShBuiltInResources` for a tier and the extensions a page enabled.
pub fn resources(tier: &Tier, enabled: &[Extension]) -> BuiltInResources {
    let mut r = BuiltInResources::default();
    let int = |v: u32| v.min(i32::MAX as u32) as i32;
    r.MaxVertexAttribs = int(tier.max_vertex_attribs);
    r.MaxVertexUniformVectors = int(tier.max_vertex_uniform_vectors);
    r.MaxVaryingVectors = int(tier.max_varying_vectors);
    r.MaxVertexTextureImageUnits = int(tier.max_vertex_texture_image_units);
    r.MaxCombinedTextureImageUnits = int(tier.max_combined_texture_image_units);
    r.MaxTextureImageUnits = int(tier.max_texture_image_units);
    r.MaxFragmentUniformVectors = int(tier.max_fragment_uniform_vectors);
    r.FragmentPrecisionHigh = tier.fragment_precision_high as i32;
    r.OES_standard_derivatives = active(tier, enabled, Extension::OES_standard_derivatives) as i32;
    r.EXT_frag_depth = active(tier, enabled, Extension::EXT_frag_depth) as i32;
    r.EXT_shader_texture_lod = active(tier, enabled, Extension::EXT_shader_texture_lod) as i32;
    let draw_buffers = active(tier, enabled, Extension::WEBGL_draw_buffers);
    r.EXT_draw_buffers = draw_buffers as i32;
    r.MaxDrawBuffers = if draw_buffers {
        int(tier.max_draw_buffers.max(1))
    } else {
        1
    };
    r
}

/// The compile options browsers use: mozangle's (object code, variables, the driver workarounds,
/// expression and call-depth limits) plus initialisation of uninitialised locals and of output
/// variables, without `enforcePackingRestrictions`: that counts every *declared* uniform at
/// compile time (ANGLE's `CheckVariablesInPackingLimits` over all of them), where browsers fail
/// only a program whose *used* uniforms do not fit, at link; portloss counts those at link
/// ([`super::link::check_uniforms`]).
pub fn compile_options() -> CompileOptions {
    let mut o = CompileOptions::mozangle();
    o.set_enforcePackingRestrictions(0);
    o.set_initializeUninitializedLocals(1);
    o.set_initOutputVariables(1);
    o
}

/// Validate and translate one GLSL ES 1.00 source as a WebGL 1 page with `tier` would, with the
/// extensions in `enabled` enabled by the page (each also has to be granted by the tier).
pub fn translate(
    stage: Stage,
    file_label: &str,
    source: &str,
    tier: &Tier,
    enabled: &[Extension],
) -> Result<Translated, ShaderError> {
    initialize();
    let fail = |message: String, log: String, line: Option<u32>, rule| ShaderError {
        file: file_label.to_string(),
        stage,
        line,
        message,
        log,
        rule,
    };
    if let Some(line) = nul_line(source) {
        return Err(fail(
            NUL_MESSAGE.into(),
            String::new(),
            Some(line),
            Some(&rules::SOURCE_CHARACTER_SET),
        ));
    }
    let res = resources(tier, enabled);
    compile(ShaderSpec::WebGL, stage, source, &res).map_err(|(message, log, line, token)| {
        let rule = rule_for(
            &token,
            &message,
            stage,
            source,
            line,
            Some(&page_origin(tier, enabled)),
        );
        fail(message, log, line, rule)
    })
}

/// A NUL character's line: WebGL 1.0 §6.21 (characters outside the ESSL set, kept by WebGL 2)
/// rejects it, and ANGLE cannot take it.
fn nul_line(source: &str) -> Option<u32> {
    source
        .find('\0')
        .map(|at| source[..at].matches('\n').count() as u32 + 1)
}

const NUL_MESSAGE: &str = "NUL character in the shader source";

/// Validate and translate one GLSL ES 3.00 (or 1.00) source as a WebGL 2 page would, with
/// `res` the limits of its tier (`crate::webgl2::resources`). An error cites `rule` (the
/// caller's: WebGL 2's rules are not WebGL 1's table) unless its message is one of WebGL 1's
/// that WebGL 2 keeps (reserved names, ANGLE's complexity limits).
pub fn translate_webgl2(
    stage: Stage,
    file_label: &str,
    source: &str,
    res: &BuiltInResources,
    rule: &'static Rule,
) -> Result<Translated, ShaderError> {
    initialize();
    if let Some(line) = nul_line(source) {
        return Err(ShaderError {
            file: file_label.to_string(),
            stage,
            line: Some(line),
            message: NUL_MESSAGE.into(),
            log: String::new(),
            rule: Some(&rules::SOURCE_CHARACTER_SET),
        });
    }
    compile(ShaderSpec::WebGL2, stage, source, res).map_err(|(message, log, line, token)| {
        // An ESSL 3.00 source is not read (`interface` is WebGL 1's): only the rules decided by
        // the message alone are kept.
        let kept = rule_for(&token, &message, stage, source, line, None).filter(|r| {
            [rules::RESERVED_IDENTIFIERS.id, rules::SHADER_COMPLEXITY.id].contains(&r.id)
        });
        ShaderError {
            file: file_label.to_string(),
            stage,
            line,
            message,
            log,
            rule: Some(kept.unwrap_or(rule)),
        }
    })
}

/// ANGLE's validator for `spec` on one source: its translation, or the first error as (message,
/// whole log, line, quoted token).
fn compile(
    spec: ShaderSpec,
    stage: Stage,
    source: &str,
    res: &BuiltInResources,
) -> Result<Translated, (String, String, Option<u32>, String)> {
    // WebGL allows `__` in names; this ANGLE does not (see `underscores`).
    let Some((source, renaming)) = Renaming::hide(source) else {
        return Err((
            "cannot hide the `__` names from ANGLE: every letter and digit follows a `_` \
             somewhere in the source (portloss's limit, not WebGL's)"
                .to_string(),
            String::new(),
            None,
            String::new(),
        ));
    };
    let validator =
        ShaderValidator::new(stage.gl_enum(), spec, Output::Essl, res).ok_or_else(|| {
            (
                "ANGLE could not construct a compiler".to_string(),
                String::new(),
                None,
                String::new(),
            )
        })?;
    let result = validator.compile(&[&source], compile_options());
    let log = renaming.restore(&validator.info_log());
    match result {
        Ok(()) => Ok(Translated {
            code: renaming.restore(&validator.object_code()),
            uniform_names: validator
                .uniform_name_map()
                .into_iter()
                .map(|(page, driver)| (renaming.restore(&page), renaming.restore(&driver)))
                .collect(),
            info_log: log,
        }),
        Err(e) => {
            let (line, message, token) = first_error(&log)
                .unwrap_or_else(|| (None, format!("{e} (empty info log)"), String::new()));
            Err((message, log, line, token))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_from_names_and_paths() {
        assert_eq!(
            Stage::from_path(Path::new("glsl_es2/a.vert")),
            Some(Stage::Vertex)
        );
        assert_eq!(
            Stage::from_path(Path::new("x/b.frag")),
            Some(Stage::Fragment)
        );
        assert_eq!(
            Stage::from_path(Path::new("x/b.frag.glsl")),
            Some(Stage::Fragment)
        );
        assert_eq!(Stage::from_path(Path::new("x/b.glsl")), None);
        assert_eq!(Stage::parse("Fragment"), Some(Stage::Fragment));
        assert_eq!(Stage::Vertex.name(), "vertex");
    }

    #[test]
    fn error_line_parsing() {
        let log = "WARNING: 0:1: 'x' : something\nERROR: 0:12: 'while' : This type of loop is not allowed\nERROR: 0:13: '' : compilation terminated\n";
        let (line, msg, tok) = first_error(log).unwrap();
        assert_eq!(line, Some(12));
        assert_eq!(msg, "'while' : This type of loop is not allowed");
        assert_eq!(tok, "while");
    }

    #[test]
    fn translates_a_minimal_fragment_shader() {
        let src = "precision mediump float;\nuniform vec4 color;\nvoid main() { gl_FragColor = color; }\n";
        let t = translate(Stage::Fragment, "c.frag", src, &Tier::min(), &[]).unwrap();
        assert!(t.code.contains("gl_FragColor"), "{}", t.code);
        assert!(
            t.uniform_names.contains_key("color"),
            "{:?}",
            t.uniform_names
        );
    }

    /// WebGL 1.0 §6.44 allows `__` in names; the translation and its maps name them as the page
    /// did, and an error about one quotes the page's name.
    #[test]
    fn double_underscore_names_compile_and_keep_the_pages_name() {
        let src = "precision mediump float;\nuniform vec4 my__color;\n#define K__2 2.0\nvoid main() { gl_FragColor = my__color * K__2; }\n";
        let t = translate(Stage::Fragment, "u.frag", src, &Tier::min(), &[]).unwrap();
        assert_eq!(
            t.uniform_names.get("my__color").map(String::as_str),
            Some("_umy__color"),
            "{:?}",
            t.uniform_names
        );
        assert!(t.code.contains("_umy__color"), "{}", t.code);
        let bad = "precision mediump float;\nuniform vec4 my__color;\nvoid main() { gl_FragColor = my__color + no__such; }\n";
        let e = translate(Stage::Fragment, "u.frag", bad, &Tier::min(), &[]).unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("no__such"), "{e}");
    }

    #[test]
    fn extensions_need_the_tier_and_the_page() {
        let src = "#extension GL_OES_standard_derivatives : require\nprecision mediump float;\nvarying vec2 v;\nvoid main() { gl_FragColor = vec4(dFdx(v), 0.0, 1.0); }\n";
        let d = Tier::desktop();
        assert!(translate(
            Stage::Fragment,
            "d.frag",
            src,
            &d,
            &[Extension::OES_standard_derivatives]
        )
        .is_ok());
        let e = translate(Stage::Fragment, "d.frag", src, &d, &[]).unwrap_err();
        assert_eq!(e.rule.map(|r| r.id), Some("shader-extension"), "{e}");
        let e = translate(
            Stage::Fragment,
            "d.frag",
            src,
            &Tier::min(),
            &[Extension::OES_standard_derivatives],
        )
        .unwrap_err();
        assert_eq!(e.rule.map(|r| r.id), Some("shader-extension"), "{e}");
    }

    #[test]
    fn index_errors_name_what_was_indexed() {
        let t = Tier::min();
        let fs = |body: &str| {
            format!("precision mediump float;\nuniform int k;\nuniform sampler2D s[2];\nuniform vec4 u[2];\nvarying vec4 v[2];\nvoid main() {{\n vec4 l[2];\n l[0] = vec4(0.0); l[1] = l[0];\n gl_FragColor = {body};\n}}\n")
        };
        let rule = |body: &str| {
            translate(Stage::Fragment, "i.frag", &fs(body), &t, &[])
                .unwrap_err()
                .rule
                .map(|r| r.id)
        };
        assert_eq!(
            rule("texture2D(s[k], vec2(0.0))"),
            Some("sampler-index-constant")
        );
        assert_eq!(rule("u[k]"), Some("fragment-index-constant"));
        assert_eq!(rule("v[k]"), Some("fragment-index-constant"));
        assert_eq!(rule("l[k]"), Some("array-index-constant"));
        let e = translate(Stage::Fragment, "i.frag", &fs("u[k]"), &t, &[]).unwrap_err();
        assert_eq!(e.line, Some(9));
        // Derivatives with the #extension but without the page enabling it.
        let src = "#extension GL_OES_standard_derivatives : enable\nprecision mediump float;\nvarying vec2 w;\nvoid main() { gl_FragColor = vec4(dFdx(w), 0.0, 1.0); }\n";
        let e = translate(Stage::Fragment, "d.frag", src, &Tier::desktop(), &[]).unwrap_err();
        assert_eq!(
            e.rule.map(|r| r.id),
            Some("ext-standard-derivatives"),
            "{e}"
        );
    }
}
