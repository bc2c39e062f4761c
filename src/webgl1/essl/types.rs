//! Types, precisions and names of an ESSL 1.00 shader ([`check`]).
//!
//! Every expression gets its type and its precision from its operands up, by GLSL ES 1.00
//! §4.5.2: an operation has the highest precision of its operands, a constant has none, a
//! texture lookup has its sampler's, a user function's call its declared return precision.
//! (Where no operand has one, the consumer's precision applies; that top-down step is the
//! printer's, which knows the consumer.) Every declaration, parameter, return type and struct
//! member of a float, int or sampler type is given its precision explicitly, from the default
//! precision in scope where it has none, so that what comes after reads one rule.

use super::ast::*;
use super::{error, EsslError};
use crate::profile::Precision;
use crate::webgl1::angle::Stage;
use std::collections::HashMap;
use std::rc::Rc;

#[derive(Debug, Clone, PartialEq)]
pub enum Type {
    Void,
    Float,
    Int,
    Bool,
    Vec(u8),
    IVec(u8),
    BVec(u8),
    Mat(u8),
    Sampler2D,
    SamplerCube,
    Struct(Rc<StructType>),
    /// An array and its size (0 for `gl_FragData`, whose size is the context's).
    Array(Box<Type>, u32),
}

#[derive(Debug, Clone, PartialEq)]
pub struct StructType {
    pub name: String,
    pub fields: Vec<StructField>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct StructField {
    pub name: String,
    pub ty: Type,
    pub precision: Option<Precision>,
}

impl Type {
    fn from_basic(b: BasicType) -> Type {
        match b {
            BasicType::Void => Type::Void,
            BasicType::Float => Type::Float,
            BasicType::Int => Type::Int,
            BasicType::Bool => Type::Bool,
            BasicType::Vec(n) => Type::Vec(n),
            BasicType::IVec(n) => Type::IVec(n),
            BasicType::BVec(n) => Type::BVec(n),
            BasicType::Mat(n) => Type::Mat(n),
            BasicType::Sampler2D => Type::Sampler2D,
            BasicType::SamplerCube => Type::SamplerCube,
        }
    }

    /// float, vecN or matN: the values the precision model rounds.
    pub fn is_float(&self) -> bool {
        matches!(self, Type::Float | Type::Vec(_) | Type::Mat(_))
    }

    pub fn is_int(&self) -> bool {
        matches!(self, Type::Int | Type::IVec(_))
    }

    pub fn is_sampler(&self) -> bool {
        matches!(self, Type::Sampler2D | Type::SamplerCube)
    }

    /// Whether values of this type carry a precision (float, int and sampler types).
    pub fn has_precision(&self) -> bool {
        self.is_float() || self.is_int() || self.is_sampler()
    }

    fn is_scalar(&self) -> bool {
        matches!(self, Type::Float | Type::Int | Type::Bool)
    }

    /// The element type of an array, the type itself otherwise.
    pub fn element(&self) -> &Type {
        match self {
            Type::Array(t, _) => t,
            t => t,
        }
    }

    /// The scalar of a scalar, vector or matrix type.
    fn scalar(&self) -> Option<Type> {
        match self {
            Type::Float | Type::Vec(_) | Type::Mat(_) => Some(Type::Float),
            Type::Int | Type::IVec(_) => Some(Type::Int),
            Type::Bool | Type::BVec(_) => Some(Type::Bool),
            _ => None,
        }
    }

    fn vector(scalar: &Type, n: u8) -> Option<Type> {
        Some(match (scalar, n) {
            (s, 1) => s.clone(),
            (Type::Float, n) => Type::Vec(n),
            (Type::Int, n) => Type::IVec(n),
            (Type::Bool, n) => Type::BVec(n),
            _ => return None,
        })
    }

    /// The GLSL name (`vec4`, `S`, `float[3]`).
    pub fn name(&self) -> String {
        match self {
            Type::Void => "void".into(),
            Type::Float => "float".into(),
            Type::Int => "int".into(),
            Type::Bool => "bool".into(),
            Type::Vec(n) => format!("vec{n}"),
            Type::IVec(n) => format!("ivec{n}"),
            Type::BVec(n) => format!("bvec{n}"),
            Type::Mat(n) => format!("mat{n}"),
            Type::Sampler2D => "sampler2D".into(),
            Type::SamplerCube => "samplerCube".into(),
            Type::Struct(s) => s.name.clone(),
            Type::Array(t, n) => format!("{}[{n}]", t.name()),
        }
    }
}

/// What a name refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymbolKind {
    Uniform,
    Attribute,
    Varying,
    /// A `const` variable.
    Const,
    /// A global variable without a storage qualifier.
    Global,
    Local,
    Param(ParamDir),
    /// `gl_FragCoord`, `gl_FrontFacing`, `gl_PointCoord`.
    BuiltinInput,
    /// `gl_Position`, `gl_PointSize`, `gl_FragColor`, `gl_FragData`, `gl_FragDepthEXT`.
    BuiltinOutput,
    /// `gl_DepthRange`.
    BuiltinUniform,
    /// `gl_MaxDrawBuffers` and the other limits.
    BuiltinConst,
}

impl SymbolKind {
    /// A value that comes into the shader from outside it (and so arrives at whatever precision
    /// the outside had): uniforms, attributes, fragment-stage varyings and built-in inputs.
    pub fn is_input(self, stage: Stage) -> bool {
        match self {
            SymbolKind::Uniform
            | SymbolKind::Attribute
            | SymbolKind::BuiltinInput
            | SymbolKind::BuiltinUniform => true,
            SymbolKind::Varying => stage == Stage::Fragment,
            _ => false,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Symbol {
    ty: Type,
    precision: Option<Precision>,
    kind: SymbolKind,
    /// The value of a `const int`, for array sizes.
    value: Option<i64>,
}

/// A user function's signature.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionSig {
    pub name: String,
    pub params: Vec<(Type, Option<Precision>, ParamDir)>,
    pub ret: Type,
    pub ret_precision: Option<Precision>,
}

/// What the checker learnt beyond the annotations: the user functions.
#[derive(Debug, Clone, Default)]
pub struct Checked {
    /// Each user function once (a prototype and its definition share one).
    pub functions: Vec<FunctionSig>,
    /// The signature of each function item of the shader (prototype or definition), in order.
    pub items: Vec<FunctionSig>,
    /// The shader's interface: its attributes, uniforms and varyings, in order.
    pub interface: Vec<InterfaceVariable>,
}

/// A global `attribute`, `uniform` or `varying` as declared.
#[derive(Debug, Clone, PartialEq)]
pub struct InterfaceVariable {
    pub name: String,
    /// `Uniform`, `Attribute` or `Varying`.
    pub kind: SymbolKind,
    /// The type, an array's size included.
    pub ty: Type,
    /// The precision written in the declaration, if any (not the default it gets).
    pub written_precision: Option<Precision>,
    pub line: u32,
}

impl Checked {
    /// The user function `name` that takes exactly `args` (ESSL 1.00 has no implicit
    /// conversions).
    pub fn function(&self, name: &str, args: &[Type]) -> Option<&FunctionSig> {
        find_function(&self.functions, name, args)
    }
}

fn find_function<'a>(
    functions: &'a [FunctionSig],
    name: &str,
    args: &[Type],
) -> Option<&'a FunctionSig> {
    functions.iter().find(|f| {
        f.name == name
            && f.params.len() == args.len()
            && f.params.iter().zip(args).all(|(p, a)| p.0 == *a)
    })
}

#[derive(Default)]
struct Scope {
    symbols: HashMap<String, Symbol>,
    structs: HashMap<String, Rc<StructType>>,
    defaults: HashMap<&'static str, Precision>,
}

struct Checker {
    stage: Stage,
    scopes: Vec<Scope>,
    functions: Vec<FunctionSig>,
    items: Vec<FunctionSig>,
    interface: Vec<InterfaceVariable>,
    /// The function being checked: its return type and precision.
    current: Option<(Type, Option<Precision>)>,
}

type CResult<T> = Result<T, EsslError>;

/// Annotate every expression of `shader` with its type, precision and symbol, and give every
/// declaration its precision explicitly. `stage` decides the built-in variables.
pub fn check(shader: &mut Shader, stage: Stage) -> Result<Checked, EsslError> {
    let mut c = Checker {
        stage,
        scopes: vec![Scope::default()],
        functions: Vec::new(),
        items: Vec::new(),
        interface: Vec::new(),
        current: None,
    };
    c.builtins();
    c.scopes.push(Scope::default());
    for item in &mut shader.items {
        c.external(item)?;
    }
    Ok(Checked {
        functions: c.functions,
        items: c.items,
        interface: c.interface,
    })
}

/// The default-precision key of a type: float, int, sampler2D or samplerCube.
fn default_key(ty: &Type) -> Option<&'static str> {
    match ty.element() {
        t if t.is_float() => Some("float"),
        t if t.is_int() => Some("int"),
        Type::Sampler2D => Some("sampler2D"),
        Type::SamplerCube => Some("samplerCube"),
        _ => None,
    }
}

fn max_precision(a: Option<Precision>, b: Option<Precision>) -> Option<Precision> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

impl Checker {
    fn builtins(&mut self) {
        use Precision::{Highp, Mediump};
        let stage = self.stage;
        let s = &mut self.scopes[0];
        for (key, p) in match stage {
            Stage::Vertex => [
                ("float", Highp),
                ("int", Highp),
                ("sampler2D", Precision::Lowp),
                ("samplerCube", Precision::Lowp),
            ]
            .as_slice(),
            Stage::Fragment => [
                ("int", Mediump),
                ("sampler2D", Precision::Lowp),
                ("samplerCube", Precision::Lowp),
            ]
            .as_slice(),
        } {
            s.defaults.insert(key, *p);
        }
        let mut add = |name: &str, ty: Type, precision, kind| {
            s.symbols.insert(
                name.to_string(),
                Symbol {
                    ty,
                    precision,
                    kind,
                    value: None,
                },
            );
        };
        match stage {
            Stage::Vertex => {
                add(
                    "gl_Position",
                    Type::Vec(4),
                    Some(Highp),
                    SymbolKind::BuiltinOutput,
                );
                add(
                    "gl_PointSize",
                    Type::Float,
                    Some(Mediump),
                    SymbolKind::BuiltinOutput,
                );
            }
            Stage::Fragment => {
                add(
                    "gl_FragCoord",
                    Type::Vec(4),
                    Some(Mediump),
                    SymbolKind::BuiltinInput,
                );
                add("gl_FrontFacing", Type::Bool, None, SymbolKind::BuiltinInput);
                add(
                    "gl_PointCoord",
                    Type::Vec(2),
                    Some(Mediump),
                    SymbolKind::BuiltinInput,
                );
                add(
                    "gl_FragColor",
                    Type::Vec(4),
                    Some(Mediump),
                    SymbolKind::BuiltinOutput,
                );
                add(
                    "gl_FragData",
                    Type::Array(Box::new(Type::Vec(4)), 0),
                    Some(Mediump),
                    SymbolKind::BuiltinOutput,
                );
                // EXT_frag_depth: highp where the stage has it; only tiers with fragment highp
                // grant the extension.
                add(
                    "gl_FragDepthEXT",
                    Type::Float,
                    Some(Highp),
                    SymbolKind::BuiltinOutput,
                );
            }
        }
        let depth_range = Rc::new(StructType {
            name: "gl_DepthRangeParameters".into(),
            fields: ["near", "far", "diff"]
                .map(|n| StructField {
                    name: n.into(),
                    ty: Type::Float,
                    precision: Some(Highp),
                })
                .to_vec(),
        });
        add(
            "gl_DepthRange",
            Type::Struct(depth_range),
            None,
            SymbolKind::BuiltinUniform,
        );
        for name in [
            "gl_MaxVertexAttribs",
            "gl_MaxVertexUniformVectors",
            "gl_MaxVaryingVectors",
            "gl_MaxVertexTextureImageUnits",
            "gl_MaxCombinedTextureImageUnits",
            "gl_MaxTextureImageUnits",
            "gl_MaxFragmentUniformVectors",
            "gl_MaxDrawBuffers",
        ] {
            add(name, Type::Int, Some(Mediump), SymbolKind::BuiltinConst);
        }
    }

    fn push(&mut self) {
        self.scopes.push(Scope::default());
    }

    fn pop(&mut self) {
        self.scopes.pop();
    }

    fn lookup(&self, name: &str) -> Option<&Symbol> {
        self.scopes.iter().rev().find_map(|s| s.symbols.get(name))
    }

    fn lookup_struct(&self, name: &str) -> Option<Rc<StructType>> {
        self.scopes
            .iter()
            .rev()
            .find_map(|s| s.structs.get(name).cloned())
    }

    fn default_precision(&self, key: &str) -> Option<Precision> {
        self.scopes
            .iter()
            .rev()
            .find_map(|s| s.defaults.get(key).copied())
    }

    fn declare(&mut self, name: &str, sym: Symbol) {
        self.scopes
            .last_mut()
            .expect("a scope")
            .symbols
            .insert(name.to_string(), sym);
    }

    /// The precision a declaration of `ty` has: its own, or the default in scope.
    fn resolve_precision(
        &self,
        ty: &Type,
        written: Option<Precision>,
        line: u32,
    ) -> CResult<Option<Precision>> {
        let Some(key) = default_key(ty) else {
            return Ok(None);
        };
        match written.or_else(|| self.default_precision(key)) {
            Some(p) => Ok(Some(p)),
            None => error(
                line,
                format!("no precision for a {} declaration", ty.name()),
            ),
        }
    }

    fn const_int(&self, e: &Expr) -> Option<i64> {
        match &e.kind {
            ExprKind::Int(v) => Some(*v),
            ExprKind::Ident(n) => self.lookup(n).and_then(|s| s.value),
            ExprKind::Unary(UnaryOp::Neg, a) => self.const_int(a).map(|v| -v),
            ExprKind::Binary(op, a, b) => {
                let (a, b) = (self.const_int(a)?, self.const_int(b)?);
                match op {
                    BinaryOp::Add => a.checked_add(b),
                    BinaryOp::Sub => a.checked_sub(b),
                    BinaryOp::Mul => a.checked_mul(b),
                    BinaryOp::Div if b != 0 => Some(a / b),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    fn array_size(&mut self, size: &mut Option<Expr>, line: u32) -> CResult<Option<u32>> {
        let Some(e) = size else { return Ok(None) };
        self.expr(e)?;
        match self.const_int(e) {
            Some(n) if n > 0 && n <= u32::MAX as i64 => Ok(Some(n as u32)),
            _ => error(
                line,
                "an array size that is not a positive integer constant",
            ),
        }
    }

    fn wrap_array(ty: Type, size: Option<u32>) -> Type {
        match size {
            Some(n) => Type::Array(Box::new(ty), n),
            None => ty,
        }
    }

    /// The type a specifier names; a struct specifier is declared in the current scope.
    fn specifier(&mut self, spec: &mut TypeSpecifier, line: u32) -> CResult<Type> {
        match spec {
            TypeSpecifier::Basic(b) => Ok(Type::from_basic(*b)),
            TypeSpecifier::Named(n) => match self.lookup_struct(n) {
                Some(s) => Ok(Type::Struct(s)),
                None => error(line, format!("unknown type `{n}`")),
            },
            TypeSpecifier::Struct(s) => {
                let mut fields = Vec::new();
                for m in &mut s.members {
                    let base = self.specifier(&mut m.spec, line)?;
                    let p = self.resolve_precision(&base, m.precision, line)?;
                    m.precision = p;
                    for (name, size) in &mut m.names {
                        let n = self.array_size(size, line)?;
                        fields.push(StructField {
                            name: name.clone(),
                            ty: Checker::wrap_array(base.clone(), n),
                            precision: p,
                        });
                    }
                }
                let name = s.name.clone().unwrap_or_default();
                let st = Rc::new(StructType {
                    name: name.clone(),
                    fields,
                });
                if !name.is_empty() {
                    self.scopes
                        .last_mut()
                        .expect("a scope")
                        .structs
                        .insert(name, st.clone());
                }
                Ok(Type::Struct(st))
            }
        }
    }

    fn external(&mut self, item: &mut External) -> CResult<()> {
        match item {
            External::Precision(p) => {
                self.precision_stmt(p);
                Ok(())
            }
            External::Declaration(d) => self.declaration(d, true),
            External::Function { header, body, line } => {
                let line = *line;
                let ret = self.specifier(&mut header.ret.spec, line)?;
                header.ret.precision = self.resolve_precision(&ret, header.ret.precision, line)?;
                let mut params = Vec::new();
                for p in &mut header.params {
                    let base = self.specifier(&mut p.spec, line)?;
                    let n = self.array_size(&mut p.array, line)?;
                    let ty = Checker::wrap_array(base, n);
                    p.precision = self.resolve_precision(&ty, p.precision, line)?;
                    params.push((ty, p.precision, p.dir));
                }
                let sig = FunctionSig {
                    name: header.name.clone(),
                    params,
                    ret: ret.clone(),
                    ret_precision: header.ret.precision,
                };
                let types: Vec<Type> = sig.params.iter().map(|p| p.0.clone()).collect();
                if find_function(&self.functions, &header.name, &types).is_none() {
                    self.functions.push(sig.clone());
                }
                self.items.push(sig.clone());
                let Some(body) = body else { return Ok(()) };
                self.push();
                for (p, (ty, precision, dir)) in header.params.iter().zip(&sig.params) {
                    if let Some(name) = &p.name {
                        self.declare(
                            name,
                            Symbol {
                                ty: ty.clone(),
                                precision: *precision,
                                kind: SymbolKind::Param(*dir),
                                value: None,
                            },
                        );
                    }
                }
                self.current = Some((ret, header.ret.precision));
                for s in body.iter_mut() {
                    self.stmt(s)?;
                }
                self.current = None;
                self.pop();
                Ok(())
            }
        }
    }

    fn precision_stmt(&mut self, p: &PrecisionStmt) {
        let key = match p.ty {
            BasicType::Float => "float",
            BasicType::Int => "int",
            BasicType::Sampler2D => "sampler2D",
            BasicType::SamplerCube => "samplerCube",
            _ => return,
        };
        self.scopes
            .last_mut()
            .expect("a scope")
            .defaults
            .insert(key, p.precision);
    }

    fn declaration(&mut self, d: &mut Declaration, global: bool) -> CResult<()> {
        let Declaration::Variables { ty, vars } = d else {
            return Ok(());
        };
        let line = vars.first().map_or(0, |v| v.line);
        let base = self.specifier(&mut ty.spec, line)?;
        let written_precision = ty.precision;
        ty.precision = self.resolve_precision(&base, ty.precision, line)?;
        let kind = match ty.storage {
            Some(Storage::Uniform) => SymbolKind::Uniform,
            Some(Storage::Attribute) => SymbolKind::Attribute,
            Some(Storage::Varying) => SymbolKind::Varying,
            Some(Storage::Const) => SymbolKind::Const,
            None if global => SymbolKind::Global,
            None => SymbolKind::Local,
        };
        for v in vars {
            let n = self.array_size(&mut v.array, v.line)?;
            let vty = Checker::wrap_array(base.clone(), n);
            let mut value = None;
            if let Some(init) = &mut v.init {
                self.expr(init)?;
                if init.ty != vty {
                    return error(
                        v.line,
                        format!(
                            "`{}` ({}) initialized with a {}",
                            v.name,
                            vty.name(),
                            init.ty.name()
                        ),
                    );
                }
                if kind == SymbolKind::Const && vty == Type::Int {
                    value = self.const_int(init);
                }
            }
            if global
                && matches!(
                    kind,
                    SymbolKind::Uniform | SymbolKind::Attribute | SymbolKind::Varying
                )
            {
                self.interface.push(InterfaceVariable {
                    name: v.name.clone(),
                    kind,
                    ty: vty.clone(),
                    written_precision,
                    line: v.line,
                });
            }
            self.declare(
                &v.name,
                Symbol {
                    ty: vty,
                    precision: ty.precision,
                    kind,
                    value,
                },
            );
        }
        Ok(())
    }

    fn stmt(&mut self, s: &mut Stmt) -> CResult<()> {
        match s {
            Stmt::Declaration(d) => self.declaration(d, false),
            Stmt::Precision(p) => {
                self.precision_stmt(p);
                Ok(())
            }
            Stmt::Expr(e) => self.expr(e),
            Stmt::Block(b) => {
                self.push();
                for s in b.iter_mut() {
                    self.stmt(s)?;
                }
                self.pop();
                Ok(())
            }
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                self.expr(cond)?;
                self.scoped(then)?;
                if let Some(o) = otherwise {
                    self.scoped(o)?;
                }
                Ok(())
            }
            Stmt::For {
                init,
                cond,
                step,
                body,
            } => {
                self.push();
                self.stmt(init)?;
                if let Some(c) = cond {
                    self.expr(c)?;
                }
                if let Some(s) = step {
                    self.expr(s)?;
                }
                self.scoped(body)?;
                self.pop();
                Ok(())
            }
            Stmt::While { cond, body } => {
                self.push();
                self.expr(cond)?;
                self.scoped(body)?;
                self.pop();
                Ok(())
            }
            Stmt::DoWhile { body, cond } => {
                self.scoped(body)?;
                self.expr(cond)
            }
            Stmt::Return(value, line) => {
                if let Some(v) = value {
                    self.expr(v)?;
                    let want = self.current.as_ref().map(|c| &c.0);
                    if want != Some(&v.ty) {
                        return error(
                            *line,
                            format!(
                                "`return` of a {} from a function of another type",
                                v.ty.name()
                            ),
                        );
                    }
                }
                Ok(())
            }
            Stmt::Break | Stmt::Continue | Stmt::Discard | Stmt::Empty => Ok(()),
        }
    }

    /// A statement in a scope of its own (an `if` branch, a loop body).
    fn scoped(&mut self, s: &mut Stmt) -> CResult<()> {
        self.push();
        let r = self.stmt(s);
        self.pop();
        r
    }

    fn expr(&mut self, e: &mut Expr) -> CResult<()> {
        let line = e.line;
        let (ty, precision, symbol) = match &mut e.kind {
            ExprKind::Ident(name) => match self.lookup(name) {
                Some(s) => (s.ty.clone(), s.precision, Some(s.kind)),
                None => return error(line, format!("unknown name `{name}`")),
            },
            ExprKind::Float(_) => (Type::Float, None, None),
            ExprKind::Int(_) => (Type::Int, None, None),
            ExprKind::Bool(_) => (Type::Bool, None, None),
            ExprKind::Unary(op, a) => {
                self.expr(a)?;
                match op {
                    UnaryOp::Not => (Type::Bool, None, None),
                    _ => (a.ty.clone(), a.precision, None),
                }
            }
            ExprKind::Binary(op, a, b) => {
                self.expr(a)?;
                self.expr(b)?;
                let p = max_precision(a.precision, b.precision);
                match op {
                    BinaryOp::Less
                    | BinaryOp::Greater
                    | BinaryOp::LessEq
                    | BinaryOp::GreaterEq
                    | BinaryOp::Eq
                    | BinaryOp::NotEq
                    | BinaryOp::And
                    | BinaryOp::Or
                    | BinaryOp::Xor => (Type::Bool, None, None),
                    _ => match arithmetic(*op, &a.ty, &b.ty) {
                        Some(t) => (t, p, None),
                        None => {
                            return error(
                                line,
                                format!(
                                    "cannot type {} {} {}",
                                    a.ty.name(),
                                    op.symbol(),
                                    b.ty.name()
                                ),
                            )
                        }
                    },
                }
            }
            ExprKind::Assign(op, a, b) => {
                self.expr(a)?;
                self.expr(b)?;
                if let Some(op) = op {
                    if arithmetic(*op, &a.ty, &b.ty) != Some(a.ty.clone()) {
                        return error(
                            line,
                            format!(
                                "cannot type {} {}= {}",
                                a.ty.name(),
                                op.symbol(),
                                b.ty.name()
                            ),
                        );
                    }
                }
                (a.ty.clone(), a.precision, None)
            }
            ExprKind::Ternary(c, a, b) => {
                self.expr(c)?;
                self.expr(a)?;
                self.expr(b)?;
                (a.ty.clone(), max_precision(a.precision, b.precision), None)
            }
            ExprKind::Comma(a, b) => {
                self.expr(a)?;
                self.expr(b)?;
                (b.ty.clone(), b.precision, None)
            }
            ExprKind::Field(base, name) => {
                self.expr(base)?;
                match &base.ty {
                    Type::Struct(s) => match s.fields.iter().find(|f| f.name == *name) {
                        Some(f) => (f.ty.clone(), f.precision, None),
                        None => return error(line, format!("{} has no field `{name}`", s.name)),
                    },
                    t => match swizzle(t, name) {
                        Some(t) => (t, base.precision, None),
                        None => return error(line, format!("`.{name}` of a {}", t.name())),
                    },
                }
            }
            ExprKind::Index(base, index) => {
                self.expr(base)?;
                self.expr(index)?;
                let t = match &base.ty {
                    Type::Array(t, _) => (**t).clone(),
                    Type::Mat(n) => Type::Vec(*n),
                    t @ (Type::Vec(_) | Type::IVec(_) | Type::BVec(_)) => {
                        t.scalar().expect("a vector has a scalar")
                    }
                    t => return error(line, format!("indexing a {}", t.name())),
                };
                (t, base.precision, None)
            }
            ExprKind::Call(name, args) => {
                for a in args.iter_mut() {
                    self.expr(a)?;
                }
                let name = name.clone();
                let (t, p) = self.call(&name, args, line)?;
                (t, p, None)
            }
        };
        e.ty = ty;
        e.precision = if e.ty.has_precision() {
            precision
        } else {
            None
        };
        e.symbol = symbol;
        Ok(())
    }

    fn call(&self, name: &str, args: &[Expr], line: u32) -> CResult<(Type, Option<Precision>)> {
        let types: Vec<Type> = args.iter().map(|a| a.ty.clone()).collect();
        let highest = args.iter().fold(None, |p, a| max_precision(p, a.precision));
        // A constructor: a built-in type or a struct.
        if let Some(b) = BasicType::parse(name) {
            if b == BasicType::Void || matches!(b, BasicType::Sampler2D | BasicType::SamplerCube) {
                return error(line, format!("`{name}` is not a constructor"));
            }
            return Ok((Type::from_basic(b), highest));
        }
        if let Some(s) = self.lookup_struct(name) {
            return Ok((Type::Struct(s), None));
        }
        if let Some(f) = find_function(&self.functions, name, &types) {
            return Ok((f.ret.clone(), f.ret_precision));
        }
        match builtin(name, &types) {
            Some(Builtin::Texture(t)) => Ok((t, args[0].precision)),
            Some(Builtin::Value(t)) => Ok((t, highest)),
            None => error(
                line,
                format!(
                    "no function `{name}({})`",
                    types.iter().map(Type::name).collect::<Vec<_>>().join(", ")
                ),
            ),
        }
    }
}

/// The type of `a op b` for `+ - * /` (and the integer-only operators), or `None` when the
/// operands do not go together.
pub fn arithmetic(op: BinaryOp, a: &Type, b: &Type) -> Option<Type> {
    let (sa, sb) = (a.scalar()?, b.scalar()?);
    if sa != sb || sa == Type::Bool {
        return None;
    }
    if op == BinaryOp::Mul {
        match (a, b) {
            (Type::Mat(n), Type::Mat(m)) if n == m => return Some(a.clone()),
            (Type::Vec(n), Type::Mat(m)) | (Type::Mat(m), Type::Vec(n)) if n == m => {
                return Some(Type::Vec(*n))
            }
            _ => {}
        }
    }
    if a == b {
        Some(a.clone())
    } else if a.is_scalar() {
        Some(b.clone())
    } else if b.is_scalar() {
        Some(a.clone())
    } else {
        None
    }
}

fn swizzle(t: &Type, name: &str) -> Option<Type> {
    let n = match t {
        Type::Vec(n) | Type::IVec(n) | Type::BVec(n) => *n,
        _ => return None,
    };
    if name.is_empty() || name.len() > 4 {
        return None;
    }
    let set = ["xyzw", "rgba", "stpq"]
        .into_iter()
        .find(|s| name.chars().all(|c| s.contains(c)))?;
    if name
        .chars()
        .any(|c| set.find(c).expect("in the set") >= n as usize)
    {
        return None;
    }
    Type::vector(&t.scalar()?, name.len() as u8)
}

enum Builtin {
    /// A texture lookup: a `vec4` of its sampler's precision.
    Texture(Type),
    /// Any other built-in: the highest precision of its arguments.
    Value(Type),
}

/// The result type of the built-in function `name` applied to `args` (GLSL ES 1.00 §8 and the
/// WebGL 1 extensions' functions), or `None` if there is no such built-in.
fn builtin(name: &str, args: &[Type]) -> Option<Builtin> {
    let first = args.first()?;
    let last = args.last()?;
    let gen = |t: &Type| matches!(t, Type::Float | Type::Vec(_));
    let value = |t: Type| Some(Builtin::Value(t));
    match name {
        "radians" | "degrees" | "sin" | "cos" | "tan" | "asin" | "acos" | "atan" | "pow"
        | "exp" | "log" | "exp2" | "log2" | "sqrt" | "inversesqrt" | "abs" | "sign" | "floor"
        | "ceil" | "fract" | "mod" | "min" | "max" | "clamp" | "mix" | "normalize"
        | "faceforward" | "reflect" | "refract" | "dFdx" | "dFdy" | "fwidth"
            if gen(first) =>
        {
            value(first.clone())
        }
        "step" | "smoothstep" if gen(last) => value(last.clone()),
        "length" | "distance" | "dot" if gen(first) => value(Type::Float),
        "cross" => value(Type::Vec(3)),
        "matrixCompMult" => value(first.clone()),
        "lessThan" | "lessThanEqual" | "greaterThan" | "greaterThanEqual" | "equal"
        | "notEqual" => match first {
            Type::Vec(n) | Type::IVec(n) | Type::BVec(n) => value(Type::BVec(*n)),
            _ => None,
        },
        "any" | "all" => value(Type::Bool),
        "not" => value(first.clone()),
        "texture2D"
        | "texture2DProj"
        | "texture2DLod"
        | "texture2DProjLod"
        | "texture2DLodEXT"
        | "texture2DProjLodEXT"
        | "texture2DGradEXT"
        | "texture2DProjGradEXT"
            if *first == Type::Sampler2D =>
        {
            Some(Builtin::Texture(Type::Vec(4)))
        }
        "textureCube" | "textureCubeLod" | "textureCubeLodEXT" | "textureCubeGradEXT"
            if *first == Type::SamplerCube =>
        {
            Some(Builtin::Texture(Type::Vec(4)))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::webgl1::essl::parse;

    fn checked(src: &str, stage: Stage) -> Shader {
        let mut s = parse(src).unwrap();
        check(&mut s, stage).unwrap();
        s
    }

    /// The first expression statement of `main`.
    fn main_expr(s: &Shader, n: usize) -> &Expr {
        let External::Function {
            body: Some(body), ..
        } = s.items.last().unwrap()
        else {
            panic!()
        };
        let exprs: Vec<&Expr> = body
            .iter()
            .filter_map(|s| match s {
                Stmt::Expr(e) => Some(e),
                _ => None,
            })
            .collect();
        exprs[n]
    }

    #[test]
    fn types_and_precisions_follow_the_operands() {
        let s = checked(
            "uniform mediump vec4 _uu; uniform lowp sampler2D _us; uniform highp mat3 _um;\n\
             varying highp vec3 _uv;\n\
             mediump float _uf(in mediump float _ux){ return _ux; }\n\
             void main(){\n\
               (_uu.xy * 2.0);\n\
               (_um * _uv);\n\
               texture2D(_us, _uu.xy);\n\
               (_uu.x < 1.0);\n\
               _uf(_uu.w);\n\
               vec3(1.0, 2.0, 3.0);\n\
               length((_uv + _uu.xyz));\n\
               gl_FragCoord;\n\
             }",
            Stage::Fragment,
        );
        let want = [
            (Type::Vec(2), Some(Precision::Mediump)),
            (Type::Vec(3), Some(Precision::Highp)),
            (Type::Vec(4), Some(Precision::Lowp)),
            (Type::Bool, None),
            (Type::Float, Some(Precision::Mediump)),
            (Type::Vec(3), None),
            (Type::Float, Some(Precision::Highp)),
            (Type::Vec(4), Some(Precision::Mediump)),
        ];
        for (i, (ty, p)) in want.into_iter().enumerate() {
            let e = main_expr(&s, i);
            assert_eq!((&e.ty, e.precision), (&ty, p), "expression {i}: {e:?}");
        }
        assert_eq!(main_expr(&s, 7).symbol, Some(SymbolKind::BuiltinInput));
    }

    #[test]
    fn defaults_fill_in_missing_precisions_and_unknowns_are_refused() {
        let s = checked(
            "precision mediump float; struct _uS { float _ua; int _ub; }; uniform _uS _uu;\n\
             void main(){ (_uu._ua + 1.0); }",
            Stage::Fragment,
        );
        assert_eq!(main_expr(&s, 0).precision, Some(Precision::Mediump));
        let mut s = parse("void main(){ float _ux = 1.0; }").unwrap();
        let e = check(&mut s, Stage::Fragment).unwrap_err();
        assert!(e.message.contains("no precision"), "{e}");
        let mut s = parse("void main(){ _uy = 1.0; }").unwrap();
        let e = check(&mut s, Stage::Vertex).unwrap_err();
        assert!(e.message.contains("unknown name `_uy`"), "{e}");
    }

    #[test]
    fn operators_swizzles_and_indexing() {
        use BinaryOp::{Add, Mul};
        assert_eq!(
            arithmetic(Mul, &Type::Vec(3), &Type::Mat(3)),
            Some(Type::Vec(3))
        );
        assert_eq!(
            arithmetic(Mul, &Type::Mat(2), &Type::Mat(2)),
            Some(Type::Mat(2))
        );
        assert_eq!(
            arithmetic(Add, &Type::Float, &Type::Vec(4)),
            Some(Type::Vec(4))
        );
        assert_eq!(arithmetic(Add, &Type::Int, &Type::Vec(4)), None);
        assert_eq!(arithmetic(Add, &Type::Vec(2), &Type::Vec(3)), None);
        assert_eq!(swizzle(&Type::Vec(4), "zyx"), Some(Type::Vec(3)));
        assert_eq!(swizzle(&Type::IVec(2), "y"), Some(Type::Int));
        assert_eq!(swizzle(&Type::Vec(2), "z"), None);
        assert_eq!(swizzle(&Type::Vec(4), "xg"), None);
    }
}
