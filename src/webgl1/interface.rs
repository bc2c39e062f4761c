//! The global interface of a GLSL ES 1.00 shader: its `attribute`, `uniform` and `varying`
//! declarations, with their types, array sizes and whether they are statically used.
//!
//! It reads the source *as the page wrote it*, with the one GLSL reader portloss has
//! ([`super::essl`], which also reads ANGLE's translation), preprocessed with the macros ANGLE
//! defines for the page's tier and extensions, so `#if` branches are the ones ANGLE takes and
//! lines are the page's. It serves the link-time checks ([`super::link`]) and varying packing
//! ([`super::packing`]). A variable is *statically used* when an expression names it (GLSL ES
//! 1.00: reachable or not, any reference counts; a local that shadows it does not).

use super::angle::Stage;
use super::essl::ast::ExprKind;
use super::essl::types::{self, SymbolKind, Type};
use super::essl::{self, Origin};
use std::collections::HashSet;
use std::fmt;

/// Storage qualifier of a global interface variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Qualifier {
    Attribute,
    Uniform,
    Varying,
}

impl Qualifier {
    pub fn name(self) -> &'static str {
        match self {
            Qualifier::Attribute => "attribute",
            Qualifier::Uniform => "uniform",
            Qualifier::Varying => "varying",
        }
    }
}

/// A GLSL ES 1.00 type as far as the interface checks need it.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum GlslType {
    Float,
    /// `vec2`..`vec4` (the size).
    Vec(u8),
    Int,
    IVec(u8),
    Bool,
    BVec(u8),
    /// `mat2`..`mat4` (the size).
    Mat(u8),
    Sampler2D,
    SamplerCube,
    /// A user struct (by name), or a type this parser does not know.
    Other(String),
}

impl GlslType {
    /// The type of a checked expression or declaration (a struct by its name).
    fn of(ty: &Type) -> GlslType {
        match ty {
            Type::Float => GlslType::Float,
            Type::Vec(n) => GlslType::Vec(*n),
            Type::Int => GlslType::Int,
            Type::IVec(n) => GlslType::IVec(*n),
            Type::Bool => GlslType::Bool,
            Type::BVec(n) => GlslType::BVec(*n),
            Type::Mat(n) => GlslType::Mat(*n),
            Type::Sampler2D => GlslType::Sampler2D,
            Type::SamplerCube => GlslType::SamplerCube,
            Type::Struct(s) => GlslType::Other(s.name.clone()),
            other => GlslType::Other(other.name()),
        }
    }

    pub fn is_sampler(&self) -> bool {
        matches!(self, GlslType::Sampler2D | GlslType::SamplerCube)
    }

    /// Components of one row (column vector) of the type: 1 for scalars, n for vectors and for
    /// the columns of an n×n matrix.
    pub fn components(&self) -> u32 {
        match self {
            GlslType::Vec(n) | GlslType::IVec(n) | GlslType::BVec(n) | GlslType::Mat(n) => {
                *n as u32
            }
            _ => 1,
        }
    }

    /// Number of column vectors: n for `matN`, else 1.
    pub fn columns(&self) -> u32 {
        match self {
            GlslType::Mat(n) => *n as u32,
            _ => 1,
        }
    }
}

impl fmt::Display for GlslType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GlslType::Float => write!(f, "float"),
            GlslType::Vec(n) => write!(f, "vec{n}"),
            GlslType::Int => write!(f, "int"),
            GlslType::IVec(n) => write!(f, "ivec{n}"),
            GlslType::Bool => write!(f, "bool"),
            GlslType::BVec(n) => write!(f, "bvec{n}"),
            GlslType::Mat(n) => write!(f, "mat{n}"),
            GlslType::Sampler2D => write!(f, "sampler2D"),
            GlslType::SamplerCube => write!(f, "samplerCube"),
            GlslType::Other(s) => write!(f, "{s}"),
        }
    }
}

/// One declared interface variable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Variable {
    pub qualifier: Qualifier,
    pub ty: GlslType,
    pub name: String,
    /// `Some(n)` for `name[n]`.
    pub array_size: Option<u32>,
    /// `lowp`/`mediump`/`highp` when written in the declaration.
    pub precision: Option<String>,
    /// 1-based source line of the declared name.
    pub line: u32,
    /// The name appears as a token outside its declaration.
    pub statically_used: bool,
}

impl Variable {
    /// Array size, 1 for a non-array.
    pub fn count(&self) -> u32 {
        self.array_size.unwrap_or(1)
    }

    /// The type as written, with the array suffix: `vec2[3]`.
    pub fn type_string(&self) -> String {
        match self.array_size {
            Some(n) => format!("{}[{n}]", self.ty),
            None => self.ty.to_string(),
        }
    }
}

/// The interface of one shader.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Interface {
    pub variables: Vec<Variable>,
}

impl Interface {
    pub fn of(&self, q: Qualifier) -> impl Iterator<Item = &Variable> {
        self.variables.iter().filter(move |v| v.qualifier == q)
    }

    pub fn get(&self, q: Qualifier, name: &str) -> Option<&Variable> {
        self.of(q).find(|v| v.name == name)
    }

    pub fn attributes(&self) -> impl Iterator<Item = &Variable> {
        self.of(Qualifier::Attribute)
    }

    pub fn uniforms(&self) -> impl Iterator<Item = &Variable> {
        self.of(Qualifier::Uniform)
    }

    pub fn varyings(&self) -> impl Iterator<Item = &Variable> {
        self.of(Qualifier::Varying)
    }
}

/// Where and why the source could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct ParseError {
    pub line: u32,
    pub message: String,
}

/// The interface of a page's `stage` shader `source`, read by [`essl`] as ANGLE reads it (the
/// macros of `origin`, an [`Origin::Page`]): every global attribute, uniform and varying, in
/// order, with the lines of the page's source.
pub fn parse(source: &str, stage: Stage, origin: &Origin) -> Result<Interface, ParseError> {
    let unread = |e: essl::EsslError| ParseError {
        line: e.line,
        message: e.message,
    };
    let mut shader = essl::parse_page(source, origin).map_err(unread)?;
    let checked = types::check(&mut shader, stage).map_err(unread)?;
    let qualifier = |kind| match kind {
        SymbolKind::Attribute => Some(Qualifier::Attribute),
        SymbolKind::Varying => Some(Qualifier::Varying),
        SymbolKind::Uniform => Some(Qualifier::Uniform),
        _ => None,
    };
    let mut used = HashSet::new();
    shader.walk(&mut |e| {
        if let (ExprKind::Ident(name), Some(q)) = (&e.kind, e.symbol.and_then(qualifier)) {
            used.insert((q, name.clone()));
        }
    });
    let variables = checked
        .interface
        .into_iter()
        .filter_map(|v| {
            let qualifier = qualifier(v.kind)?;
            let (ty, array_size) = match &v.ty {
                Type::Array(element, n) => (GlslType::of(element), Some(*n)),
                t => (GlslType::of(t), None),
            };
            Some(Variable {
                qualifier,
                ty,
                statically_used: used.contains(&(qualifier, v.name.clone())),
                name: v.name,
                array_size,
                precision: v.written_precision.map(|p| p.name().to_string()),
                line: v.line,
            })
        })
        .collect();
    Ok(Interface { variables })
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAGE: Origin = Origin::Page {
        fragment_precision_high: true,
        extension_macros: Vec::new(),
    };

    #[test]
    fn conditions_decided_by_the_sources_defines_leave_text_out() {
        let src = |slices: u32| {
            format!(
                "#define SLICES {slices}\n#ifndef SLICES\n#define SLICES 16\n#endif\n\
                 uniform sampler2D a;\n#if SLICES > 8\nuniform sampler2D b;\n#elif SLICES == 8\n\
                 uniform sampler2D c;\n#else\nuniform sampler2D d;\n#endif\n\
                 #ifdef GL_FRAGMENT_PRECISION_HIGH\nuniform sampler2D e;\n#else\nuniform sampler2D f;\n#endif\n\
                 void main() {{ }}\n"
            )
        };
        let page = |highp| Origin::Page {
            fragment_precision_high: highp,
            extension_macros: vec![],
        };
        let names = |slices, highp| {
            let i = parse(&src(slices), Stage::Fragment, &page(highp)).unwrap();
            i.uniforms().map(|v| v.name.clone()).collect::<Vec<_>>()
        };
        assert_eq!(names(16, true), ["a", "b", "e"]);
        assert_eq!(names(8, true), ["a", "c", "e"]);
        // A macro of the implementation: defined as ANGLE defines it for the tier.
        assert_eq!(names(4, false), ["a", "d", "f"]);
        // Without the source's own #define the #ifndef supplies it.
        let i = parse(
            &src(8).replacen("#define SLICES 8\n", "", 1),
            Stage::Fragment,
            &page(true),
        )
        .unwrap();
        assert_eq!(i.uniforms().count(), 3);
        assert!(i.get(Qualifier::Uniform, "b").is_some());
    }

    #[test]
    fn declarations_with_several_names_arrays_and_precision() {
        let src = r#"
            #version 100
            #define N 3
            #define TWO_N (N * 2)
            #define F(x) x
            precision mediump float; // default
            const int K = 2, K2 = K * (1 + 1);
            attribute vec4 a_pos;
            attribute mat3 a_m; /* a comment with varying vec4 fake; */
            uniform highp sampler2D u_tex[4];
            uniform samplerCube u_env;
            uniform float u_unused;
            varying vec2 v_a, v_b[2];
            varying lowp vec3 v_c[N];
            invariant varying float v_d[K];
            uniform vec4 u_k[K2 + TWO_N - 1];
            struct S { float x; };
            uniform S u_s;
            void main() { gl_Position = a_pos + vec4(v_a, v_b[1]) + texture2D(u_tex[0], v_a) * a_m[0].x; }
        "#;
        let i = parse(src, Stage::Vertex, &PAGE).unwrap();
        let names: Vec<_> = i.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "a_pos", "a_m", "u_tex", "u_env", "u_unused", "v_a", "v_b", "v_c", "v_d", "u_k",
                "u_s"
            ]
        );
        let t = i.get(Qualifier::Uniform, "u_tex").unwrap();
        assert_eq!(
            (t.ty.clone(), t.array_size, t.statically_used),
            (GlslType::Sampler2D, Some(4), true)
        );
        assert_eq!(t.precision.as_deref(), Some("highp"));
        assert!(!i.get(Qualifier::Uniform, "u_env").unwrap().statically_used);
        assert!(
            !i.get(Qualifier::Uniform, "u_unused")
                .unwrap()
                .statically_used
        );
        let vb = i.get(Qualifier::Varying, "v_b").unwrap();
        assert_eq!((vb.ty.clone(), vb.array_size), (GlslType::Vec(2), Some(2)));
        assert_eq!(
            i.get(Qualifier::Varying, "v_c").unwrap().array_size,
            Some(3)
        );
        assert_eq!(
            i.get(Qualifier::Varying, "v_d").unwrap().array_size,
            Some(2)
        );
        assert_eq!(
            i.get(Qualifier::Uniform, "u_k").unwrap().array_size,
            Some(9)
        );
        assert!(!i.get(Qualifier::Varying, "v_c").unwrap().statically_used);
        assert_eq!(
            i.get(Qualifier::Attribute, "a_m").unwrap().ty,
            GlslType::Mat(3)
        );
        assert_eq!(
            i.get(Qualifier::Uniform, "u_s").unwrap().ty,
            GlslType::Other("S".into())
        );
        assert_eq!(i.get(Qualifier::Attribute, "a_pos").unwrap().line, 8);
    }

    #[test]
    fn functions_and_comments_do_not_confuse_it() {
        let src = "precision mediump float;\nvarying vec2 v; // varying vec4 w;\nvec4 f(vec2 x) { return vec4(x, 0.0, 1.0); }\nuniform sampler2D s;\nvoid main() { gl_FragColor = f(v); }\n";
        let i = parse(src, Stage::Fragment, &PAGE).unwrap();
        assert_eq!(i.variables.len(), 2);
        assert!(i.get(Qualifier::Varying, "v").unwrap().statically_used);
        assert!(!i.get(Qualifier::Uniform, "s").unwrap().statically_used);
        assert_eq!(i.get(Qualifier::Uniform, "s").unwrap().line, 4);
    }

    /// A local that shadows a uniform is no use of it; `struct S {...}, a;` (an empty
    /// declaration, then a declarator) and an `#extension` after code are read as ANGLE reads
    /// them.
    #[test]
    fn shadowing_empty_declarations_and_late_directives() {
        let src = "precision mediump float;\nuniform float u;\nuniform float w;\nstruct S { float m; }, a;\nvoid main() { float u = 1.0; a.m = u + w; gl_FragColor = vec4(a.m); }\n#pragma optimize(off)\n";
        let i = parse(src, Stage::Fragment, &PAGE).unwrap();
        assert!(!i.get(Qualifier::Uniform, "u").unwrap().statically_used);
        assert!(i.get(Qualifier::Uniform, "w").unwrap().statically_used);
    }
}
