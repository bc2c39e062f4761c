//! Link-time checks of a WebGL 1 program that ANGLE's per-shader validation does not make (or
//! does not make by the spec): varyings used by the fragment shader declared by the vertex shader
//! with the same type, varying packing by GLSL ES 1.00 Appendix A §7 against
//! MAX_VARYING_VECTORS, sampler counts per stage and combined, attribute slots
//! ([`check_link`]), and the uniforms each shader uses packed against its stage's
//! MAX_*_UNIFORM_VECTORS ([`check_uniforms`]).
//!
//! [`check_link`] reads the sources *as the page wrote them* ([`super::interface`], with the
//! macros ANGLE defined for them);
//! [`check_uniforms`] reads ANGLE's translation, where every name is resolved
//! ([`super::uniforms`]).

use super::angle::{self, ShaderError, Stage};
use super::essl::EsslError;
use super::interface::{self, Interface, Qualifier, Variable};
use super::packing::{self, PackVar, Packing};
use super::rules::{self, Rule};
use super::uniforms;
use crate::profile::{Extension, Tier};
use crate::shaders::include::{self, ShaderSource};
use std::fmt;

/// What a successful link check found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkInfo {
    /// Rows of the varying grid in use after packing (of `tier.max_varying_vectors`).
    pub varying_rows: u32,
    pub varying_packing: Packing,
    /// Samplers statically used by the vertex shader (arrays count their size).
    pub vertex_samplers: u32,
    /// Samplers statically used by the fragment shader.
    pub fragment_samplers: u32,
    /// Vertex + fragment.
    pub combined_samplers: u32,
    /// Attribute slots of the statically used attributes (a matN takes N).
    pub attribute_slots: u32,
    /// When portloss could not read a source (which ANGLE accepted), what it could not read:
    /// then no link check was made (a program is not refused for portloss's own failure) and
    /// every count above is 0.
    pub unread: Option<String>,
}

/// A program a WebGL 1 implementation with this tier would refuse to link.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct LinkError {
    /// The rule broken (`rules::VARYING_PACKING`, `rules::MAX_FRAGMENT_SAMPLERS`, ...).
    pub rule: &'static Rule,
    /// The file(s) the error is about.
    pub files: Vec<String>,
    pub tier: String,
    /// The limit broken, by its GL name, with the tier's value.
    pub limit: Option<(&'static str, u32)>,
    /// The variable concerned, when there is one.
    pub variable: Option<String>,
    pub message: String,
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: link: {}", self.files.join(" + "), self.message)?;
        if let Some((name, value)) = self.limit {
            write!(f, " ({name} = {value} in tier {})", self.tier)?;
        }
        write!(f, " [rule: {}]", self.rule)
    }
}

fn samplers(i: &Interface) -> u32 {
    i.uniforms()
        .filter(|v| v.statically_used && v.ty.is_sampler())
        .map(Variable::count)
        .sum()
}

fn attribute_slots(i: &Interface) -> u32 {
    i.attributes()
        .filter(|v| v.statically_used)
        .map(|v| v.ty.columns() * v.count())
        .sum()
}

fn same_type(a: &Variable, b: &Variable) -> bool {
    a.ty == b.ty && a.array_size == b.array_size
}

/// Check that a vertex and a fragment shader would link under `tier`.
// A link error is rare and carries everything a report needs; boxing it buys nothing here.
#[allow(clippy::result_large_err)]
pub fn check_link(
    vs_label: &str,
    vs_source: &str,
    fs_label: &str,
    fs_source: &str,
    tier: &Tier,
    enabled: &[Extension],
) -> Result<LinkInfo, LinkError> {
    let err = |rule, files: &[&str], limit, variable: Option<&str>, message: String| LinkError {
        rule,
        files: files.iter().map(|s| s.to_string()).collect(),
        tier: tier.name.clone(),
        limit,
        variable: variable.map(str::to_string),
        message,
    };
    let origin = angle::page_origin(tier, enabled);
    let read = |label: &str, src: &str, stage| {
        interface::parse(src, stage, &origin)
            .map_err(|e| format!("line {} of {label}: {}", e.line, e.message))
    };
    let (vs, fs) = match (
        read(vs_label, vs_source, Stage::Vertex),
        read(fs_label, fs_source, Stage::Fragment),
    ) {
        (Ok(vs), Ok(fs)) => (vs, fs),
        (Err(why), _) | (_, Err(why)) => {
            return Ok(LinkInfo {
                varying_rows: 0,
                varying_packing: Packing {
                    rows_used: 0,
                    components_used: 0,
                    max_vectors: tier.max_varying_vectors,
                    placements: Vec::new(),
                },
                vertex_samplers: 0,
                fragment_samplers: 0,
                combined_samplers: 0,
                attribute_slots: 0,
                unread: Some(format!(
                    "portloss could not read {why}, so the link checks were not made"
                )),
            })
        }
    };
    let both = [vs_label, fs_label];

    // Varyings the fragment shader uses, declared by the vertex shader with the same type.
    let mut used = Vec::new();
    for f in fs.varyings().filter(|v| v.statically_used) {
        match vs.get(Qualifier::Varying, &f.name) {
            None => {
                return Err(err(
                    &rules::VARYING_DECLARED,
                    &both,
                    None,
                    Some(&f.name),
                    format!(
                        "varying '{}' ({}) is used by {fs_label} (line {}) but not declared by {vs_label}",
                        f.name,
                        f.type_string(),
                        f.line
                    ),
                ))
            }
            Some(v) if !same_type(v, f) => {
                return Err(err(
                    &rules::VARYING_TYPE_MATCH,
                    &both,
                    None,
                    Some(&f.name),
                    format!(
                        "varying '{}' is {} in {vs_label} (line {}) but {} in {fs_label} (line {})",
                        f.name,
                        v.type_string(),
                        v.line,
                        f.type_string(),
                        f.line
                    ),
                ))
            }
            Some(_) => used.push(PackVar::from(f)),
        }
    }

    // Uniforms declared in both shaders share one location: same type.
    for f in fs.uniforms() {
        if let Some(v) = vs.get(Qualifier::Uniform, &f.name) {
            if !same_type(v, f) {
                return Err(err(
                    &rules::UNIFORM_TYPE_MATCH,
                    &both,
                    None,
                    Some(&f.name),
                    format!(
                        "uniform '{}' is {} in {vs_label} (line {}) but {} in {fs_label} (line {})",
                        f.name,
                        v.type_string(),
                        v.line,
                        f.type_string(),
                        f.line
                    ),
                ));
            }
        }
    }

    let packing = packing::pack(&used, tier.max_varying_vectors, &tier.name).map_err(|e| {
        err(
            &rules::VARYING_PACKING,
            &both,
            Some(("MAX_VARYING_VECTORS", tier.max_varying_vectors)),
            Some(&e.variable),
            format!(
                "varying '{}' ({}) does not fit after packing the {} varyings {fs_label} uses \
                 (an unpacked count would need {} rows)",
                e.variable,
                e.ty,
                used.len(),
                e.unpacked_rows
            ),
        )
    })?;

    let vertex_samplers = samplers(&vs);
    let fragment_samplers = samplers(&fs);
    if fragment_samplers > tier.max_texture_image_units {
        return Err(err(
            &rules::MAX_FRAGMENT_SAMPLERS,
            &[fs_label],
            Some(("MAX_TEXTURE_IMAGE_UNITS", tier.max_texture_image_units)),
            None,
            format!("{fragment_samplers} samplers used by the fragment shader"),
        ));
    }
    if vertex_samplers > tier.max_vertex_texture_image_units {
        return Err(err(
            &rules::MAX_VERTEX_SAMPLERS,
            &[vs_label],
            Some((
                "MAX_VERTEX_TEXTURE_IMAGE_UNITS",
                tier.max_vertex_texture_image_units,
            )),
            None,
            format!("{vertex_samplers} samplers used by the vertex shader"),
        ));
    }
    let combined_samplers = vertex_samplers + fragment_samplers;
    if combined_samplers > tier.max_combined_texture_image_units {
        return Err(err(
            &rules::MAX_COMBINED_SAMPLERS,
            &both,
            Some((
                "MAX_COMBINED_TEXTURE_IMAGE_UNITS",
                tier.max_combined_texture_image_units,
            )),
            None,
            format!(
                "{combined_samplers} samplers used by both shaders ({vertex_samplers} vertex + \
                 {fragment_samplers} fragment)"
            ),
        ));
    }

    let slots = attribute_slots(&vs);
    if slots > tier.max_vertex_attribs {
        return Err(err(
            &rules::MAX_ATTRIBUTE_SLOTS,
            &[vs_label],
            Some(("MAX_VERTEX_ATTRIBS", tier.max_vertex_attribs)),
            None,
            format!("the attributes used by the vertex shader take {slots} slots"),
        ));
    }

    Ok(LinkInfo {
        varying_rows: packing.rows_used,
        varying_packing: packing,
        vertex_samplers,
        fragment_samplers,
        combined_samplers,
        attribute_slots: slots,
        unread: None,
    })
}

/// What [`check_uniforms`] counted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum UniformCount {
    /// The uniforms the shader uses, packed: they fit.
    Used(Packing),
    /// ANGLE's translation could not be read (`unread`: the line and why), so the uniforms the
    /// shader uses were not counted. A shader is not refused for portloss's own failure to read
    /// it.
    Unread { unread: EsslError },
}

impl UniformCount {
    /// The packing of the uniforms the shader uses, when they could be told.
    pub fn used(&self) -> Option<&Packing> {
        match self {
            UniformCount::Used(p) => Some(p),
            UniformCount::Unread { .. } => None,
        }
    }

    /// What a report says when the translation was not read: what was not read and what was
    /// counted instead. `None` when it was read.
    pub fn warning(&self) -> Option<String> {
        let UniformCount::Unread { unread } = self else {
            return None;
        };
        Some(format!(
            "portloss could not read {unread}, so it cannot tell which uniforms the shader uses: \
             its uniforms were not counted against the stage's limit"
        ))
    }
}

/// Check that the uniforms a shader uses fit its stage's MAX_VERTEX_UNIFORM_VECTORS or
/// MAX_FRAGMENT_UNIFORM_VECTORS by the GLSL ES 1.00 Appendix A §7 packing, as a browser's link
/// does. `code` is ANGLE's translation of the shader (`label`). Only the uniforms the shader
/// statically uses count, so the result is the same in every program the shader is linked into:
/// `portloss check FILE`, which has no program, checks a single shader this way. A translation
/// portloss cannot read is not refused ([`UniformCount::Unread`]).
#[allow(clippy::result_large_err)]
pub fn check_uniforms(
    stage: Stage,
    label: &str,
    code: &str,
    tier: &Tier,
) -> Result<UniformCount, LinkError> {
    let (name, max) = match stage {
        Stage::Vertex => (
            "MAX_VERTEX_UNIFORM_VECTORS",
            tier.max_vertex_uniform_vectors,
        ),
        Stage::Fragment => (
            "MAX_FRAGMENT_UNIFORM_VECTORS",
            tier.max_fragment_uniform_vectors,
        ),
    };
    let used = match uniforms::used(code, stage) {
        Ok(used) => used,
        Err(unread) => return Ok(UniformCount::Unread { unread }),
    };
    packing::pack(&used, max, &tier.name)
        .map(UniformCount::Used)
        .map_err(|e| LinkError {
            rule: &rules::UNIFORM_PACKING,
            files: vec![label.to_string()],
            tier: tier.name.clone(),
            limit: Some((name, max)),
            variable: Some(e.variable.clone()),
            message: format!(
                "uniform '{}' ({}) does not fit after packing the uniforms {label} uses ({} \
                 in all; an unpacked count would need {} rows)",
                e.variable,
                e.ty,
                used.len(),
                e.unpacked_rows
            ),
        })
}

impl LinkError {
    /// This error as `check FILE` reports a single shader's: its message (starting `link:`),
    /// the limit and the rule.
    pub fn to_shader_error(&self, stage: Stage) -> ShaderError {
        let mut message = format!("link: {}", self.message);
        if let Some((name, value)) = self.limit {
            message.push_str(&format!(" ({name} = {value} in tier {})", self.tier));
        }
        ShaderError {
            file: self.files.join(" + "),
            stage,
            line: None,
            message,
            log: String::new(),
            rule: Some(self.rule),
        }
    }
}

/// A link check's error in original lines: every `LABEL (line N)` of either source, and a
/// parse error's leading `line N` of its one file.
pub fn link_error_in_sources(
    mut link: LinkError,
    vs: &ShaderSource,
    fs: &ShaderSource,
) -> LinkError {
    for source in [vs, fs] {
        link.message = include::rewrite_labelled_lines(&link.message, source);
    }
    if let ([file], Some(rest)) = (link.files.as_slice(), link.message.strip_prefix("line ")) {
        let source = if *file == vs.label { vs } else { fs };
        link.message = include::rewrite_leading_line(rest, source);
    }
    link
}

#[cfg(test)]
mod tests {
    use super::*;

    const VS: &str = "attribute vec4 p; attribute mat4 m; varying vec2 uv; void main() { uv = p.xy; gl_Position = m * p; }";

    #[test]
    fn a_simple_program_links_and_reports_counts() {
        let fs = "precision mediump float; varying vec2 uv; uniform sampler2D t[3]; uniform sampler2D unused;\n\
                  void main() { gl_FragColor = texture2D(t[0], uv) + texture2D(t[2], uv); }";
        let info = check_link("a.vert", VS, "a.frag", fs, &Tier::min(), &[]).unwrap();
        assert_eq!(info.varying_rows, 1);
        assert_eq!(
            (
                info.vertex_samplers,
                info.fragment_samplers,
                info.combined_samplers
            ),
            (0, 3, 3)
        );
        assert_eq!(info.attribute_slots, 5);
    }

    #[test]
    fn varying_type_mismatch_and_unused_undeclared_varying() {
        let fs = "precision mediump float; varying vec3 uv; void main() { gl_FragColor = vec4(uv, 1.0); }";
        let e = check_link("a.vert", VS, "a.frag", fs, &Tier::min(), &[]).unwrap_err();
        assert_eq!(e.rule.id, "varying-type-match");
        assert!(e.to_string().contains("vec2 in a.vert"), "{e}");
        // Declared but not used by the fragment shader: no requirement on the vertex shader.
        let fs = "precision mediump float; varying vec4 other; void main() { gl_FragColor = vec4(1.0); }";
        assert!(check_link("a.vert", VS, "a.frag", fs, &Tier::min(), &[]).is_ok());
    }

    #[test]
    fn vertex_texture_fetch_needs_vertex_units() {
        let vs = "attribute vec4 p; uniform sampler2D h; void main() { gl_Position = p + texture2D(h, p.xy); }";
        let fs = "precision mediump float; void main() { gl_FragColor = vec4(1.0); }";
        let e = check_link("h.vert", vs, "h.frag", fs, &Tier::min(), &[]).unwrap_err();
        assert_eq!(e.rule.id, "max-vertex-samplers");
        assert_eq!(e.limit, Some(("MAX_VERTEX_TEXTURE_IMAGE_UNITS", 0)));
        assert_eq!(e.files, ["h.vert"]);
        assert!(check_link("h.vert", vs, "h.frag", fs, &Tier::desktop(), &[]).is_ok());
    }

    #[test]
    fn attributes_count_matrix_columns() {
        let vs = "attribute mat4 a; attribute mat4 b; attribute vec4 c; void main() { gl_Position = a * b * c; }";
        let fs = "precision mediump float; void main() { gl_FragColor = vec4(1.0); }";
        let e = check_link("m.vert", vs, "m.frag", fs, &Tier::min(), &[]).unwrap_err();
        assert_eq!(e.rule.id, "max-attribute-slots");
        assert!(e.to_string().contains("9 slots"), "{e}");
        assert_eq!(
            check_link("m.vert", vs, "m.frag", fs, &Tier::desktop(), &[])
                .unwrap()
                .attribute_slots,
            9
        );
    }

    #[test]
    #[allow(clippy::result_large_err)]
    fn uniforms_count_when_used_and_packed_by_the_spec() {
        use crate::webgl1::angle::translate;
        let check = |src: &str| {
            let t = translate(Stage::Vertex, "u.vert", src, &Tier::min(), &[]).unwrap();
            check_uniforms(Stage::Vertex, "u.vert", &t.code, &Tier::min())
        };
        // An unused vec4[5000] is not counted; a used one does not fit 128 rows.
        let unused = "uniform vec4 big[5000]; attribute vec4 p; void main() { gl_Position = p; }";
        let rows = |src: &str| check(src).unwrap().used().unwrap().rows_used;
        assert_eq!(rows(unused), 0);
        let used =
            "uniform vec4 big[5000]; attribute vec4 p; void main() { gl_Position = p + big[1]; }";
        let e = check(used).unwrap_err();
        assert_eq!(e.rule.id, "uniform-packing");
        assert_eq!(e.limit, Some(("MAX_VERTEX_UNIFORM_VECTORS", 128)));
        assert_eq!(e.variable.as_deref(), Some("big"));
        assert!(e.to_string().contains("vec4[5000]"), "{e}");
        let s = e.to_shader_error(Stage::Vertex);
        assert!(
            s.message.starts_with("link: uniform 'big'"),
            "{}",
            s.message
        );
        assert!(s
            .message
            .contains("MAX_VERTEX_UNIFORM_VECTORS = 128 in tier min"));
        // A float array takes one column of consecutive rows; single floats share rows: 200 of
        // them fit 128 rows (a count of one row each would refuse them), filling column 0 then
        // column 1.
        let floats =
            "uniform float f[128]; attribute vec4 p; void main() { gl_Position = p * f[0]; }";
        assert_eq!(rows(floats), 128);
        let scalars: String = (0..200)
            .map(|i| format!("uniform float f{i};\n"))
            .collect::<String>()
            + "attribute vec4 p; void main() { gl_Position = p * ("
            + &(0..200)
                .map(|i| format!("f{i}"))
                .collect::<Vec<_>>()
                .join(" + ")
            + "); }";
        let p = check(&scalars).unwrap().used().unwrap().clone();
        assert_eq!((p.rows_used, p.components_used), (128, 200));
    }

    #[test]
    #[allow(clippy::result_large_err)]
    fn a_translation_portloss_cannot_read_is_not_refused() {
        let tier = Tier::min();
        // Not ESSL: not counted, and not refused, even with more uniforms than the tier has.
        let code = "uniform highp vec4 _ua[400];\nvoid main(){ @ }\n";
        let count = check_uniforms(Stage::Fragment, "x.frag", code, &tier).unwrap();
        let UniformCount::Unread { unread } = &count else {
            panic!("{count:?}")
        };
        assert_eq!(unread.line, 2);
        let w = count.warning().unwrap();
        assert!(
            w.contains("line 2 of ANGLE's translation") && w.contains("not counted"),
            "{w}"
        );
    }

    #[test]
    #[allow(clippy::result_large_err)]
    fn emulated_builtins_are_read_and_their_uniforms_counted() {
        use crate::webgl1::angle::translate;
        let fs = "precision mediump float;\nuniform vec2 y;\nuniform vec2 x;\n\
                  void main() { gl_FragColor = vec4(atan(y, x), 0.0, 1.0); }\n";
        let t = translate(Stage::Fragment, "a.frag", fs, &Tier::min(), &[]).unwrap();
        assert!(t.code.contains("atan_emu"), "{}", t.code);
        let count = check_uniforms(Stage::Fragment, "a.frag", &t.code, &Tier::min()).unwrap();
        assert_eq!(
            count.used().map(|p| p.components_used),
            Some(4),
            "{count:?}"
        );
        assert_eq!(count.warning(), None);
    }
}
