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
//! shader uses ([`super::uniforms`]).

pub mod ast;
mod lex;
mod parse;
mod preprocess;
pub mod types;

pub use lex::strip_comments;
pub use parse::parse;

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
