//! Tokens of a shader's text, preprocessed ([`super::preprocess`]): comments and continuation
//! lines removed, conditionals resolved, macros replaced. The lines for the printer to put back
//! (`#version`, `#extension`, `#pragma`) are kept whole, in order; they must come before the
//! code, as ANGLE writes them.

use super::preprocess::{Directive, Preprocessor};
use super::{error, EsslError, Origin};

#[derive(Debug, Clone, PartialEq)]
pub enum Tok {
    Ident(String),
    /// A floating-point constant, as written.
    Float(String),
    /// An integer constant's value (decimal, octal or hexadecimal as written).
    Int(i64),
    /// An operator or punctuation mark.
    Punct(&'static str),
    Eof,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Token {
    pub tok: Tok,
    pub line: u32,
    /// No space before it on its line (a function-like macro's `(` is glued to its name).
    pub glued: bool,
}

/// Operators, longest first so that `<<=` wins over `<<` and `<`.
const PUNCTS: [&str; 47] = [
    "<<=", ">>=", "++", "--", "<=", ">=", "==", "!=", "&&", "||", "^^", "+=", "-=", "*=", "/=",
    "%=", "&=", "|=", "^=", "<<", ">>", "(", ")", "[", "]", "{", "}", ".", ",", ";", ":", "?", "+",
    "-", "*", "/", "%", "<", ">", "=", "!", "~", "&", "|", "^", "#", "\\",
];

/// Replace comments by spaces, keeping newlines so that line numbers stay right.
pub fn strip_comments(source: &str) -> String {
    let b = source.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                out.push(b' ');
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            out.extend_from_slice(b"  ");
            i += 2;
            while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                out.push(if b[i] == b'\n' { b'\n' } else { b' ' });
                i += 1;
            }
            if i < b.len() {
                out.extend_from_slice(b"  ");
                i += 2;
            }
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    // Only ASCII bytes were replaced by ASCII bytes, and whole comments (which may contain UTF-8)
    // were replaced: the result is valid UTF-8.
    String::from_utf8(out).unwrap_or_default()
}

/// The tokens of `text`, preprocessed, and its lines for the printer to put back.
pub fn lex(text: &str, origin: &Origin) -> Result<(Vec<Token>, Vec<String>), EsslError> {
    let text = strip_comments(text);
    let mut pp = Preprocessor::new(origin);
    let mut tokens = Vec::new();
    let mut directives = Vec::new();
    // Code lines not yet expanded: a macro call may span lines, never a directive.
    let mut pending = Vec::new();
    let mut lines = text.split('\n').enumerate();
    while let Some((n, first)) = lines.next() {
        let line = n as u32 + 1;
        let mut logical = first.to_string();
        while logical.ends_with('\\') {
            logical.pop();
            match lines.next() {
                Some((_, next)) => logical.push_str(next),
                None => break,
            }
        }
        let Some(body) = logical.trim_start().strip_prefix('#') else {
            if pp.active() {
                line_tokens(&logical, line, &mut pending)?;
            }
            continue;
        };
        pp.expand(&pending, &mut tokens)?;
        pending.clear();
        let body = body.trim_start();
        let word_len = body
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(body.len());
        let (word, rest_text) = body.split_at(word_len);
        // The tokens after the word, for the directives that read them; text in a group that
        // is skipped need not be tokens.
        let mut rest = Vec::new();
        if ["define", "undef", "if", "ifdef", "ifndef", "elif"].contains(&word) {
            let read = line_tokens(rest_text, line, &mut rest);
            if pp.active() {
                read?;
            }
        }
        if let Directive::Keep = pp.directive(word, &rest, line)? {
            // A page may put `#extension` or `#pragma` after code; nothing is printed from it.
            if !tokens.is_empty() && matches!(origin, Origin::Page { .. }) {
                continue;
            }
            if !tokens.is_empty() {
                return error(
                    line,
                    format!(
                        "preprocessor line `#{}` after code: only leading ones are kept",
                        body.trim()
                    ),
                );
            }
            directives.push(format!("#{}", body.trim()));
        }
    }
    pp.expand(&pending, &mut tokens)?;
    pp.finish()?;
    let line = text.split('\n').count() as u32;
    tokens.push(Token {
        tok: Tok::Eof,
        line,
        glued: false,
    });
    Ok((tokens, directives))
}

/// The tokens of one line (no comments, no newline) into `out`.
fn line_tokens(text: &str, line: u32, out: &mut Vec<Token>) -> Result<(), EsslError> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut glued = true;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
            glued = false;
            continue;
        }
        let (tok, len) = if c.is_ascii_alphabetic() || c == b'_' {
            let len = b[i..]
                .iter()
                .take_while(|c| c.is_ascii_alphanumeric() || **c == b'_')
                .count();
            (Tok::Ident(text[i..i + len].to_string()), len)
        } else if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            number(&text[i..]).ok_or_else(|| EsslError {
                line,
                message: format!("cannot read the number at `{}`", snippet(&text[i..])),
            })?
        } else {
            match PUNCTS.iter().find(|p| text[i..].starts_with(**p)) {
                Some(p) => (Tok::Punct(p), p.len()),
                None => {
                    return error(
                        line,
                        format!("unexpected character `{}`", snippet(&text[i..])),
                    )
                }
            }
        };
        out.push(Token { tok, line, glued });
        i += len;
        glued = true;
    }
    Ok(())
}

fn snippet(s: &str) -> &str {
    let end = s.char_indices().nth(12).map_or(s.len(), |(i, _)| i);
    &s[..end]
}

/// A numeric constant at the start of `s`: the token and its length in bytes.
fn number(s: &str) -> Option<(Tok, usize)> {
    let b = s.as_bytes();
    if b[0] == b'0' && matches!(b.get(1), Some(b'x' | b'X')) {
        let len = 2 + b[2..].iter().take_while(|c| c.is_ascii_hexdigit()).count();
        let v = i64::from_str_radix(&s[2..len], 16).ok()?;
        return Some((Tok::Int(v), len));
    }
    let digits = |from: usize| from + b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let mut end = digits(0);
    let mut float = false;
    if b.get(end) == Some(&b'.') {
        float = true;
        end = digits(end + 1);
    }
    if matches!(b.get(end), Some(b'e' | b'E')) {
        let mut e = end + 1;
        if matches!(b.get(e), Some(b'+' | b'-')) {
            e += 1;
        }
        if b.get(e).is_some_and(u8::is_ascii_digit) {
            float = true;
            end = digits(e);
        }
    }
    if float {
        return Some((Tok::Float(s[..end].to_string()), end));
    }
    let text = &s[..end];
    let v = if text.len() > 1 && text.starts_with('0') {
        i64::from_str_radix(&text[1..], 8).ok()?
    } else {
        text.parse().ok()?
    };
    Some((Tok::Int(v), end))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_numbers_and_directives() {
        let (t, d) = lex("#extension GL_OES_standard_derivatives : enable\nx += 1.5e-3 * 0x1F - 017 + .5 + 2.;\n", &Origin::Translation).unwrap();
        assert_eq!(d, ["#extension GL_OES_standard_derivatives : enable"]);
        let toks: Vec<Tok> = t.into_iter().map(|t| t.tok).collect();
        assert_eq!(
            toks,
            [
                Tok::Ident("x".into()),
                Tok::Punct("+="),
                Tok::Float("1.5e-3".into()),
                Tok::Punct("*"),
                Tok::Int(31),
                Tok::Punct("-"),
                Tok::Int(15),
                Tok::Punct("+"),
                Tok::Float(".5".into()),
                Tok::Punct("+"),
                Tok::Float("2.".into()),
                Tok::Punct(";"),
                Tok::Eof
            ]
        );
        let e = lex("x;\n#pragma late\n", &Origin::Translation).unwrap_err();
        assert_eq!(e.line, 2);
    }
}
