//! The preprocessor of GLSL ES 1.00 (§3.4) over the lexer's tokens: `#define` (object-like and
//! function-like macros) and `#undef`, the conditionals `#if`, `#ifdef`, `#ifndef`, `#elif`,
//! `#else` and `#endif` (with `defined`), `#error`, and the lines kept for the printer to put
//! back (`#version`, `#extension`, `#pragma`).
//!
//! ANGLE writes macros of its own: the helper functions it emulates a built-in with
//! (`atan(y, x)` as `atan_emu`) are declared `emu_precision`, a macro defined `highp` under
//! `#if defined(GL_FRAGMENT_PRECISION_HIGH)` and `mediump` otherwise. The macros the
//! implementation defines are those of the driver that compiles the translation:
//! `GL_ES`, `__VERSION__` (100), `__LINE__`, `__FILE__` (0) and `GL_FRAGMENT_PRECISION_HIGH`
//! (the host driver has fragment highp; a tier without it runs highp as mediump, which
//! `precision::StageModel` models).

use super::lex::{Tok, Token};
use super::{error, EsslError, Origin};
use std::collections::HashMap;

/// A macro: its parameters (`None` for an object-like macro) and replacement tokens.
#[derive(Debug, Clone)]
struct Macro {
    params: Option<Vec<String>>,
    body: Vec<Tok>,
}

/// One `#if` … `#endif` group: whether the text around it is read, whether the current branch
/// is, whether a branch was taken, and whether `#else` was seen.
struct Group {
    parent_active: bool,
    active: bool,
    taken: bool,
    seen_else: bool,
    line: u32,
}

pub struct Preprocessor {
    macros: HashMap<String, Macro>,
    groups: Vec<Group>,
}

/// What a directive line is to the caller.
pub enum Directive {
    /// Handled here (a definition, a conditional, an empty `#`, or anything in a skipped group).
    Done,
    /// A line for the printer to put back (`#version`, `#extension`, `#pragma`).
    Keep,
}

type PResult<T> = Result<T, EsslError>;

impl Preprocessor {
    /// The preprocessor for a text of `origin`, with the macros its compiler predefines.
    pub fn new(origin: &Origin) -> Preprocessor {
        let mut macros = HashMap::new();
        let language = [("GL_ES", 1), ("__VERSION__", 100), ("__FILE__", 0)];
        let implementation = origin.predefined().into_iter().map(|m| (m, 1));
        for (name, value) in language.into_iter().chain(implementation) {
            macros.insert(
                name.to_string(),
                Macro {
                    params: None,
                    body: vec![Tok::Int(value)],
                },
            );
        }
        Preprocessor {
            macros,
            groups: Vec::new(),
        }
    }

    /// Whether code here is read (every enclosing conditional takes this branch).
    pub fn active(&self) -> bool {
        self.groups.last().is_none_or(|g| g.active)
    }

    /// Every conditional closed at the end of the text.
    pub fn finish(&self) -> PResult<()> {
        match self.groups.last() {
            Some(g) => error(g.line, "`#if` without `#endif`"),
            None => Ok(()),
        }
    }

    /// One directive: `word` (`define`, `if`, ...) and the tokens after it on its line.
    pub fn directive(&mut self, word: &str, rest: &[Token], line: u32) -> PResult<Directive> {
        let active = self.active();
        match word {
            "if" | "ifdef" | "ifndef" => {
                let taken = active && self.condition(word, rest, line)?;
                self.groups.push(Group {
                    parent_active: active,
                    active: taken,
                    taken,
                    seen_else: false,
                    line,
                });
            }
            "elif" => {
                let Some(g) = self.groups.last() else {
                    return error(line, "`#elif` without `#if`");
                };
                if g.seen_else {
                    return error(line, "`#elif` after `#else`");
                }
                let open = g.parent_active && !g.taken;
                let take = open && self.condition("if", rest, line)?;
                let g = self.groups.last_mut().expect("a group");
                g.active = take;
                g.taken |= take;
            }
            "else" => {
                let Some(g) = self.groups.last_mut() else {
                    return error(line, "`#else` without `#if`");
                };
                if g.seen_else {
                    return error(line, "a second `#else`");
                }
                g.seen_else = true;
                g.active = g.parent_active && !g.taken;
                g.taken = true;
            }
            "endif" => {
                if self.groups.pop().is_none() {
                    return error(line, "`#endif` without `#if`");
                }
            }
            _ if !active => {}
            "define" => self.define(rest, line)?,
            "undef" => {
                let name = macro_name(rest, line)?;
                self.macros.remove(&name);
            }
            "version" | "extension" | "pragma" => return Ok(Directive::Keep),
            // `#line` renumbers the lines of the messages only; `#` alone is allowed.
            "line" | "" => {}
            "error" => return error(line, "the shader's `#error` directive"),
            other => return error(line, format!("unknown preprocessor directive `#{other}`")),
        }
        Ok(Directive::Done)
    }

    fn define(&mut self, rest: &[Token], line: u32) -> PResult<()> {
        let name = macro_name(rest, line)?;
        // A function-like macro has `(` right after its name, with no space between.
        let mut body = &rest[1..];
        let mut params = None;
        if body
            .first()
            .is_some_and(|t| t.tok == Tok::Punct("(") && t.glued)
        {
            let mut names = Vec::new();
            let mut i = 1;
            loop {
                match body.get(i).map(|t| &t.tok) {
                    Some(Tok::Punct(")")) if names.is_empty() => break,
                    Some(Tok::Ident(p)) => names.push(p.clone()),
                    _ => return error(line, format!("cannot read the parameters of `{name}`")),
                }
                match body.get(i + 1).map(|t| &t.tok) {
                    Some(Tok::Punct(",")) => i += 2,
                    Some(Tok::Punct(")")) => {
                        i += 1;
                        break;
                    }
                    _ => return error(line, format!("cannot read the parameters of `{name}`")),
                }
            }
            body = &body[i + 1..];
            params = Some(names);
        }
        self.macros.insert(
            name,
            Macro {
                params,
                body: body.iter().map(|t| t.tok.clone()).collect(),
            },
        );
        Ok(())
    }

    /// Whether a conditional's branch is taken.
    fn condition(&self, word: &str, rest: &[Token], line: u32) -> PResult<bool> {
        if word != "if" {
            let defined = self.macros.contains_key(&macro_name(rest, line)?);
            return Ok(defined == (word == "ifdef"));
        }
        // `defined NAME` and `defined(NAME)` first, then the macros, then the arithmetic.
        let mut tokens = Vec::new();
        let mut i = 0;
        while i < rest.len() {
            if rest[i].tok != Tok::Ident("defined".into()) {
                tokens.push(rest[i].clone());
                i += 1;
                continue;
            }
            let (name, next) = match (rest.get(i + 1), rest.get(i + 2), rest.get(i + 3)) {
                (
                    Some(Token {
                        tok: Tok::Punct("("),
                        ..
                    }),
                    Some(n),
                    Some(close),
                ) if close.tok == Tok::Punct(")") => (&n.tok, i + 4),
                (Some(n), _, _) => (&n.tok, i + 2),
                _ => return error(line, "`defined` without a name"),
            };
            let Tok::Ident(name) = name else {
                return error(line, "`defined` without a name");
            };
            tokens.push(Token {
                tok: Tok::Int(self.macros.contains_key(name) as i64),
                line,
                glued: false,
            });
            i = next;
        }
        let mut expanded = Vec::new();
        self.expand(&tokens, &mut expanded)?;
        let mut e = Eval {
            t: &expanded,
            i: 0,
            line,
        };
        let v = e.binary(0)?;
        if e.i != expanded.len() {
            return error(line, "cannot read the `#if` condition");
        }
        Ok(v != 0)
    }

    /// `input` with every macro replaced, into `out`.
    pub fn expand(&self, input: &[Token], out: &mut Vec<Token>) -> PResult<()> {
        self.expand_with(input, &mut Vec::new(), out)
    }

    /// [`Self::expand`] with the macros being replaced (`disabled`) left alone, as the spec's
    /// rescanning leaves them.
    fn expand_with(
        &self,
        input: &[Token],
        disabled: &mut Vec<String>,
        out: &mut Vec<Token>,
    ) -> PResult<()> {
        let mut i = 0;
        while i < input.len() {
            let t = &input[i];
            i += 1;
            let Tok::Ident(name) = &t.tok else {
                out.push(t.clone());
                continue;
            };
            if name == "__LINE__" {
                out.push(Token {
                    tok: Tok::Int(t.line as i64),
                    ..t.clone()
                });
                continue;
            }
            let Some(m) = self.macros.get(name).filter(|_| !disabled.contains(name)) else {
                out.push(t.clone());
                continue;
            };
            let at = |tok: &Tok| Token {
                tok: tok.clone(),
                line: t.line,
                glued: false,
            };
            let body: Vec<Token> = match &m.params {
                None => m.body.iter().map(at).collect(),
                Some(params) => {
                    // A function-like macro's name without `(` is just a name.
                    if input.get(i).map(|t| &t.tok) != Some(&Tok::Punct("(")) {
                        out.push(t.clone());
                        continue;
                    }
                    let (args, end) = arguments(input, i + 1, t.line, name)?;
                    i = end;
                    let args = match (args.len(), params.len()) {
                        (1, 0) if args[0].is_empty() => Vec::new(),
                        (a, p) if a == p => args,
                        (a, p) => {
                            return error(
                                t.line,
                                format!("macro `{name}` takes {p} arguments, given {a}"),
                            )
                        }
                    };
                    let mut expanded = Vec::new();
                    for a in &args {
                        let mut e = Vec::new();
                        self.expand_with(a, disabled, &mut e)?;
                        expanded.push(e);
                    }
                    let mut body = Vec::new();
                    for tok in &m.body {
                        match params.iter().position(|p| Tok::Ident(p.clone()) == *tok) {
                            Some(k) => body.extend(expanded[k].iter().map(|a| at(&a.tok))),
                            None => body.push(at(tok)),
                        }
                    }
                    body
                }
            };
            disabled.push(name.clone());
            self.expand_with(&body, disabled, out)?;
            disabled.pop();
        }
        Ok(())
    }
}

fn macro_name(rest: &[Token], line: u32) -> PResult<String> {
    match rest.first().map(|t| &t.tok) {
        Some(Tok::Ident(n)) => Ok(n.clone()),
        _ => error(line, "a preprocessor directive without its macro's name"),
    }
}

/// The arguments of a macro call whose `(` is just before `from`: each argument's tokens, and
/// where the call ends (after its `)`).
fn arguments(
    input: &[Token],
    from: usize,
    line: u32,
    name: &str,
) -> PResult<(Vec<Vec<Token>>, usize)> {
    let mut args = vec![Vec::new()];
    let mut depth = 0;
    for (k, t) in input.iter().enumerate().skip(from) {
        match t.tok {
            Tok::Punct(")") if depth == 0 => return Ok((args, k + 1)),
            Tok::Punct(",") if depth == 0 => {
                args.push(Vec::new());
                continue;
            }
            Tok::Punct("(") => depth += 1,
            Tok::Punct(")") => depth -= 1,
            _ => {}
        }
        args.last_mut().expect("an argument").push(t.clone());
    }
    error(line, format!("the call of macro `{name}` is not closed"))
}

/// Integer arithmetic of an `#if` condition (C's operators and precedence).
struct Eval<'a> {
    t: &'a [Token],
    i: usize,
    line: u32,
}

impl Eval<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.t.get(self.i).map(|t| &t.tok)
    }

    /// Binary operators by precedence level, loosest first.
    fn binary(&mut self, level: usize) -> PResult<i64> {
        const LEVELS: [&[&str]; 10] = [
            &["||"],
            &["&&"],
            &["|"],
            &["^"],
            &["&"],
            &["==", "!="],
            &["<", ">", "<=", ">="],
            &["<<", ">>"],
            &["+", "-"],
            &["*", "/", "%"],
        ];
        if level == LEVELS.len() {
            return self.unary();
        }
        let mut a = self.binary(level + 1)?;
        while let Some(Tok::Punct(op)) = self.peek() {
            let op = *op;
            if !LEVELS[level].contains(&op) {
                break;
            }
            self.i += 1;
            let b = self.binary(level + 1)?;
            a = match op {
                "||" => (a != 0 || b != 0) as i64,
                "&&" => (a != 0 && b != 0) as i64,
                "|" => a | b,
                "^" => a ^ b,
                "&" => a & b,
                "==" => (a == b) as i64,
                "!=" => (a != b) as i64,
                "<" => (a < b) as i64,
                ">" => (a > b) as i64,
                "<=" => (a <= b) as i64,
                ">=" => (a >= b) as i64,
                "<<" => a.checked_shl(b as u32).unwrap_or(0),
                ">>" => a.checked_shr(b as u32).unwrap_or(0),
                "+" => a.wrapping_add(b),
                "-" => a.wrapping_sub(b),
                "*" => a.wrapping_mul(b),
                _ if b == 0 => return error(self.line, "division by zero in `#if`"),
                "/" => a / b,
                _ => a % b,
            };
        }
        Ok(a)
    }

    fn unary(&mut self) -> PResult<i64> {
        let tok = self.peek().cloned();
        self.i += 1;
        match tok {
            Some(Tok::Int(v)) => Ok(v),
            Some(Tok::Punct("-")) => Ok(self.unary()?.wrapping_neg()),
            Some(Tok::Punct("+")) => self.unary(),
            Some(Tok::Punct("!")) => Ok((self.unary()? == 0) as i64),
            Some(Tok::Punct("~")) => Ok(!self.unary()?),
            Some(Tok::Punct("(")) => {
                let v = self.binary(0)?;
                if self.peek() != Some(&Tok::Punct(")")) {
                    return error(self.line, "`(` not closed in `#if`");
                }
                self.i += 1;
                Ok(v)
            }
            Some(Tok::Ident(n)) => error(
                self.line,
                format!("`{n}` in `#if` is not a defined macro (GLSL ES 1.00 §3.4)"),
            ),
            _ => error(self.line, "cannot read the `#if` condition"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::lex::{lex, Tok};
    use super::Origin;

    fn words(text: &str) -> Vec<String> {
        let (tokens, _) = lex(text, &Origin::Translation).unwrap();
        tokens
            .into_iter()
            .filter_map(|t| match t.tok {
                Tok::Ident(s) => Some(s),
                Tok::Int(v) => Some(v.to_string()),
                Tok::Punct(p) => Some(p.to_string()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn angle_emulation_header_and_macros() {
        // What ANGLE writes before an emulated `atan(y, x)`.
        let text = "#extension GL_EXT_frag_depth : enable\n\
            // BEGIN: Generated code for built-in function emulation\n\
            \n\
            #if defined(GL_FRAGMENT_PRECISION_HIGH)\n\
            #define emu_precision highp\n\
            #else\n\
            #define emu_precision mediump\n\
            #endif\n\
            emu_precision float atan_emu(emu_precision float y);\n";
        let (tokens, directives) = lex(text, &Origin::Translation).unwrap();
        assert_eq!(directives, ["#extension GL_EXT_frag_depth : enable"]);
        assert_eq!(tokens[0].tok, Tok::Ident("highp".into()));
        assert_eq!(tokens[0].line, 9);
        assert_eq!(
            words("#define TWICE(x) ((x) + (x))\n#define N 2\nTWICE(N * a)\nTWICE (1)\n"),
            [
                "(", "(", "2", "*", "a", ")", "+", "(", "2", "*", "a", ")", ")", "(", "(", "1",
                ")", "+", "(", "1", ")", ")"
            ]
        );
        // A name that is not a macro's `(`: just a name; a self-reference stops.
        assert_eq!(
            words("#define F(x) x\n#define S S + 1\nF; S;"),
            ["F", ";", "S", "+", "1", ";"]
        );
    }

    #[test]
    fn conditionals_decide_by_the_defined_macros() {
        let text = "#define A 3\n#if A > 2 && !defined(B)\nyes1\n#elif 1\nno\n#else\nno\n#endif\n\
                    #ifdef B\nno\n#elif A == 3\nyes2\n#endif\n#ifndef GL_ES\nno\n#endif\n\
                    #undef A\n#ifdef A\nno\n#endif\n#if __VERSION__ == 100\nyes3 __LINE__\n#endif\n";
        assert_eq!(words(text), ["yes1", "yes2", "yes3", "22"]);
        let e = lex("#if UNKNOWN\n#endif\n", &Origin::Translation).unwrap_err();
        assert!(e.message.contains("`UNKNOWN` in `#if`"), "{e}");
        assert_eq!(
            lex("x;\n#if 1\n", &Origin::Translation).unwrap_err().line,
            2
        );
        assert_eq!(lex("#endif\n", &Origin::Translation).unwrap_err().line, 1);
        // A skipped group's text need not be tokens.
        assert_eq!(words("#if 0\n#define X @\n$\n#endif\nok"), ["ok"]);
    }
}
