//! A recursive-descent parser of ESSL 1.00 (the grammar of GLSL ES 1.00 §9) into [`ast`].

use super::ast::*;
use super::lex::{lex, Tok, Token};
use super::{error, EsslError, Origin};
use crate::profile::Precision;

/// Parse the text of a shader (ANGLE's output).
pub fn parse(text: &str) -> Result<Shader, EsslError> {
    parse_text(text, &Origin::Translation)
}

/// Parse a page's own source, preprocessed with the macros ANGLE defines for it (`origin`, an
/// [`Origin::Page`]).
pub fn parse_page(text: &str, origin: &Origin) -> Result<Shader, EsslError> {
    parse_text(text, origin)
}

fn parse_text(text: &str, origin: &Origin) -> Result<Shader, EsslError> {
    let (tokens, directives) = lex(text, origin)?;
    let mut p = Parser { t: tokens, i: 0 };
    let mut items = Vec::new();
    while !p.at_eof() {
        items.push(p.external()?);
    }
    Ok(Shader { directives, items })
}

struct Parser {
    t: Vec<Token>,
    i: usize,
}

const STORAGE: [(&str, Storage); 4] = [
    ("const", Storage::Const),
    ("attribute", Storage::Attribute),
    ("uniform", Storage::Uniform),
    ("varying", Storage::Varying),
];

fn is_type_start(word: &str) -> bool {
    BasicType::parse(word).is_some()
        || word == "struct"
        || Precision::from_name(word).is_some()
        || STORAGE.iter().any(|(w, _)| *w == word)
        || word == "invariant"
}

type PResult<T> = Result<T, EsslError>;

impl Parser {
    fn peek(&self) -> &Tok {
        &self.t[self.i].tok
    }

    fn peek_at(&self, n: usize) -> &Tok {
        &self.t[(self.i + n).min(self.t.len() - 1)].tok
    }

    fn line(&self) -> u32 {
        self.t[self.i].line
    }

    fn at_eof(&self) -> bool {
        *self.peek() == Tok::Eof
    }

    fn bump(&mut self) -> Tok {
        let t = self.t[self.i].tok.clone();
        if self.i + 1 < self.t.len() {
            self.i += 1;
        }
        t
    }

    fn is_punct(&self, p: &str) -> bool {
        matches!(self.peek(), Tok::Punct(q) if *q == p)
    }

    fn is_word(&self, w: &str) -> bool {
        matches!(self.peek(), Tok::Ident(s) if s == w)
    }

    fn eat_punct(&mut self, p: &str) -> bool {
        if self.is_punct(p) {
            self.bump();
            true
        } else {
            false
        }
    }

    fn eat_word(&mut self, w: &str) -> bool {
        if self.is_word(w) {
            self.bump();
            true
        } else {
            false
        }
    }

    fn describe(&self) -> String {
        match self.peek() {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Float(s) => format!("`{s}`"),
            Tok::Int(v) => format!("`{v}`"),
            Tok::Punct(p) => format!("`{p}`"),
            Tok::Eof => "the end".into(),
        }
    }

    fn expect_punct(&mut self, p: &str) -> PResult<()> {
        if self.eat_punct(p) {
            Ok(())
        } else {
            error(
                self.line(),
                format!("expected `{p}`, found {}", self.describe()),
            )
        }
    }

    fn ident(&mut self) -> PResult<String> {
        match self.peek().clone() {
            Tok::Ident(s) => {
                self.bump();
                Ok(s)
            }
            _ => error(
                self.line(),
                format!("expected a name, found {}", self.describe()),
            ),
        }
    }

    // ---- declarations ------------------------------------------------------------------

    fn external(&mut self) -> PResult<External> {
        let line = self.line();
        if self.is_word("precision") {
            return Ok(External::Precision(self.precision_stmt()?));
        }
        if let Some(d) = self.invariant_list()? {
            return Ok(External::Declaration(d));
        }
        let ty = self.full_type()?;
        if matches!(self.peek(), Tok::Ident(_)) && *self.peek_at(1) == Tok::Punct("(") {
            let name = self.ident()?;
            let header = self.function_header(ty, name)?;
            if self.eat_punct(";") {
                return Ok(External::Function {
                    header,
                    body: None,
                    line,
                });
            }
            let body = self.block()?;
            return Ok(External::Function {
                header,
                body: Some(body),
                line,
            });
        }
        Ok(External::Declaration(self.declarators(ty)?))
    }

    fn precision_stmt(&mut self) -> PResult<PrecisionStmt> {
        self.bump(); // precision
        let line = self.line();
        let p = self.ident()?;
        let precision = Precision::from_name(&p).ok_or_else(|| EsslError {
            line,
            message: format!("`{p}` is not a precision qualifier"),
        })?;
        let t = self.ident()?;
        let ty = BasicType::parse(&t).ok_or_else(|| EsslError {
            line,
            message: format!("`{t}` is not a type a precision statement takes"),
        })?;
        self.expect_punct(";")?;
        Ok(PrecisionStmt { precision, ty })
    }

    /// `invariant a, b;` (a re-declaration of outputs, not a typed declaration).
    fn invariant_list(&mut self) -> PResult<Option<Declaration>> {
        if !self.is_word("invariant") {
            return Ok(None);
        }
        match self.peek_at(1) {
            Tok::Ident(w) if !is_type_start(w) => {}
            _ => return Ok(None),
        }
        self.bump();
        let mut names = vec![self.ident()?];
        while self.eat_punct(",") {
            names.push(self.ident()?);
        }
        self.expect_punct(";")?;
        Ok(Some(Declaration::Invariant(names)))
    }

    fn full_type(&mut self) -> PResult<FullType> {
        let invariant = self.eat_word("invariant");
        let mut storage = None;
        if let Tok::Ident(w) = self.peek() {
            if let Some((_, s)) = STORAGE.iter().find(|(n, _)| n == w) {
                storage = Some(*s);
                self.bump();
            }
        }
        let precision = self.precision_qualifier();
        let spec = self.type_specifier()?;
        Ok(FullType {
            invariant,
            storage,
            precision,
            spec,
        })
    }

    fn precision_qualifier(&mut self) -> Option<Precision> {
        let p = match self.peek() {
            Tok::Ident(w) => Precision::from_name(w),
            _ => None,
        };
        if p.is_some() {
            self.bump();
        }
        p
    }

    fn type_specifier(&mut self) -> PResult<TypeSpecifier> {
        let line = self.line();
        let word = self.ident()?;
        if let Some(b) = BasicType::parse(&word) {
            return Ok(TypeSpecifier::Basic(b));
        }
        if word != "struct" {
            return Ok(TypeSpecifier::Named(word));
        }
        let name = match self.peek() {
            Tok::Ident(_) => Some(self.ident()?),
            _ => None,
        };
        self.expect_punct("{")?;
        let mut members = Vec::new();
        while !self.eat_punct("}") {
            if self.at_eof() {
                return error(line, "unterminated struct");
            }
            let precision = self.precision_qualifier();
            let spec = self.type_specifier()?;
            let mut names = Vec::new();
            loop {
                let n = self.ident()?;
                let size = self.array_size()?;
                names.push((n, size));
                if !self.eat_punct(",") {
                    break;
                }
            }
            self.expect_punct(";")?;
            members.push(StructMember {
                precision,
                spec,
                names,
            });
        }
        Ok(TypeSpecifier::Struct(StructSpecifier { name, members }))
    }

    fn array_size(&mut self) -> PResult<Option<Expr>> {
        if !self.eat_punct("[") {
            return Ok(None);
        }
        let e = self.conditional()?;
        self.expect_punct("]")?;
        Ok(Some(e))
    }

    fn declarators(&mut self, ty: FullType) -> PResult<Declaration> {
        let mut vars = Vec::new();
        // `struct S { ... }, a;`: an empty declaration followed by declarators (GLSL ES 1.00
        // §9, init_declarator_list after a single_declaration of the type alone).
        let empty_first = self.eat_punct(",");
        if empty_first || !self.eat_punct(";") {
            loop {
                let line = self.line();
                let name = self.ident()?;
                let array = self.array_size()?;
                let init = if self.eat_punct("=") {
                    Some(self.assignment()?)
                } else {
                    None
                };
                vars.push(Declarator {
                    name,
                    array,
                    init,
                    line,
                });
                if !self.eat_punct(",") {
                    break;
                }
            }
            self.expect_punct(";")?;
        }
        Ok(Declaration::Variables { ty, vars })
    }

    fn function_header(&mut self, ret: FullType, name: String) -> PResult<FunctionHeader> {
        self.expect_punct("(")?;
        let mut params = Vec::new();
        if self.is_word("void") && *self.peek_at(1) == Tok::Punct(")") {
            self.bump();
        }
        if !self.eat_punct(")") {
            loop {
                let is_const = self.eat_word("const");
                let dir = if self.eat_word("in") {
                    ParamDir::In
                } else if self.eat_word("out") {
                    ParamDir::Out
                } else if self.eat_word("inout") {
                    ParamDir::InOut
                } else {
                    ParamDir::In
                };
                let precision = self.precision_qualifier();
                let spec = self.type_specifier()?;
                let name = match self.peek() {
                    Tok::Ident(_) => Some(self.ident()?),
                    _ => None,
                };
                let array = self.array_size()?;
                params.push(Param {
                    is_const,
                    dir,
                    precision,
                    spec,
                    name,
                    array,
                });
                if self.eat_punct(")") {
                    break;
                }
                self.expect_punct(",")?;
            }
        }
        Ok(FunctionHeader { ret, name, params })
    }

    // ---- statements --------------------------------------------------------------------

    fn block(&mut self) -> PResult<Vec<Stmt>> {
        let line = self.line();
        self.expect_punct("{")?;
        let mut stmts = Vec::new();
        while !self.eat_punct("}") {
            if self.at_eof() {
                return error(line, "unterminated block");
            }
            stmts.push(self.statement()?);
        }
        Ok(stmts)
    }

    /// Whether the statement here is a declaration: it starts with a qualifier, a precision,
    /// `struct`, or a type name followed by a name (`vec4 x`, `S s`).
    fn at_declaration(&self) -> bool {
        match self.peek() {
            Tok::Ident(w) => {
                w == "struct"
                    || w == "invariant"
                    || Precision::from_name(w).is_some()
                    || STORAGE.iter().any(|(n, _)| n == w)
                    || matches!(self.peek_at(1), Tok::Ident(_))
            }
            _ => false,
        }
    }

    fn statement(&mut self) -> PResult<Stmt> {
        let line = self.line();
        if self.is_punct("{") {
            return Ok(Stmt::Block(self.block()?));
        }
        if self.eat_punct(";") {
            return Ok(Stmt::Empty);
        }
        if let Tok::Ident(w) = self.peek().clone() {
            match w.as_str() {
                "if" => {
                    self.bump();
                    self.expect_punct("(")?;
                    let cond = self.expression()?;
                    self.expect_punct(")")?;
                    let then = Box::new(self.statement()?);
                    let otherwise = if self.eat_word("else") {
                        Some(Box::new(self.statement()?))
                    } else {
                        None
                    };
                    return Ok(Stmt::If {
                        cond,
                        then,
                        otherwise,
                    });
                }
                "for" => {
                    self.bump();
                    self.expect_punct("(")?;
                    let init = Box::new(self.simple_statement()?);
                    let cond = if self.is_punct(";") {
                        None
                    } else {
                        Some(self.expression()?)
                    };
                    self.expect_punct(";")?;
                    let step = if self.is_punct(")") {
                        None
                    } else {
                        Some(self.expression()?)
                    };
                    self.expect_punct(")")?;
                    let body = Box::new(self.statement()?);
                    return Ok(Stmt::For {
                        init,
                        cond,
                        step,
                        body,
                    });
                }
                "while" => {
                    self.bump();
                    self.expect_punct("(")?;
                    let cond = self.expression()?;
                    self.expect_punct(")")?;
                    let body = Box::new(self.statement()?);
                    return Ok(Stmt::While { cond, body });
                }
                "do" => {
                    self.bump();
                    let body = Box::new(self.statement()?);
                    if !self.eat_word("while") {
                        return error(self.line(), "expected `while` after a `do` body");
                    }
                    self.expect_punct("(")?;
                    let cond = self.expression()?;
                    self.expect_punct(")")?;
                    self.expect_punct(";")?;
                    return Ok(Stmt::DoWhile { body, cond });
                }
                "return" => {
                    self.bump();
                    let value = if self.is_punct(";") {
                        None
                    } else {
                        Some(self.expression()?)
                    };
                    self.expect_punct(";")?;
                    return Ok(Stmt::Return(value, line));
                }
                "break" | "continue" | "discard" => {
                    self.bump();
                    self.expect_punct(";")?;
                    return Ok(match w.as_str() {
                        "break" => Stmt::Break,
                        "continue" => Stmt::Continue,
                        _ => Stmt::Discard,
                    });
                }
                "precision" => return Ok(Stmt::Precision(self.precision_stmt()?)),
                _ => {}
            }
        }
        self.simple_statement()
    }

    /// A declaration or an expression statement (or `;`), as a `for` initializer is too.
    fn simple_statement(&mut self) -> PResult<Stmt> {
        if self.eat_punct(";") {
            return Ok(Stmt::Empty);
        }
        if let Some(d) = self.invariant_list()? {
            return Ok(Stmt::Declaration(d));
        }
        if self.at_declaration() {
            let ty = self.full_type()?;
            return Ok(Stmt::Declaration(self.declarators(ty)?));
        }
        let e = self.expression()?;
        self.expect_punct(";")?;
        Ok(Stmt::Expr(e))
    }

    // ---- expressions -------------------------------------------------------------------

    fn expression(&mut self) -> PResult<Expr> {
        let mut e = self.assignment()?;
        while self.is_punct(",") {
            let line = self.line();
            self.bump();
            let r = self.assignment()?;
            e = Expr::new(ExprKind::Comma(Box::new(e), Box::new(r)), line);
        }
        Ok(e)
    }

    fn assignment(&mut self) -> PResult<Expr> {
        let lhs = self.conditional()?;
        let op = match self.peek() {
            Tok::Punct("=") => None,
            Tok::Punct("+=") => Some(BinaryOp::Add),
            Tok::Punct("-=") => Some(BinaryOp::Sub),
            Tok::Punct("*=") => Some(BinaryOp::Mul),
            Tok::Punct("/=") => Some(BinaryOp::Div),
            Tok::Punct("%=") => Some(BinaryOp::Mod),
            Tok::Punct("<<=") => Some(BinaryOp::Shl),
            Tok::Punct(">>=") => Some(BinaryOp::Shr),
            Tok::Punct("&=") => Some(BinaryOp::BitAnd),
            Tok::Punct("^=") => Some(BinaryOp::BitXor),
            Tok::Punct("|=") => Some(BinaryOp::BitOr),
            _ => return Ok(lhs),
        };
        let line = self.line();
        self.bump();
        let rhs = self.assignment()?;
        Ok(Expr::new(
            ExprKind::Assign(op, Box::new(lhs), Box::new(rhs)),
            line,
        ))
    }

    fn conditional(&mut self) -> PResult<Expr> {
        let cond = self.binary(0)?;
        if !self.is_punct("?") {
            return Ok(cond);
        }
        let line = self.line();
        self.bump();
        let a = self.expression()?;
        self.expect_punct(":")?;
        let b = self.assignment()?;
        Ok(Expr::new(
            ExprKind::Ternary(Box::new(cond), Box::new(a), Box::new(b)),
            line,
        ))
    }

    /// Binary operators by precedence level, loosest first.
    fn binary(&mut self, level: usize) -> PResult<Expr> {
        const LEVELS: [&[(&str, BinaryOp)]; 10] = [
            &[("||", BinaryOp::Or)],
            &[("^^", BinaryOp::Xor)],
            &[("&&", BinaryOp::And)],
            &[("|", BinaryOp::BitOr)],
            &[("^", BinaryOp::BitXor)],
            &[("&", BinaryOp::BitAnd)],
            &[("==", BinaryOp::Eq), ("!=", BinaryOp::NotEq)],
            &[
                ("<", BinaryOp::Less),
                (">", BinaryOp::Greater),
                ("<=", BinaryOp::LessEq),
                (">=", BinaryOp::GreaterEq),
            ],
            &[("<<", BinaryOp::Shl), (">>", BinaryOp::Shr)],
            &[("+", BinaryOp::Add), ("-", BinaryOp::Sub)],
        ];
        if level == LEVELS.len() {
            return self.multiplicative();
        }
        let mut e = self.binary(level + 1)?;
        loop {
            let op = LEVELS[level]
                .iter()
                .find(|(p, _)| self.is_punct(p))
                .map(|(_, op)| *op);
            let Some(op) = op else { break };
            let line = self.line();
            self.bump();
            let r = self.binary(level + 1)?;
            e = Expr::new(ExprKind::Binary(op, Box::new(e), Box::new(r)), line);
        }
        Ok(e)
    }

    fn multiplicative(&mut self) -> PResult<Expr> {
        let mut e = self.unary()?;
        loop {
            let op = match self.peek() {
                Tok::Punct("*") => BinaryOp::Mul,
                Tok::Punct("/") => BinaryOp::Div,
                Tok::Punct("%") => BinaryOp::Mod,
                _ => break,
            };
            let line = self.line();
            self.bump();
            let r = self.unary()?;
            e = Expr::new(ExprKind::Binary(op, Box::new(e), Box::new(r)), line);
        }
        Ok(e)
    }

    fn unary(&mut self) -> PResult<Expr> {
        let op = match self.peek() {
            Tok::Punct("-") => UnaryOp::Neg,
            Tok::Punct("+") => UnaryOp::Plus,
            Tok::Punct("!") => UnaryOp::Not,
            Tok::Punct("~") => UnaryOp::BitNot,
            Tok::Punct("++") => UnaryOp::PreInc,
            Tok::Punct("--") => UnaryOp::PreDec,
            _ => return self.postfix(),
        };
        let line = self.line();
        self.bump();
        let e = self.unary()?;
        Ok(Expr::new(ExprKind::Unary(op, Box::new(e)), line))
    }

    fn postfix(&mut self) -> PResult<Expr> {
        let mut e = self.primary()?;
        loop {
            let line = self.line();
            if self.eat_punct("[") {
                let index = self.expression()?;
                self.expect_punct("]")?;
                e = Expr::new(ExprKind::Index(Box::new(e), Box::new(index)), line);
            } else if self.eat_punct(".") {
                let name = self.ident()?;
                e = Expr::new(ExprKind::Field(Box::new(e), name), line);
            } else if self.eat_punct("++") {
                e = Expr::new(ExprKind::Unary(UnaryOp::PostInc, Box::new(e)), line);
            } else if self.eat_punct("--") {
                e = Expr::new(ExprKind::Unary(UnaryOp::PostDec, Box::new(e)), line);
            } else {
                return Ok(e);
            }
        }
    }

    fn primary(&mut self) -> PResult<Expr> {
        let line = self.line();
        let tok = self.peek().clone();
        if matches!(tok, Tok::Punct(p) if p != "(") || tok == Tok::Eof {
            return error(
                line,
                format!("expected an expression, found {}", self.describe()),
            );
        }
        self.bump();
        match tok {
            Tok::Float(text) => match text.parse::<f32>() {
                Ok(v) => Ok(Expr::new(ExprKind::Float(v), line)),
                Err(_) => error(line, format!("cannot read the float `{text}`")),
            },
            Tok::Int(v) => Ok(Expr::new(ExprKind::Int(v), line)),
            Tok::Ident(w) if w == "true" || w == "false" => {
                Ok(Expr::new(ExprKind::Bool(w == "true"), line))
            }
            Tok::Ident(name) => {
                if !self.eat_punct("(") {
                    return Ok(Expr::new(ExprKind::Ident(name), line));
                }
                let mut args = Vec::new();
                if self.is_word("void") && *self.peek_at(1) == Tok::Punct(")") {
                    self.bump();
                }
                if !self.eat_punct(")") {
                    loop {
                        args.push(self.assignment()?);
                        if self.eat_punct(")") {
                            break;
                        }
                        self.expect_punct(",")?;
                    }
                }
                Ok(Expr::new(ExprKind::Call(name, args), line))
            }
            _ => {
                // `(`: a parenthesized expression.
                let e = self.expression()?;
                self.expect_punct(")")?;
                Ok(e)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declarations_functions_and_statements() {
        let src = "#extension GL_EXT_draw_buffers : require\n\
            precision mediump float;\n\
            struct _uS { highp float _ux; mediump vec2 _uy[2]; };\n\
            uniform _uS _uu;\n\
            uniform highp vec4 _ua, _ub[3];\n\
            invariant varying highp vec3 _uv;\n\
            highp float _uf(in highp float _ut, out highp vec2 _uo);\n\
            void main(){\n\
              const highp float s15 = 0.5;\n\
              for (mediump int _ui = 0; (_ui < 8); (_ui++)) { if ((_ua.x > 0.0)) continue; else break; }\n\
              (gl_FragData[0] = ((_uu._ux > s15) ? vec4(1.0) : (-_ub[1].yzwx)));\n\
              _uS _us; _us = _uu;\n\
              return ;\n\
            }\n";
        let s = parse(src).unwrap();
        assert_eq!(s.directives, ["#extension GL_EXT_draw_buffers : require"]);
        assert_eq!(s.items.len(), 7, "{:#?}", s.items);
        match &s.items[5] {
            External::Function { header, body, .. } => {
                assert_eq!(header.name, "_uf");
                assert_eq!(header.params[1].dir, ParamDir::Out);
                assert!(body.is_none());
            }
            other => panic!("{other:?}"),
        }
        let External::Function {
            body: Some(body), ..
        } = &s.items[6]
        else {
            panic!()
        };
        assert_eq!(body.len(), 6);
        assert!(matches!(body[1], Stmt::For { .. }));
        assert!(matches!(body[3], Stmt::Declaration(_)));
        assert!(matches!(body[5], Stmt::Return(None, 13)));
    }

    #[test]
    fn precedence_and_errors_with_lines() {
        let s = parse("void main(){ x = a + b * c - -d; }").unwrap();
        let External::Function {
            body: Some(body), ..
        } = &s.items[0]
        else {
            panic!()
        };
        let Stmt::Expr(e) = &body[0] else { panic!() };
        let ExprKind::Assign(None, _, rhs) = &e.kind else {
            panic!()
        };
        // (a + (b * c)) - (-d)
        let ExprKind::Binary(BinaryOp::Sub, l, r) = &rhs.kind else {
            panic!("{rhs:?}")
        };
        assert!(matches!(l.kind, ExprKind::Binary(BinaryOp::Add, _, _)));
        assert!(matches!(r.kind, ExprKind::Unary(UnaryOp::Neg, _)));
        let e = parse("void main(){\n x = (1.0;\n}").unwrap_err();
        assert_eq!(e.line, 2, "{e}");
        assert!(e.message.contains("expected `)`"), "{e}");
    }
}
