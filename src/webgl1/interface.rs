//! A small parser of the global interface of a GLSL ES 1.00 shader: its `attribute`, `uniform`
//! and `varying` declarations, with their types, array sizes and whether they are statically used.
//!
//! It runs on the source *as the page wrote it*, before ANGLE translates it, and it is enough for
//! the link-time checks ([`super::link`]) and varying packing ([`super::packing`]). It is not a
//! GLSL parser: comments are stripped, preprocessor lines are skipped (a `#define NAME <integer>`
//! is remembered for array sizes, as is a global `const int NAME = <integer>;`), and global
//! statements at brace depth 0 are read as declarations. Code inside `#if`/`#ifdef` is read as if
//! every branch were taken. A variable is *statically used* when its name appears as a token
//! anywhere outside its own declaration (the GLSL ES 1.00 meaning: reachable or not, any
//! reference counts; a local that shadows it also counts, which errs on the safe side).

use super::essl::strip_comments;
use std::collections::HashMap;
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
    pub fn parse(word: &str) -> Option<GlslType> {
        Some(match word {
            "float" => GlslType::Float,
            "vec2" => GlslType::Vec(2),
            "vec3" => GlslType::Vec(3),
            "vec4" => GlslType::Vec(4),
            "int" => GlslType::Int,
            "ivec2" => GlslType::IVec(2),
            "ivec3" => GlslType::IVec(3),
            "ivec4" => GlslType::IVec(4),
            "bool" => GlslType::Bool,
            "bvec2" => GlslType::BVec(2),
            "bvec3" => GlslType::BVec(3),
            "bvec4" => GlslType::BVec(4),
            "mat2" => GlslType::Mat(2),
            "mat3" => GlslType::Mat(3),
            "mat4" => GlslType::Mat(4),
            "sampler2D" => GlslType::Sampler2D,
            "samplerCube" => GlslType::SamplerCube,
            _ => return None,
        })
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

/// A declaration the parser could not read (an array size that is not a constant it knows, for
/// one).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct ParseError {
    pub line: u32,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Int(u32),
    Punct(char),
    /// Any other number, or a character the parser does not care about.
    Other,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    line: u32,
}

/// One `#if` … `#endif` group being read: whether the enclosing text is read, whether the
/// current branch is, whether a branch has been taken, and whether every condition so far could
/// be decided here.
struct Conditional {
    parent_active: bool,
    active: bool,
    taken: bool,
    known: bool,
}

/// The value of an `#if`/`#elif` condition: `A`, or `A OP B` with OP one of `== != < > <= >=`,
/// each side a constant integer expression of the known `defines`; None when it cannot be
/// decided here (e.g. `defined(...)` or a macro of the implementation).
fn condition(text: &str, line_no: u32, defines: &HashMap<String, u32>) -> Option<bool> {
    let value = |side: &str| {
        let mut tokens = Vec::new();
        lex_line(side, line_no, &mut tokens);
        eval_const(&tokens, defines)
    };
    for op in ["==", "!=", ">=", "<=", ">", "<"] {
        if let Some((a, b)) = text.split_once(op) {
            let (a, b) = (value(a)?, value(b)?);
            return Some(match op {
                "==" => a == b,
                "!=" => a != b,
                ">=" => a >= b,
                "<=" => a <= b,
                ">" => a > b,
                _ => a < b,
            });
        }
    }
    value(text).map(|v| v != 0)
}

/// Tokens of the source with comments stripped and preprocessor lines removed; returns also the
/// `#define`s whose value is a constant integer expression. Text an `#if`/`#ifdef` leaves out
/// is skipped where its condition can be decided from the source's own `#define`s (an entry
/// file's variant defines); where it cannot (`GL_FRAGMENT_PRECISION_HIGH`, extension macros,
/// `defined(...)`), every branch is read, which counts more rather than less.
fn tokenize(source: &str) -> (Vec<Token>, HashMap<String, u32>) {
    let text = strip_comments(source);
    let mut tokens = Vec::new();
    let mut defines = HashMap::new();
    let mut defined_names: Vec<String> = Vec::new();
    let mut groups: Vec<Conditional> = Vec::new();
    let mut line_no = 0u32;
    let mut lines = text.split('\n');
    while let Some(line) = lines.next() {
        line_no += 1;
        let trimmed = line.trim_start();
        if trimmed.starts_with('#') {
            // Join continuation lines.
            let mut directive = trimmed.to_string();
            while directive.ends_with('\\') {
                directive.pop();
                match lines.next() {
                    Some(next) => {
                        line_no += 1;
                        directive.push_str(next);
                    }
                    None => break,
                }
            }
            let body = directive[1..].trim_start();
            let active = groups.last().is_none_or(|g| g.active);
            let word_len = body
                .find(|c: char| !c.is_ascii_alphanumeric())
                .unwrap_or(body.len());
            let (word, rest) = body.split_at(word_len);
            let rest = rest.trim();
            // The directive's condition, or None where it cannot be decided here.
            let cond = || match word {
                "if" | "elif" => condition(rest, line_no, &defines),
                "ifdef" | "ifndef" => {
                    let name = rest.split_whitespace().next().unwrap_or("");
                    let is_defined = defined_names.iter().any(|n| n == name);
                    // Macros of the implementation (GL_ES, GL_FRAGMENT_PRECISION_HIGH, an
                    // extension's) are unknown here; other names are defined only by the source.
                    (is_defined || !name.starts_with("GL_"))
                        .then_some(is_defined == (word == "ifdef"))
                }
                _ => None,
            };
            match word {
                "if" | "ifdef" | "ifndef" => {
                    let c = cond();
                    groups.push(Conditional {
                        parent_active: active,
                        active: active && c.unwrap_or(true),
                        taken: c == Some(true),
                        known: c.is_some(),
                    });
                }
                "elif" => {
                    if let Some(g) = groups.last_mut() {
                        if g.known && g.taken {
                            g.active = false;
                        } else {
                            let c = cond();
                            g.known &= c.is_some();
                            g.active = g.parent_active && (!g.known || c == Some(true));
                            g.taken |= c == Some(true);
                        }
                    }
                }
                "else" => {
                    if let Some(g) = groups.last_mut() {
                        g.active = g.parent_active && (!g.known || !g.taken);
                    }
                }
                "endif" => {
                    groups.pop();
                }
                _ => {}
            }
            if !active {
                continue;
            }
            if let Some(rest) = body.strip_prefix("define") {
                let rest = rest.trim_start();
                let name_len = rest
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                let (name, value) = rest.split_at(name_len);
                // Object-like macros only (`#define N 4`, `#define N (2 * M)`).
                if !name.is_empty() {
                    defined_names.push(name.to_string());
                }
                if !name.is_empty() && !value.starts_with('(') {
                    let mut value_tokens = Vec::new();
                    lex_line(value, line_no, &mut value_tokens);
                    if let Some(v) = eval_const(&value_tokens, &defines) {
                        defines.insert(name.to_string(), v);
                    }
                }
            }
            continue;
        }
        if groups.last().is_none_or(|g| g.active) {
            lex_line(line, line_no, &mut tokens);
        }
    }
    (tokens, defines)
}

fn parse_int(s: &str) -> Option<u32> {
    if let Some(hex) = s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        u32::from_str_radix(hex, 16).ok()
    } else if s.len() > 1 && s.starts_with('0') {
        u32::from_str_radix(&s[1..], 8).ok()
    } else {
        s.parse().ok()
    }
}

fn lex_line(line: &str, line_no: u32, out: &mut Vec<Token>) {
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Ident(chars[start..i].iter().collect()),
                line: line_no,
            });
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '.') {
                // exponent sign
                if (chars[i] == 'e' || chars[i] == 'E')
                    && !chars[start..i].iter().any(|c| *c == 'x' || *c == 'X')
                    && matches!(chars.get(i + 1), Some('+') | Some('-'))
                {
                    i += 1;
                }
                i += 1;
            }
            let s: String = chars[start..i].iter().collect();
            let tok = match parse_int(&s) {
                Some(v) if !s.contains('.') => Tok::Int(v),
                _ => Tok::Other,
            };
            out.push(Token { tok, line: line_no });
        } else {
            let tok = if "{}()[];,=+-*/".contains(c) {
                Tok::Punct(c)
            } else {
                Tok::Other
            };
            out.push(Token { tok, line: line_no });
            i += 1;
        }
    }
}

const PRECISIONS: [&str; 3] = ["lowp", "mediump", "highp"];

/// Parse the global interface of a GLSL ES 1.00 source.
pub fn parse(source: &str) -> Result<Interface, ParseError> {
    let (tokens, mut constants) = tokenize(source);

    // Split into global statements: token ranges at brace depth 0 ending in `;` (a function
    // body `{...}` at depth 0 ends a statement too).
    let mut statements: Vec<(usize, usize)> = Vec::new();
    let mut depth = 0i32;
    let mut start = 0usize;
    for (i, t) in tokens.iter().enumerate() {
        match t.tok {
            Tok::Punct('{') => depth += 1,
            Tok::Punct('}') => {
                depth -= 1;
                if depth == 0 && is_function_body_end(&tokens, start, i) {
                    // End of a function body; a struct specifier goes on to its `;`.
                    statements.push((start, i + 1));
                    start = i + 1;
                }
            }
            Tok::Punct(';') if depth == 0 => {
                statements.push((start, i + 1));
                start = i + 1;
            }
            _ => {}
        }
    }

    let mut decls: Vec<(Variable, usize)> = Vec::new(); // (variable, token index of its name)
    for (s, e) in statements {
        let st = &tokens[s..e];
        parse_statement(st, s, &mut constants, &mut decls)?;
    }

    // Static use: the name appears as an identifier token other than at its declaration.
    let mut counts: HashMap<&str, Vec<usize>> = HashMap::new();
    for (i, t) in tokens.iter().enumerate() {
        if let Tok::Ident(name) = &t.tok {
            counts.entry(name.as_str()).or_default().push(i);
        }
    }
    let variables = decls
        .into_iter()
        .map(|(mut v, at)| {
            v.statically_used = counts
                .get(v.name.as_str())
                .is_some_and(|uses| uses.iter().any(|&i| i != at));
            v
        })
        .collect();
    Ok(Interface { variables })
}

/// Whether the `}` at `close` ends a function body (the statement has `(` ... `)` `{` at depth 0)
/// rather than a struct specifier.
fn is_function_body_end(tokens: &[Token], start: usize, close: usize) -> bool {
    let first_brace = tokens[start..close]
        .iter()
        .position(|t| t.tok == Tok::Punct('{'))
        .map(|p| start + p);
    match first_brace {
        Some(b) if b > start => tokens[b - 1].tok == Tok::Punct(')'),
        _ => false,
    }
}

fn parse_statement(
    st: &[Token],
    base: usize,
    constants: &mut HashMap<String, u32>,
    decls: &mut Vec<(Variable, usize)>,
) -> Result<(), ParseError> {
    let words: Vec<Option<&str>> = st
        .iter()
        .map(|t| match &t.tok {
            Tok::Ident(s) => Some(s.as_str()),
            _ => None,
        })
        .collect();
    let mut i = 0;
    if words.first() == Some(&Some("invariant")) {
        i += 1;
    }
    let qualifier = match words.get(i).copied().flatten() {
        Some("attribute") => Qualifier::Attribute,
        Some("uniform") => Qualifier::Uniform,
        Some("varying") => Qualifier::Varying,
        Some("const") => {
            // `const int N = <constant integer expression>, M = ...;`: remember the values for
            // array sizes.
            let mut j = i + 1;
            if words
                .get(j)
                .copied()
                .flatten()
                .is_some_and(|w| PRECISIONS.contains(&w))
            {
                j += 1;
            }
            if words.get(j) != Some(&Some("int")) {
                return Ok(());
            }
            j += 1;
            while j + 1 < st.len() {
                let (Some(name), Tok::Punct('=')) = (words[j], &st[j + 1].tok) else {
                    break;
                };
                let end = (j + 2..st.len())
                    .find(|&k| matches!(st[k].tok, Tok::Punct(',') | Tok::Punct(';')))
                    .unwrap_or(st.len());
                if let Some(v) = eval_const(&st[j + 2..end], constants) {
                    constants.insert(name.to_string(), v);
                }
                j = end + 1;
            }
            return Ok(());
        }
        _ => return Ok(()),
    };
    i += 1;
    let mut precision = None;
    if let Some(Some(p)) = words.get(i) {
        if PRECISIONS.contains(p) {
            precision = Some(p.to_string());
            i += 1;
        }
    }
    let ty = match words.get(i).copied().flatten() {
        Some("struct") => {
            // `uniform struct S { ... } s;`: skip the body.
            let name = words
                .get(i + 1)
                .copied()
                .flatten()
                .unwrap_or("struct")
                .to_string();
            let close = st.iter().rposition(|t| t.tok == Tok::Punct('}'));
            match close {
                Some(c) => {
                    i = c;
                }
                None => return Ok(()),
            }
            GlslType::Other(name)
        }
        Some(w) => GlslType::parse(w).unwrap_or_else(|| GlslType::Other(w.to_string())),
        None => return Ok(()),
    };
    i += 1;
    // Declarators: name [ '[' size ']' ] ( ',' name [ ... ] )* ';'
    while i < st.len() {
        let (name, line) = match (&st[i].tok, st[i].line) {
            (Tok::Ident(n), line) => (n.clone(), line),
            (Tok::Punct(';'), _) => break,
            _ => {
                return Err(ParseError {
                    line: st[i].line,
                    message: format!("cannot read the {} declaration here", qualifier.name()),
                })
            }
        };
        let name_at = base + i;
        i += 1;
        let mut array_size = None;
        if st.get(i).map(|t| &t.tok) == Some(&Tok::Punct('[')) {
            let close = st[i..]
                .iter()
                .position(|t| t.tok == Tok::Punct(']'))
                .map(|p| i + p)
                .ok_or_else(|| ParseError {
                    line,
                    message: format!("unterminated array size of '{name}'"),
                })?;
            let size = eval_const(&st[i + 1..close], constants).ok_or_else(|| ParseError {
                line,
                message: format!(
                    "array size of '{name}' is not a constant integer this checker can read"
                ),
            })?;
            array_size = Some(size);
            i = close + 1;
        }
        decls.push((
            Variable {
                qualifier,
                ty: ty.clone(),
                name,
                array_size,
                precision: precision.clone(),
                line,
                statically_used: false,
            },
            name_at,
        ));
        // Skip an initializer (not legal for these qualifiers, but do not choke) up to `,`/`;`.
        let mut depth = 0;
        while i < st.len() {
            match st[i].tok {
                Tok::Punct('(') | Tok::Punct('[') => depth += 1,
                Tok::Punct(')') | Tok::Punct(']') => depth -= 1,
                Tok::Punct(',') if depth == 0 => {
                    i += 1;
                    break;
                }
                Tok::Punct(';') if depth == 0 => break,
                _ => {}
            }
            i += 1;
        }
    }
    Ok(())
}

/// A constant integer expression of integers, known constants, `+ - * /` and parentheses.
fn eval_const(tokens: &[Token], constants: &HashMap<String, u32>) -> Option<u32> {
    struct P<'a> {
        t: &'a [Token],
        i: usize,
        c: &'a HashMap<String, u32>,
    }
    impl P<'_> {
        fn peek(&self) -> Option<&Tok> {
            self.t.get(self.i).map(|t| &t.tok)
        }
        fn expr(&mut self) -> Option<i64> {
            let mut v = self.term()?;
            while let Some(Tok::Punct(op @ ('+' | '-'))) = self.peek().cloned() {
                self.i += 1;
                let r = self.term()?;
                v = if op == '+' {
                    v.checked_add(r)?
                } else {
                    v.checked_sub(r)?
                };
            }
            Some(v)
        }
        fn term(&mut self) -> Option<i64> {
            let mut v = self.atom()?;
            while let Some(Tok::Punct(op @ ('*' | '/'))) = self.peek().cloned() {
                self.i += 1;
                let r = self.atom()?;
                v = if op == '*' {
                    v.checked_mul(r)?
                } else {
                    v.checked_div(r)?
                };
            }
            Some(v)
        }
        fn atom(&mut self) -> Option<i64> {
            let tok = self.peek()?.clone();
            self.i += 1;
            match tok {
                Tok::Int(v) => Some(v as i64),
                Tok::Ident(n) => self.c.get(&n).map(|v| *v as i64),
                Tok::Punct('-') => self.atom().map(|v| -v),
                Tok::Punct('+') => self.atom(),
                Tok::Punct('(') => {
                    let v = self.expr()?;
                    (self.peek() == Some(&Tok::Punct(')'))).then_some(())?;
                    self.i += 1;
                    Some(v)
                }
                _ => None,
            }
        }
    }
    let mut p = P {
        t: tokens,
        i: 0,
        c: constants,
    };
    let v = p.expr()?;
    if p.i != tokens.len() {
        return None;
    }
    u32::try_from(v).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let names = |slices| {
            let i = parse(&src(slices)).unwrap();
            i.uniforms().map(|v| v.name.clone()).collect::<Vec<_>>()
        };
        // A macro of the implementation cannot be decided here: both of its branches count.
        assert_eq!(names(16), ["a", "b", "e", "f"]);
        assert_eq!(names(8), ["a", "c", "e", "f"]);
        assert_eq!(names(4), ["a", "d", "e", "f"]);
        // Without the source's own #define the #ifndef supplies it.
        let i = parse(&src(8).replacen("#define SLICES 8\n", "", 1)).unwrap();
        assert_eq!(i.uniforms().count(), 4);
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
        let i = parse(src).unwrap();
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
        let i = parse(src).unwrap();
        assert_eq!(i.variables.len(), 2);
        assert!(i.get(Qualifier::Varying, "v").unwrap().statically_used);
        assert!(!i.get(Qualifier::Uniform, "s").unwrap().statically_used);
        assert_eq!(i.get(Qualifier::Uniform, "s").unwrap().line, 4);
    }
}
