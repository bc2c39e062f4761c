//! A reader of the ESSL 1.00 that ANGLE emits for a WebGL 1 shader (its `Output::Essl`
//! translation, the text the driver compiles): a preprocessor ([`preprocess`]) and lexer, a
//! parser into a syntax tree ([`ast`]), and a type checker ([`types`]) that gives every
//! expression its type, its precision (GLSL ES 1.00 §4.5.2) and, for a variable, what kind of
//! variable it names.
//!
//! ANGLE's output is a regular subset of the language: a precision on every declaration of a
//! float, int or sampler, fully parenthesized expressions, constants folded, loops in the WebGL
//! form, and, where ANGLE emulates a built-in, helper functions of its own written with
//! comments and macros (`emu_precision`, under `#if defined(GL_FRAGMENT_PRECISION_HIGH)`). The
//! reader covers the whole language such output can hold (the preprocessor, every statement
//! and operator of GLSL ES 1.00, structs, arrays, the built-in functions and variables of
//! WebGL 1 and its extensions), and refuses anything else with the line it stopped at, never
//! guessing.
//!
//! It serves the precision transform ([`super::precision`]) and the count of the uniforms a
//! shader uses ([`super::uniforms`]), and, with the macros ANGLE defines for a page
//! ([`Origin::Page`]), it reads the page's own source for the link checks
//! ([`super::interface`]): one reader for both texts.

pub mod ast;
mod lex;
mod parse;
mod preprocess;
pub mod types;

pub use lex::strip_comments;
pub use parse::{parse, parse_page};

/// Whose text is read, which decides the macros defined before its first line (GLSL ES 1.00
/// §3.4) besides `GL_ES`, `__VERSION__`, `__LINE__` and `__FILE__`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// ANGLE's translation, as the host driver compiles it: `GL_FRAGMENT_PRECISION_HIGH` (the
    /// driver has fragment highp); its leading `#extension`/`#pragma` lines are kept for the
    /// printer, and a later one is an error (ANGLE writes none).
    Translation,
    /// A page's source, as ANGLE reads it for a tier and the extensions the page enabled (see
    /// `webgl1::angle::page_origin`): `GL_FRAGMENT_PRECISION_HIGH` when the tier has fragment
    /// highp, and one macro per extension (`GL_OES_standard_derivatives`, ...). `#extension`
    /// and `#pragma` lines may stand anywhere.
    Page {
        fragment_precision_high: bool,
        extension_macros: Vec<&'static str>,
    },
}

impl Origin {
    /// The macros defined to 1 before the first line, besides the language's own.
    fn predefined(&self) -> Vec<&'static str> {
        match self {
            Origin::Translation => vec!["GL_FRAGMENT_PRECISION_HIGH"],
            Origin::Page {
                fragment_precision_high,
                extension_macros,
            } => {
                let mut m = extension_macros.clone();
                if *fragment_precision_high {
                    m.push("GL_FRAGMENT_PRECISION_HIGH");
                }
                m
            }
        }
    }
}

use std::fmt;

/// Where and why ANGLE's output could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EsslError {
    /// 1-based line of the translated text.
    pub line: u32,
    pub message: String,
}

impl fmt::Display for EsslError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {} of ANGLE's translation: {}",
            self.line, self.message
        )
    }
}

impl std::error::Error for EsslError {}

pub(crate) fn error<T>(line: u32, message: impl Into<String>) -> Result<T, EsslError> {
    Err(EsslError {
        line,
        message: message.into(),
    })
}
