//! The tier's float precision, enforced whatever the host driver does with precision
//! qualifiers.
//!
//! A tier says what each qualifier is (`getShaderPrecisionFormat`); from that each stage and
//! qualifier computes at fp32 or fp16 ([`FloatModel`]). Drivers do not agree on what they do
//! with a qualifier: Mesa's llvmpipe stores a `gl_FragColor` written inside an `if` at fp16 even
//! in a highp shader and evaluates mediump expressions of two or more operations at fp16, while
//! SwiftShader keeps everything at fp32. So the gate does not leave it to the driver: it rewrites
//! ANGLE's translation ([`transform`]) so that the driver computes everything at fp32 and the
//! only rounding is the one the tier asks for:
//!
//! - every precision qualifier becomes `highp`;
//! - fragment outputs (`gl_FragColor`, `gl_FragData[i]`, `gl_FragDepthEXT`) are written to
//!   globals, and a new `main` calls the shader's own (renamed `pl_main`, so early `return`s and
//!   `discard` keep their meaning) and then writes each output once, unconditionally, from its
//!   global; `gl_FragCoord` and `gl_PointCoord` are read into highp globals the same way, at
//!   the start;
//! - where a qualifier is fp16, every float value of that precision is made an IEEE binary16
//!   value: the result of each operation and built-in function (`pl_h(a * b)`), each read of a
//!   uniform, attribute, fragment varying, texture lookup or built-in input (those of float,
//!   vector and matrix types read once, rounded, into a global at the start), each store of a
//!   higher-precision value into a variable, parameter or return value of that precision, and
//!   each constant (rounded here, in the text). Compound assignments and `++`/`--` go through
//!   small helpers that store the rounded result. This is the idea of ANGLE's removed precision
//!   emulation (wrap each mediump/lowp expression in a rounding function), written anew.
//!
//! The rounding (`pl_h`, and [`round_fp16`] here) rounds to nearest, ties to even, keeps
//! subnormals (multiples of 2^-24 below 2^-14, as binary16 has them) and clamps magnitudes to
//! 65504, binary16's largest finite value, instead of overflowing to infinity; a NaN stays NaN
//! and −0 stays −0. It uses only operations that are exact whatever the driver's float rounding, in one of two
//! languages ([`DriverEssl`]), both stages of a program in the same one:
//!
//! - ESSL 3.00 (`#version 300 es`), where the context is OpenGL ES 3.0 or later, as the webgl1
//!   profile's is on Mesa: a few integer operations on the bits (`floatBitsToUint`; the low 13
//!   mantissa bits rounded to nearest even with the carry, the clamp an integer `min`), the
//!   subnormals `roundEven(|x| * 2^24) * 2^-24`. The printer writes the ESSL 1.00 translation in
//!   the 3.00 forms: `attribute`/`varying` as `in`/`out`, the texture lookups as
//!   `texture`/`textureProj`/`textureLod`/`textureProjLod`/`textureGrad`/`textureProjGrad`,
//!   `gl_FragColor` and `gl_FragData` as `out` variables at locations 0.., `gl_FragDepthEXT` as
//!   `gl_FragDepth`, no `#extension` lines, no `invariant` on fragment inputs (ESSL 3.00 has
//!   none), and identifiers ESSL 3.00 reserves renamed (`pl_w_` + the name). What the shader
//!   computes is the same: the precisions, and so the places rounded, are ESSL 1.00's, as the
//!   type checker read them.
//! - ESSL 1.00, as ANGLE wrote it, for a context without ESSL 3.00 (an ES 2.0 one): a binade
//!   search in fp32 (comparisons, multiplications by powers of two, floor; about 35 operations a
//!   component). It leaves a NaN and the sign of a zero to the driver (`min` of a NaN,
//!   `sign(-0.0)`: +0 on Mesa, where binary16 keeps −0). It is also the reference the ESSL 3.00
//!   rounding is tested against, bit for bit but for that sign, on every pass of `hall`
//!   (`tests/integration/webgl1/precision.rs`).
//!
//! Integers are not emulated: a tier's int formats are reported, and every int runs at the
//! driver's 32 bits. The page's own source, not this text, is what a trace records
//! ([`super::trace`]): a browser replaying it gets WebGL 1 shaders.
//!
//! A shader the transform cannot handle is an error naming the line of ANGLE's translation,
//! never sent to the driver untransformed.

use super::angle::Stage;
use super::essl::ast::*;
use super::essl::types::{self, Checked, Type};
use super::essl::{self, EsslError};
use crate::profile::{FloatModel, Precision, Tier};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

/// Which precision the webgl1 profile computes at (a command-line choice: `tier`, `fp32`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PrecisionSwitch {
    /// The tier's formats: fp16 where a qualifier's precision is 10 bits or fewer (the default).
    #[default]
    Tier,
    /// fp32 for every qualifier in both stages, whatever the tier says (to compare the API path
    /// alone, without the fp16 rounding).
    Fp32,
}

/// The language the driver gets the transformed translation in (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriverEssl {
    /// ESSL 1.00, as ANGLE wrote it: any ES context takes it; fp16 by a binade search.
    V100,
    /// ESSL 3.00, for an ES 3.0+ context: fp16 by integer operations on the bits.
    V300,
}

impl DriverEssl {
    /// The language a context takes: ESSL 3.00 from OpenGL ES 3.0 on.
    pub fn for_context(embedded: bool, major: u32) -> DriverEssl {
        if embedded && major >= 3 {
            DriverEssl::V300
        } else {
            DriverEssl::V100
        }
    }

    /// The language of the context whose glGetString(GL_VERSION) is `version` (`OpenGL ES 3.2
    /// Mesa ...`; desktop GL's strings start with the number and get ESSL 1.00's rounding).
    pub fn for_version_string(version: &str) -> DriverEssl {
        let major = version
            .strip_prefix("OpenGL ES ")
            .and_then(|rest| rest.split('.').next())
            .and_then(|m| m.trim().parse::<u32>().ok());
        match major {
            Some(major) => DriverEssl::for_context(true, major),
            None => DriverEssl::V100,
        }
    }
}

/// How one stage computes the floats of each qualifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageModel {
    pub highp: FloatModel,
    pub mediump: FloatModel,
    pub lowp: FloatModel,
}

impl StageModel {
    pub const FP32: StageModel = StageModel {
        highp: FloatModel::Fp32,
        mediump: FloatModel::Fp32,
        lowp: FloatModel::Fp32,
    };

    /// The model of `stage` under `tier`. A highp the stage lacks (fragment highp on a tier
    /// without it) cannot be declared there, but if ANGLE's output ever held one it would run
    /// as mediump.
    pub fn of(tier: &Tier, stage: Stage, switch: PrecisionSwitch) -> StageModel {
        if switch == PrecisionSwitch::Fp32 {
            return StageModel::FP32;
        }
        let fragment = stage == Stage::Fragment;
        let of = |p| tier.precision.float_model(fragment, p);
        // A tier's check guarantees mediump and lowp exist in both stages.
        let model = |p| of(p).unwrap_or(FloatModel::Fp32);
        let mediump = model(Precision::Mediump);
        StageModel {
            highp: of(Precision::Highp).unwrap_or(mediump),
            mediump,
            lowp: model(Precision::Lowp),
        }
    }

    pub fn of_precision(&self, p: Precision) -> FloatModel {
        match p {
            Precision::Highp => self.highp,
            Precision::Mediump => self.mediump,
            Precision::Lowp => self.lowp,
        }
    }
}

/// `v` as IEEE binary16 by the model's rules: round to nearest, ties to even; subnormals kept;
/// magnitudes clamped to 65504. The same function as the shaders' `pl_h`.
pub fn round_fp16(v: f32) -> f32 {
    if v.is_nan() {
        return v;
    }
    let a = f64::from(v.abs()).min(65504.0);
    if a == 0.0 {
        return 0.0f32.copysign(v);
    }
    // The quantum of a's binade; binades below 2^-14 share the subnormal quantum 2^-24.
    let exponent = a.log2().floor() as i32;
    let exponent = if 2f64.powi(exponent) > a {
        exponent - 1
    } else if 2f64.powi(exponent + 1) <= a {
        exponent + 1
    } else {
        exponent
    };
    let quantum = 2f64.powi(exponent.max(-14) - 10);
    let rounded = (a / quantum).round_ties_even() * quantum;
    (rounded as f32).copysign(v)
}

/// Rewrite ANGLE's ESSL translation of a `stage` shader so that the driver computes it by
/// `model` and nothing else, printed as ESSL 1.00 ([`transform_to`] with [`DriverEssl::V100`]).
pub fn transform(code: &str, stage: Stage, model: &StageModel) -> Result<String, EsslError> {
    transform_to(code, stage, model, DriverEssl::V100)
}

/// Rewrite ANGLE's ESSL translation of a `stage` shader so that the driver computes it by
/// `model` and nothing else, printed in `language` (see the module documentation).
pub fn transform_to(
    code: &str,
    stage: Stage,
    model: &StageModel,
    language: DriverEssl,
) -> Result<String, EsslError> {
    let mut shader = essl::parse(code)?;
    let checked = types::check(&mut shader, stage)?;
    let outputs = Redirect::of(&shader, stage)?;
    let mut p = Printer {
        stage,
        language,
        model: *model,
        checked: &checked,
        redirect: outputs,
        inputs: BTreeMap::new(),
        rounds: BTreeSet::new(),
        helpers: BTreeMap::new(),
        ret: None,
        functions_seen: 0,
        body: String::new(),
        indent: 0,
    };
    p.collect_inputs(&shader);
    for item in &shader.items {
        p.external(item)?;
    }
    Ok(p.finish(&shader.directives))
}

/// The fragment stage's built-in outputs the shader writes, which it writes through highp globals
/// (`pl_FragColor`, ...).
#[derive(Debug, Default)]
struct Redirect {
    frag_color: bool,
    /// Elements of `gl_FragData` written: 1 + the highest constant index.
    frag_data: u32,
    /// `gl_FragData` indexed by a loop index (a constant-index-expression of GLSL ES 1.00
    /// Appendix A): every element, `gl_MaxDrawBuffers` of them, goes through the global.
    frag_data_indexed: bool,
    frag_depth: bool,
}

impl Redirect {
    fn of(shader: &Shader, stage: Stage) -> Result<Redirect, EsslError> {
        let mut r = Redirect::default();
        if stage == Stage::Vertex {
            return Ok(r);
        }
        let mut bad = None;
        shader.walk(&mut |e: &Expr| {
            match &e.kind {
                ExprKind::Ident(n) => match n.as_str() {
                    "gl_FragColor" => r.frag_color = true,
                    "gl_FragDepthEXT" => r.frag_depth = true,
                    _ => {}
                },
                ExprKind::Index(base, index) if is_ident(base, "gl_FragData") => match index.kind {
                    ExprKind::Int(k) if (0..64).contains(&k) => {
                        r.frag_data = r.frag_data.max(k as u32 + 1)
                    }
                    _ => r.frag_data_indexed = true,
                },
                _ => {}
            }
            // gl_FragData anywhere but as the array of an index is the whole array, which cannot
            // be redirected element by element.
            let whole = match &e.kind {
                ExprKind::Index(_, i) => is_ident(i, "gl_FragData"),
                _ => e.children().iter().any(|c| is_ident(c, "gl_FragData")),
            };
            if whole {
                bad = Some((e.line, "gl_FragData used as a whole array"));
            }
        });
        match bad {
            Some((line, why)) => essl::error(line, why),
            None => Ok(r),
        }
    }

    fn frag_data(&self) -> bool {
        self.frag_data > 0 || self.frag_data_indexed
    }

    fn any(&self) -> bool {
        self.frag_color || self.frag_data() || self.frag_depth
    }
}

fn is_ident(e: &Expr, name: &str) -> bool {
    matches!(&e.kind, ExprKind::Ident(n) if n == name)
}

struct Printer<'a> {
    stage: Stage,
    language: DriverEssl,
    model: StageModel,
    checked: &'a Checked,
    redirect: Redirect,
    /// Inputs read through a highp global set once at the start of `main` (rounded to fp16
    /// there where their precision is): name -> (global, type, rounded).
    inputs: BTreeMap<String, (String, Type, bool)>,
    /// Types `pl_h` is needed for, by name (`float`, `vec3`, `mat2`, ...).
    rounds: BTreeSet<String>,
    /// Other helpers: signature -> definition.
    helpers: BTreeMap<String, String>,
    /// The current function's return type and precision.
    ret: Option<(Type, Option<Precision>)>,
    /// Function items printed so far (their index into `checked.items`).
    functions_seen: usize,
    body: String,
    indent: usize,
}

type PResult<T> = Result<T, EsslError>;

/// ESSL 3.00's name for an ESSL 1.00 texture lookup (WebGL 1's and its extensions'), or None
/// for any other function.
fn texture_300(name: &str) -> Option<&'static str> {
    Some(match name {
        "texture2D" | "textureCube" => "texture",
        "texture2DProj" => "textureProj",
        "texture2DLod" | "texture2DLodEXT" | "textureCubeLod" | "textureCubeLodEXT" => "textureLod",
        "texture2DProjLod" | "texture2DProjLodEXT" => "textureProjLod",
        "texture2DGradEXT" | "textureCubeGradEXT" => "textureGrad",
        "texture2DProjGradEXT" => "textureProjGrad",
        _ => return None,
    })
}

/// The words ESSL 3.00 reserves that ESSL 1.00 lets a shader use as names (§3.7 of both:
/// the new keywords and reserved words), and the ESSL 3.00 built-in functions the printer
/// calls, which a name of the shader's would hide.
const RESERVED_300: &[&str] = &[
    "layout",
    "centroid",
    "smooth",
    "case",
    "uint",
    "uvec2",
    "uvec3",
    "uvec4",
    "mat2x2",
    "mat2x3",
    "mat2x4",
    "mat3x2",
    "mat3x3",
    "mat3x4",
    "mat4x2",
    "mat4x3",
    "mat4x4",
    "sampler3DShadow",
    "samplerCubeShadow",
    "sampler2DArray",
    "sampler2DArrayShadow",
    "isampler2D",
    "isampler3D",
    "isamplerCube",
    "isampler2DArray",
    "usampler2D",
    "usampler3D",
    "usamplerCube",
    "usampler2DArray",
    "coherent",
    "restrict",
    "readonly",
    "writeonly",
    "resource",
    "atomic_uint",
    "noperspective",
    "patch",
    "sample",
    "subroutine",
    "common",
    "partition",
    "active",
    "filter",
    "image1D",
    "image2D",
    "image3D",
    "imageCube",
    "iimage1D",
    "iimage2D",
    "iimage3D",
    "iimageCube",
    "uimage1D",
    "uimage2D",
    "uimage3D",
    "uimageCube",
    "image1DArray",
    "image2DArray",
    "iimage1DArray",
    "iimage2DArray",
    "uimage1DArray",
    "uimage2DArray",
    "image1DShadow",
    "image2DShadow",
    "image1DArrayShadow",
    "image2DArrayShadow",
    "imageBuffer",
    "iimageBuffer",
    "uimageBuffer",
    "sampler1DArray",
    "sampler1DArrayShadow",
    "isampler1D",
    "isampler1DArray",
    "usampler1D",
    "usampler1DArray",
    "isampler2DRect",
    "usampler2DRect",
    "samplerBuffer",
    "isamplerBuffer",
    "usamplerBuffer",
    "sampler2DMS",
    "isampler2DMS",
    "usampler2DMS",
    "sampler2DMSArray",
    "isampler2DMSArray",
    "usampler2DMSArray",
    "texture",
    "textureProj",
    "textureLod",
    "textureProjLod",
    "textureGrad",
    "textureProjGrad",
    "floatBitsToUint",
    "uintBitsToFloat",
    "roundEven",
];

/// A float constant as ESSL text that reads back as exactly `v`.
fn float_text(v: f32) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

impl Printer<'_> {
    /// Whether a value of type `ty` and precision `p` is an fp16 value here.
    fn fp16(&self, ty: &Type, p: Option<Precision>) -> bool {
        ty.is_float() && p.is_some_and(|p| self.model.of_precision(p) == FloatModel::Fp16)
    }

    /// Whether `e`, printed with the consumer's precision `want`, is an fp16 value (every fp16
    /// expression prints as one: that is what the printer guarantees).
    fn is_fp16_value(&self, e: &Expr, want: Option<Precision>) -> bool {
        self.fp16(&e.ty, e.precision.or(want))
    }

    fn line(&mut self, text: &str) {
        for _ in 0..self.indent {
            self.body.push_str("  ");
        }
        self.body.push_str(text);
        self.body.push('\n');
    }

    /// `pl_h(text)`, recording that `pl_h` is needed for `ty`.
    fn round(&mut self, ty: &Type, text: String) -> String {
        self.need_round(ty);
        format!("pl_h({text})")
    }

    fn need_round(&mut self, ty: &Type) {
        if let Type::Mat(n) = ty {
            self.rounds.insert(format!("vec{n}"));
        }
        self.rounds.insert(ty.name());
    }

    /// A helper that stores `x OP y` rounded into `x` (an `inout` argument) and returns it.
    fn compound_helper(&mut self, op: BinaryOp, x: &Type, y: &Type) -> String {
        let name = match op {
            BinaryOp::Add => "pl_add",
            BinaryOp::Sub => "pl_sub",
            BinaryOp::Mul => "pl_mul",
            _ => "pl_div",
        };
        self.need_round(x);
        let (xt, yt) = (x.name(), y.name());
        self.helpers
            .entry(format!("{name}({xt}, {yt})"))
            .or_insert_with(|| {
                format!(
                    "highp {xt} {name}(inout highp {xt} x, in highp {yt} y){{\n  x = pl_h((x {} y));\n  return x;\n}}\n",
                    op.symbol()
                )
            });
        name.to_string()
    }

    /// A helper for `++`/`--` that stores the rounded result.
    fn step_helper(&mut self, op: UnaryOp, ty: &Type) -> String {
        let (name, sign, post) = match op {
            UnaryOp::PreInc => ("pl_preinc", "+", false),
            UnaryOp::PreDec => ("pl_predec", "-", false),
            UnaryOp::PostInc => ("pl_postinc", "+", true),
            _ => ("pl_postdec", "-", true),
        };
        self.need_round(ty);
        let t = ty.name();
        self.helpers
            .entry(format!("{name}({t})"))
            .or_insert_with(|| {
                let (keep, give) = if post {
                    (format!("  highp {t} old = x;\n"), "old")
                } else {
                    (String::new(), "x")
                };
                format!(
                    "highp {t} {name}(inout highp {t} x){{\n{keep}  x = pl_h((x {sign} 1.0));\n  return {give};\n}}\n"
                )
            });
        name.to_string()
    }

    /// The definition of `pl_h` for a type, in the printer's language.
    fn round_definition(&self, ty: &str) -> String {
        if let Some(n) = ty.strip_prefix("mat") {
            let n: usize = n.parse().expect("mat2..mat4");
            let cols: Vec<String> = (0..n).map(|i| format!("pl_h(m[{i}])")).collect();
            return format!(
                "highp {ty} pl_h(in highp {ty} m){{\n  return {ty}({});\n}}\n",
                cols.join(", ")
            );
        }
        match self.language {
            DriverEssl::V100 => Printer::round_definition_v100(ty),
            DriverEssl::V300 => Printer::round_definition_v300(ty),
        }
    }

    /// `pl_h` on the bits of `x` (ESSL 3.00). a = |x|'s bits: from 2^-14 (0x38800000) on, the
    /// low 13 mantissa bits are rounded off to nearest even (adding 0xFFF and the bit above them
    /// carries into the exponent where it must), and the result clamped at 65504 (0x477FE000);
    /// below, the subnormal steps of 2^-24 by `roundEven`, exact in fp32; the sign put back; a NaN
    /// (a above infinity's 0x7F800000) returned as it is.
    fn round_definition_v300(ty: &str) -> String {
        let (u, below, nan) = match ty.strip_prefix("vec") {
            Some(n) => (
                format!("uvec{n}"),
                format!("lessThan(a, uvec{n}(0x38800000u))"),
                format!("greaterThan(a, uvec{n}(0x7F800000u))"),
            ),
            None => (
                "uint".to_string(),
                "(a < 0x38800000u)".to_string(),
                "(a > 0x7F800000u)".to_string(),
            ),
        };
        format!(
            "highp {ty} pl_h(in highp {ty} x){{\n\
             \x20 highp {u} b = floatBitsToUint(x);\n\
             \x20 highp {u} a = (b & 0x7FFFFFFFu);\n\
             \x20 highp {ty} n = uintBitsToFloat(min(((a + (0xFFFu + ((a >> 13u) & 1u))) & 0xFFFFE000u), {u}(0x477FE000u)));\n\
             \x20 highp {ty} s = (roundEven((uintBitsToFloat(a) * 16777216.0)) * 5.9604644775390625e-08);\n\
             \x20 highp {ty} r = uintBitsToFloat((floatBitsToUint(mix(n, s, {below})) | (b & 0x80000000u)));\n\
             \x20 return mix(r, x, {nan});\n\
             }}\n"
        )
    }

    /// `pl_h` by exact fp32 operations (ESSL 1.00).
    fn round_definition_v100(ty: &str) -> String {
        // The binade search keeps s = |x| * 2^14 / 2^k and q = 2^(k - 24), qi = 1 / q, for the
        // largest k in 0..=31 with 2^k <= |x| * 2^14: q is then the binary16 quantum of |x|
        // (2^-24 below 2^-14, the subnormals). Every operation here is exact in fp32.
        let mut s = String::new();
        let _ = write!(
            s,
            "highp {ty} pl_h(in highp {ty} x){{\n\
             \x20 highp {ty} a = min(abs(x), 65504.0);\n\
             \x20 highp {ty} s = (a * 16384.0);\n\
             \x20 highp {ty} q = {ty}(5.9604644775390625e-08);\n\
             \x20 highp {ty} qi = {ty}(16777216.0);\n\
             \x20 highp {ty} b;\n"
        );
        for (k, shrink) in [
            (65536.0, "0.9999847412109375"),
            (256.0, "0.99609375"),
            (16.0, "0.9375"),
            (4.0, "0.75"),
            (2.0, "0.5"),
        ] {
            let grow = float_text(k - 1.0);
            let _ = write!(
                s,
                "  b = step({}, s);\n  s *= (1.0 - (b * {shrink}));\n  q *= (1.0 + (b * {grow}));\n  qi *= (1.0 - (b * {shrink}));\n",
                float_text(k)
            );
        }
        let _ = write!(
            s,
            "  highp {ty} r = (a * qi);\n\
             \x20 highp {ty} n = floor(r);\n\
             \x20 highp {ty} f = (r - n);\n\
             \x20 highp {ty} odd = (n - (2.0 * floor((n * 0.5))));\n\
             \x20 highp {ty} up = ((1.0 - step(f, {ty}(0.5))) + ((step(0.5, f) * step(f, {ty}(0.5))) * odd));\n\
             \x20 return ((sign(x) * (n + up)) * q);\n\
             }}\n"
        );
        s
    }

    fn finish(self, directives: &[String]) -> String {
        let mut out = String::new();
        let v300 = self.language == DriverEssl::V300;
        if v300 {
            out.push_str("#version 300 es\n");
        }
        for d in directives {
            // ESSL 3.00 has ANGLE's WebGL 1 extensions built in.
            let dropped = ["#version", "#extension"]
                .iter()
                .any(|w| d.trim_start().starts_with(w));
            if v300 && dropped {
                continue;
            }
            out.push_str(d);
            out.push('\n');
        }
        // Vectors before the matrices whose columns they round.
        let mut order: Vec<&String> = self
            .rounds
            .iter()
            .filter(|t| !t.starts_with("mat"))
            .collect();
        order.extend(self.rounds.iter().filter(|t| t.starts_with("mat")));
        for t in order {
            out.push_str(&self.round_definition(t));
        }
        for def in self.helpers.values() {
            out.push_str(def);
        }
        let r = &self.redirect;
        if r.frag_color {
            out.push_str("highp vec4 pl_FragColor;\n");
        }
        if r.frag_data_indexed {
            out.push_str("highp vec4 pl_FragData[gl_MaxDrawBuffers];\n");
        } else if r.frag_data > 0 {
            out.push_str(&format!("highp vec4 pl_FragData[{}];\n", r.frag_data));
        }
        if r.frag_depth {
            out.push_str("highp float pl_FragDepth;\n");
        }
        // ESSL 3.00's own outputs, written once from the globals as gl_FragColor and
        // gl_FragData are in ESSL 1.00.
        if v300 && r.frag_color {
            out.push_str("layout(location = 0) out highp vec4 pl_out_FragColor;\n");
        }
        if v300 && r.frag_data_indexed {
            out.push_str(
                "layout(location = 0) out highp vec4 pl_out_FragData[gl_MaxDrawBuffers];\n",
            );
        } else if v300 && r.frag_data > 0 {
            out.push_str(&format!(
                "layout(location = 0) out highp vec4 pl_out_FragData[{}];\n",
                r.frag_data
            ));
        }
        for (global, ty, _) in self.inputs.values() {
            out.push_str(&format!("highp {} {global};\n", ty.name()));
        }
        out.push_str(&self.body);
        if self.new_main() {
            out.push_str("void main(){\n");
            for (name, (global, _, rounded)) in &self.inputs {
                let name = self.ident(name);
                let value = if *rounded {
                    format!("pl_h({name})")
                } else {
                    name
                };
                out.push_str(&format!("  {global} = {value};\n"));
            }
            if r.frag_depth {
                out.push_str("  pl_FragDepth = gl_FragCoord.z;\n");
            }
            out.push_str("  pl_main();\n");
            let (color, data, depth) = if v300 {
                ("pl_out_FragColor", "pl_out_FragData", "gl_FragDepth")
            } else {
                ("gl_FragColor", "gl_FragData", "gl_FragDepthEXT")
            };
            if r.frag_color {
                out.push_str(&format!("  {color} = pl_FragColor;\n"));
            }
            if r.frag_data_indexed {
                out.push_str(&format!(
                    "  for (int i = 0; i < gl_MaxDrawBuffers; i++) {{ {data}[i] = pl_FragData[i]; }}\n",
                ));
            } else {
                for i in 0..r.frag_data {
                    out.push_str(&format!("  {data}[{i}] = pl_FragData[{i}];\n"));
                }
            }
            if r.frag_depth {
                out.push_str(&format!("  {depth} = pl_FragDepth;\n"));
            }
            out.push_str("}\n");
        }
        out
    }

    // ---- declarations ------------------------------------------------------------------

    /// A type as the driver gets it: every precision `highp`.
    fn full_type(&mut self, t: &FullType) -> String {
        let mut s = String::new();
        if t.invariant && !self.fragment_v300() {
            s.push_str("invariant ");
        }
        if let Some(st) = t.storage {
            s.push_str(self.storage(st));
            s.push(' ');
        }
        if t.precision.is_some() {
            s.push_str("highp ");
        }
        s.push_str(&self.specifier(&t.spec));
        s
    }

    /// A storage qualifier in the printer's language.
    fn storage(&self, st: Storage) -> &'static str {
        match (self.language, st) {
            (DriverEssl::V300, Storage::Attribute) => "in",
            (DriverEssl::V300, Storage::Varying) if self.stage == Stage::Vertex => "out",
            (DriverEssl::V300, Storage::Varying) => "in",
            _ => st.name(),
        }
    }

    /// Whether this is a fragment shader printed as ESSL 3.00, whose inputs cannot be
    /// `invariant` (only outputs can; the vertex stage's still are).
    fn fragment_v300(&self) -> bool {
        self.language == DriverEssl::V300 && self.stage == Stage::Fragment
    }

    /// A name of the shader's as the driver gets it: one that ESSL 3.00 reserves (a keyword, or
    /// a built-in function the printer calls) renamed there.
    fn ident(&self, n: &str) -> String {
        if self.language == DriverEssl::V300 && RESERVED_300.contains(&n) {
            format!("pl_w_{n}")
        } else {
            n.to_string()
        }
    }

    fn specifier(&mut self, spec: &TypeSpecifier) -> String {
        match spec {
            TypeSpecifier::Basic(b) => b.name(),
            TypeSpecifier::Named(n) => self.ident(n),
            TypeSpecifier::Struct(s) => {
                let mut text = String::from("struct ");
                if let Some(n) = &s.name {
                    text.push_str(&self.ident(n));
                    text.push(' ');
                }
                text.push_str("{ ");
                for m in &s.members {
                    if m.precision.is_some() {
                        text.push_str("highp ");
                    }
                    text.push_str(&self.specifier(&m.spec));
                    text.push(' ');
                    let names: Vec<String> = m
                        .names
                        .iter()
                        .map(|(n, size)| match size {
                            Some(e) => format!("{}[{}]", self.ident(n), self.constant(e)),
                            None => self.ident(n),
                        })
                        .collect();
                    text.push_str(&names.join(", "));
                    text.push_str("; ");
                }
                text.push('}');
                text
            }
        }
    }

    /// An integer constant expression (array sizes): printed as it is.
    fn constant(&mut self, e: &Expr) -> String {
        self.expr(e, None).unwrap_or_default()
    }

    fn external(&mut self, item: &External) -> PResult<()> {
        match item {
            External::Precision(p) => {
                self.line(&format!("precision highp {};", p.ty.name()));
                Ok(())
            }
            External::Declaration(d) => self.declaration(d, true),
            External::Function { header, body, .. } => {
                let index = self.functions_seen;
                self.functions_seen += 1;
                let name = if header.name == "main" && self.new_main() {
                    "pl_main".to_string()
                } else {
                    self.ident(&header.name)
                };
                let params: Vec<String> = header
                    .params
                    .iter()
                    .map(|p| {
                        let mut s = String::new();
                        if p.is_const {
                            s.push_str("const ");
                        }
                        s.push_str(match p.dir {
                            ParamDir::In => "in ",
                            ParamDir::Out => "out ",
                            ParamDir::InOut => "inout ",
                        });
                        if p.precision.is_some() {
                            s.push_str("highp ");
                        }
                        s.push_str(&self.specifier(&p.spec));
                        if let Some(n) = &p.name {
                            s.push(' ');
                            s.push_str(&self.ident(n));
                        }
                        if let Some(a) = &p.array {
                            let size = self.constant(a);
                            s.push_str(&format!("[{size}]"));
                        }
                        s
                    })
                    .collect();
                let head = format!(
                    "{} {name}({})",
                    self.full_type(&header.ret),
                    params.join(", ")
                );
                match body {
                    None => {
                        self.line(&format!("{head};"));
                        Ok(())
                    }
                    Some(body) => {
                        self.line(&format!("{head}{{"));
                        let sig = &self.checked.items[index];
                        self.ret = Some((sig.ret.clone(), sig.ret_precision));
                        self.indent += 1;
                        for s in body {
                            self.stmt(s)?;
                        }
                        self.indent -= 1;
                        self.ret = None;
                        self.line("}");
                        Ok(())
                    }
                }
            }
        }
    }

    fn declaration(&mut self, d: &Declaration, global: bool) -> PResult<()> {
        match d {
            // A fragment stage's are of its inputs, which ESSL 3.00 cannot declare invariant.
            Declaration::Invariant(_) if self.fragment_v300() => Ok(()),
            Declaration::Invariant(names) => {
                let names: Vec<String> = names.iter().map(|n| self.ident(n)).collect();
                self.line(&format!("invariant {};", names.join(", ")));
                Ok(())
            }
            Declaration::Variables { ty, vars } => {
                let text = self.declaration_text(ty, vars, global)?;
                self.line(&format!("{text};"));
                Ok(())
            }
        }
    }

    fn declaration_text(
        &mut self,
        ty: &FullType,
        vars: &[Declarator],
        global: bool,
    ) -> PResult<String> {
        let mut text = self.full_type(ty);
        let is_const = ty.storage == Some(Storage::Const);
        let mut parts = Vec::new();
        for v in vars {
            let mut s = self.ident(&v.name);
            if let Some(a) = &v.array {
                let size = self.constant(a);
                s.push_str(&format!("[{size}]"));
            }
            if let Some(init) = &v.init {
                let value = self.stored(init, &init.ty, ty.precision)?;
                if (is_const || global) && value.contains("pl_") {
                    return essl::error(
                        v.line,
                        format!(
                            "the initializer of `{}` would need rounding at run time, which a \
                             constant expression cannot hold",
                            v.name
                        ),
                    );
                }
                s.push_str(" = ");
                s.push_str(&value);
            }
            parts.push(s);
        }
        if !parts.is_empty() {
            text.push(' ');
            text.push_str(&parts.join(", "));
        }
        Ok(text)
    }

    /// `e` as stored into a place of type `ty` and precision `p`: rounded to fp16 there if it is
    /// not an fp16 value already. A whole struct or array read from outside the shader cannot be
    /// rounded member by member, so it is refused where it holds fp16 floats.
    fn stored(&mut self, e: &Expr, ty: &Type, p: Option<Precision>) -> PResult<String> {
        let text = self.expr(e, p)?;
        if self.fp16(ty, p) && !self.is_fp16_value(e, p) {
            return Ok(self.round(ty, text));
        }
        if matches!(ty, Type::Struct(_) | Type::Array(..))
            && self.root_is_input(e)
            && self.holds_fp16(ty, p)
        {
            return essl::error(
                e.line,
                "a whole struct or array of fp16 floats copied from a uniform or varying",
            );
        }
        Ok(text)
    }

    fn holds_fp16(&self, ty: &Type, p: Option<Precision>) -> bool {
        match ty {
            Type::Array(t, _) => self.holds_fp16(t, p),
            Type::Struct(s) => s.fields.iter().any(|f| self.holds_fp16(&f.ty, f.precision)),
            t => self.fp16(t, p),
        }
    }

    // ---- statements --------------------------------------------------------------------

    fn stmt(&mut self, s: &Stmt) -> PResult<()> {
        match s {
            Stmt::Declaration(d) => self.declaration(d, false),
            Stmt::Precision(p) => {
                self.line(&format!("precision highp {};", p.ty.name()));
                Ok(())
            }
            Stmt::Expr(e) => {
                let text = self.expr(e, None)?;
                self.line(&format!("{text};"));
                Ok(())
            }
            Stmt::Block(b) => {
                self.line("{");
                self.indent += 1;
                for s in b {
                    self.stmt(s)?;
                }
                self.indent -= 1;
                self.line("}");
                Ok(())
            }
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                let c = self.expr(cond, None)?;
                self.line(&format!("if ({c})"));
                self.nested(then)?;
                if let Some(o) = otherwise {
                    self.line("else");
                    self.nested(o)?;
                }
                Ok(())
            }
            Stmt::For {
                init,
                cond,
                step,
                body,
            } => {
                let init = match &**init {
                    Stmt::Declaration(Declaration::Variables { ty, vars }) => {
                        self.declaration_text(ty, vars, false)?
                    }
                    Stmt::Expr(e) => self.expr(e, None)?,
                    Stmt::Empty => String::new(),
                    _ => {
                        return essl::error(
                            0,
                            "a `for` initializer that is not a declaration or an expression",
                        )
                    }
                };
                let cond = match cond {
                    Some(c) => self.expr(c, None)?,
                    None => String::new(),
                };
                let step = match step {
                    Some(s) => self.expr(s, None)?,
                    None => String::new(),
                };
                self.line(&format!("for ({init}; {cond}; {step})"));
                self.nested(body)
            }
            Stmt::While { cond, body } => {
                let c = self.expr(cond, None)?;
                self.line(&format!("while ({c})"));
                self.nested(body)
            }
            Stmt::DoWhile { body, cond } => {
                self.line("do");
                self.nested(body)?;
                let c = self.expr(cond, None)?;
                self.line(&format!("while ({c});"));
                Ok(())
            }
            Stmt::Return(value, _) => match value {
                None => {
                    self.line("return;");
                    Ok(())
                }
                Some(v) => {
                    let (ty, p) = self.ret.clone().unwrap_or((Type::Void, None));
                    let text = self.stored(v, &ty, p)?;
                    self.line(&format!("return {text};"));
                    Ok(())
                }
            },
            Stmt::Break => {
                self.line("break;");
                Ok(())
            }
            Stmt::Continue => {
                self.line("continue;");
                Ok(())
            }
            Stmt::Discard => {
                self.line("discard;");
                Ok(())
            }
            Stmt::Empty => {
                self.line(";");
                Ok(())
            }
        }
    }

    /// The body of an `if`, `else` or loop: a block as it is, a single statement in braces.
    fn nested(&mut self, s: &Stmt) -> PResult<()> {
        if let Stmt::Block(_) = s {
            return self.stmt(s);
        }
        self.line("{");
        self.indent += 1;
        self.stmt(s)?;
        self.indent -= 1;
        self.line("}");
        Ok(())
    }

    // ---- expressions -------------------------------------------------------------------

    /// The name the driver gets: the fragment outputs and inputs through their globals.
    fn name(&self, n: &str) -> String {
        let r = &self.redirect;
        match n {
            "gl_FragColor" if r.frag_color => "pl_FragColor".into(),
            "gl_FragData" if r.frag_data() => "pl_FragData".into(),
            "gl_FragDepthEXT" if r.frag_depth => "pl_FragDepth".into(),
            _ => match self.inputs.get(n) {
                Some((global, _, _)) => global.clone(),
                None => self.ident(n),
            },
        }
    }

    /// Whether the shader gets a new `main` (its own renamed `pl_main`): to write outputs at the
    /// end or read inputs at the start.
    fn new_main(&self) -> bool {
        self.redirect.any() || !self.inputs.is_empty()
    }

    /// The inputs read through globals: `gl_FragCoord` and `gl_PointCoord` always (so that no
    /// operation on them is left at the driver's mediump), and, where their precision is fp16,
    /// every uniform, attribute and fragment varying of a float, vector or matrix type, rounded
    /// once rather than at each read.
    fn collect_inputs(&mut self, shader: &Shader) {
        let mut found = Vec::new();
        shader.walk(&mut |e: &Expr| {
            if let (ExprKind::Ident(n), Some(kind)) = (&e.kind, e.symbol) {
                if kind.is_input(self.stage) && e.ty.is_float() {
                    found.push((n.clone(), e.ty.clone(), e.precision));
                }
            }
        });
        for (name, ty, p) in found {
            let rounded = self.fp16(&ty, p);
            let global = match name.as_str() {
                "gl_FragCoord" => "pl_FragCoord".to_string(),
                "gl_PointCoord" => "pl_PointCoord".to_string(),
                _ if rounded => format!("pl_in{name}"),
                _ => continue,
            };
            if rounded {
                self.need_round(&ty);
            }
            self.inputs.insert(name, (global, ty, rounded));
        }
    }

    /// Whether the variable at the root of a chain of fields and indices comes from outside the
    /// shader (a uniform, attribute, fragment varying or built-in input).
    fn root_is_input(&self, e: &Expr) -> bool {
        match &e.kind {
            ExprKind::Ident(_) => e.symbol.is_some_and(|k| k.is_input(self.stage)),
            ExprKind::Field(b, _) | ExprKind::Index(b, _) => self.root_is_input(b),
            _ => false,
        }
    }

    /// A place (an l-value, or the struct or array a field or element is read from): printed
    /// without rounding, its indices as values.
    fn place(&mut self, e: &Expr) -> PResult<String> {
        match &e.kind {
            ExprKind::Ident(n) => Ok(self.name(n)),
            ExprKind::Field(b, f) => Ok(format!("{}.{}", self.place(b)?, self.ident(f))),
            ExprKind::Index(b, i) => {
                let index = self.expr(i, None)?;
                Ok(format!("{}[{index}]", self.place(b)?))
            }
            _ => self.expr(e, None),
        }
    }

    /// A read of the place `e` (printed as `text`): rounded when it is an fp16 value from
    /// outside the shader.
    fn read(&mut self, e: &Expr, fp16: bool, text: String) -> String {
        if fp16 && self.root_is_input(e) {
            self.round(&e.ty, text)
        } else {
            text
        }
    }

    fn expr(&mut self, e: &Expr, want: Option<Precision>) -> PResult<String> {
        let p = e.precision.or(want);
        let fp16 = self.fp16(&e.ty, p);
        Ok(match &e.kind {
            ExprKind::Float(v) => {
                if fp16 {
                    float_text(round_fp16(*v))
                } else {
                    float_text(*v)
                }
            }
            ExprKind::Int(v) => v.to_string(),
            ExprKind::Bool(b) => b.to_string(),
            ExprKind::Ident(n) => {
                let name = self.name(n);
                if self.inputs.contains_key(n) {
                    name
                } else {
                    self.read(e, fp16, name)
                }
            }
            // A struct field or array element: the first float value of its chain, rounded here
            // when the chain reads a uniform or varying.
            ExprKind::Field(b, f) if !b.ty.is_float() => {
                let text = format!("{}.{}", self.place(b)?, self.ident(f));
                self.read(e, fp16, text)
            }
            ExprKind::Index(b, i) if !b.ty.is_float() => {
                let index = self.expr(i, None)?;
                let text = format!("{}[{index}]", self.place(b)?);
                self.read(e, fp16, text)
            }
            ExprKind::Field(b, f) => format!("{}.{}", self.expr(b, p)?, self.ident(f)),
            ExprKind::Index(b, i) => {
                let base = self.expr(b, p)?;
                let index = self.expr(i, None)?;
                format!("{base}[{index}]")
            }
            ExprKind::Unary(op, a) => match op {
                UnaryOp::Neg => format!("(-{})", self.expr(a, p)?),
                UnaryOp::Plus => format!("(+{})", self.expr(a, p)?),
                UnaryOp::Not => format!("(!{})", self.expr(a, None)?),
                UnaryOp::BitNot => format!("(~{})", self.expr(a, None)?),
                UnaryOp::PreInc | UnaryOp::PreDec | UnaryOp::PostInc | UnaryOp::PostDec => {
                    let place = self.place(a)?;
                    if self.fp16(&a.ty, a.precision) {
                        let helper = self.step_helper(*op, &a.ty);
                        format!("{helper}({place})")
                    } else {
                        match op {
                            UnaryOp::PreInc => format!("(++{place})"),
                            UnaryOp::PreDec => format!("(--{place})"),
                            UnaryOp::PostInc => format!("({place}++)"),
                            _ => format!("({place}--)"),
                        }
                    }
                }
            },
            ExprKind::Binary(op, a, b) => {
                if op.is_arithmetic() || e.ty.has_precision() {
                    let text = format!(
                        "({} {} {})",
                        self.expr(a, p)?,
                        op.symbol(),
                        self.expr(b, p)?
                    );
                    if fp16 {
                        self.round(&e.ty, text)
                    } else {
                        text
                    }
                } else {
                    // Comparisons and logic: the operands take each other's precision.
                    let q = match (a.precision, b.precision) {
                        (Some(x), Some(y)) => Some(x.max(y)),
                        (x, y) => x.or(y),
                    };
                    format!(
                        "({} {} {})",
                        self.expr(a, q)?,
                        op.symbol(),
                        self.expr(b, q)?
                    )
                }
            }
            ExprKind::Assign(op, a, b) => {
                let place = self.place(a)?;
                let target = self.fp16(&a.ty, a.precision);
                match op {
                    None => {
                        let value = self.stored(b, &a.ty, a.precision)?;
                        format!("({place} = {value})")
                    }
                    Some(op) if target => {
                        let value = self.expr(b, a.precision)?;
                        let helper = self.compound_helper(*op, &a.ty, &b.ty);
                        format!("{helper}({place}, {value})")
                    }
                    Some(op) => {
                        let value = self.expr(b, a.precision)?;
                        format!("({place} {}= {value})", op.symbol())
                    }
                }
            }
            ExprKind::Ternary(c, a, b) => format!(
                "(({}) ? ({}) : ({}))",
                self.expr(c, None)?,
                self.expr(a, p)?,
                self.expr(b, p)?
            ),
            ExprKind::Comma(a, b) => format!("({}, {})", self.expr(a, None)?, self.expr(b, p)?),
            ExprKind::Call(name, args) => self.call(e, name, args, p, fp16)?,
        })
    }

    fn call(
        &mut self,
        e: &Expr,
        name: &str,
        args: &[Expr],
        p: Option<Precision>,
        fp16: bool,
    ) -> PResult<String> {
        let types: Vec<Type> = args.iter().map(|a| a.ty.clone()).collect();
        // A user function: each argument stored into its parameter.
        if let Some(f) = self.checked.function(name, &types).cloned() {
            let mut texts = Vec::new();
            for (a, (ty, pp, dir)) in args.iter().zip(&f.params) {
                match dir {
                    ParamDir::In => texts.push(self.stored(a, ty, *pp)?),
                    ParamDir::Out | ParamDir::InOut => {
                        if ty.is_float() && self.fp16(ty, *pp) != self.fp16(&a.ty, a.precision) {
                            return essl::error(
                                e.line,
                                format!(
                                    "an out or inout argument of `{name}` whose precision model \
                                     differs from its parameter's"
                                ),
                            );
                        }
                        texts.push(self.place(a)?);
                    }
                }
            }
            return Ok(format!("{}({})", self.ident(name), texts.join(", ")));
        }
        // A struct constructor: each argument stored into its field.
        if let Type::Struct(s) = &e.ty {
            let mut texts = Vec::new();
            for (a, f) in args.iter().zip(&s.fields) {
                texts.push(self.stored(a, &f.ty, f.precision)?);
            }
            return Ok(format!("{}({})", self.ident(name), texts.join(", ")));
        }
        let constructor = BasicType::parse(name).is_some();
        let texture = args.first().is_some_and(|a| a.ty.is_sampler());
        let mut texts = Vec::new();
        for a in args {
            // A texture lookup's coordinates keep their own precision; a constructor's or a
            // function's arguments without one take the call's.
            let want = if texture { None } else { p };
            texts.push(self.expr(a, want)?);
        }
        let callee = match self.language {
            DriverEssl::V300 => texture_300(name).unwrap_or(name),
            DriverEssl::V100 => name,
        };
        let text = format!("{callee}({})", texts.join(", "));
        if !fp16 {
            return Ok(text);
        }
        let exact = if constructor {
            // Selecting and copying fp16 components is exact; converting ints is not.
            args.iter().all(|a| a.ty.is_float())
        } else {
            // Functions whose result is one of their fp16 inputs (abs, min, max, clamp), an
            // integer binary16 holds (floor, ceil of an fp16 value) or -1, 0, 1 (sign, step).
            // Not `fract`: of a negative x it is 1 - |frac(x)|, which needs more bits than x
            // (fract(-2^-14) = 1 - 2^-14, 1.0 in binary16).
            matches!(
                name,
                "abs" | "sign" | "floor" | "ceil" | "min" | "max" | "clamp" | "step"
            )
        };
        Ok(if exact { text } else { self.round(&e.ty, text) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{Extension, ProfileKind};
    use crate::webgl1::angle::translate;

    const FP16: StageModel = StageModel {
        highp: FloatModel::Fp32,
        mediump: FloatModel::Fp16,
        lowp: FloatModel::Fp16,
    };

    #[test]
    fn the_driver_language_follows_the_context_version_string() {
        let of = DriverEssl::for_version_string;
        assert_eq!(of("OpenGL ES 3.2 Mesa 22.3.6"), DriverEssl::V300);
        assert_eq!(of("OpenGL ES 2.0 Mesa 22.3.6"), DriverEssl::V100);
        assert_eq!(of("4.5 (Core Profile) Mesa 22.3.6"), DriverEssl::V100);
        assert_eq!(of(""), DriverEssl::V100);
    }
    #[test]
    fn round_fp16_is_binary16_nearest_even_with_subnormals_and_clamp() {
        assert_eq!(round_fp16(1.0), 1.0);
        assert_eq!(round_fp16(2049.0), 2048.0, "tie to even");
        assert_eq!(round_fp16(2051.0), 2052.0, "tie to even");
        assert_eq!(round_fp16(2050.5), 2050.0);
        assert_eq!(round_fp16(0.1), 0.099975586);
        assert_eq!(round_fp16(-37.123455), -37.125);
        assert_eq!(round_fp16(65519.0), 65504.0);
        assert_eq!(round_fp16(1.0e9), 65504.0, "clamped, not infinite");
        assert_eq!(round_fp16(-1.0e9), -65504.0);
        // Subnormals: multiples of 2^-24 below 2^-14.
        assert_eq!(
            round_fp16(3.0 * 2f32.powi(-25)),
            2f32.powi(-23),
            "1.5 quanta: tie to 2"
        );
        assert_eq!(round_fp16(2f32.powi(-25)), 0.0, "half a quantum: tie to 0");
        assert_eq!(round_fp16(2f32.powi(-14) - 2f32.powi(-30)), 2f32.powi(-14));
        assert_eq!(round_fp16(0.0), 0.0);
        assert!(round_fp16(-0.0).is_sign_negative());
        assert!(round_fp16(f32::NAN).is_nan());
        // Every binary16 value is its own rounding.
        for bits in 0u32..0x7C00 {
            let m = (bits & 0x3FF) as f32;
            let e = (bits >> 10) as i32;
            let v = if e == 0 {
                m * 2f32.powi(-24)
            } else {
                (1.0 + m / 1024.0) * 2f32.powi(e - 15)
            };
            assert_eq!(round_fp16(v), v, "binary16 {bits:#06x}");
        }
    }

    fn fragment(src: &str, model: &StageModel) -> String {
        let tier = Tier::desktop();
        let t = translate(Stage::Fragment, "t.frag", src, &tier, &[]).unwrap();
        transform(&t.code, Stage::Fragment, model).unwrap_or_else(|e| panic!("{e}\n{}", t.code))
    }

    #[test]
    fn fp32_raises_every_qualifier_and_writes_the_outputs_at_the_end() {
        let src = "precision mediump float; uniform lowp vec4 u; uniform int k;
            void main() { if (k == 0) { gl_FragColor = u * 2.0; return; } gl_FragColor = vec4(1.0); }";
        let out = fragment(src, &StageModel::FP32);
        assert!(!out.contains("mediump") && !out.contains("lowp"), "{out}");
        assert!(!out.contains("pl_h"), "fp32 rounds nothing: {out}");
        assert!(out.contains("void pl_main()"), "{out}");
        assert!(out.contains("highp vec4 pl_FragColor;"), "{out}");
        let main = &out[out.rfind("void main()").unwrap()..];
        assert_eq!(
            main,
            "void main(){\n  pl_main();\n  gl_FragColor = pl_FragColor;\n}\n"
        );
        assert_eq!(out.matches("gl_FragColor").count(), 1, "{out}");
    }

    #[test]
    fn fp16_rounds_operations_reads_and_stores_but_not_exact_ones() {
        let src = "precision mediump float; uniform vec4 u; uniform highp float h; varying vec2 v;
            uniform sampler2D s;
            void main() {
                float a = u.x * 2.0;
                float b = floor(a) + 0.1;
                vec4 t = texture2D(s, v);
                float c = h;
                a += c;
                gl_FragColor = vec4(a, b, -c, t.x);
            }";
        let out = fragment(src, &FP16);
        let body = &out[out.find("void pl_main").unwrap()..];
        // The uniform and the varying read once, rounded, at the start of main; the product
        // rounded; floor exact; the sum rounded, 0.1 written as its binary16 value (ANGLE hoists
        // constants into `const` locals); the lookup rounded (lowp sampler); a highp value
        // rounded when stored into a mediump variable; the compound assignment through its
        // helper.
        for want in [
            "pl_in_uu = pl_h(_uu);",
            "pl_in_uv = pl_h(_uv);",
            "pl_h((pl_in_uu.x * s",
            " = 0.099975586;",
            "pl_h((floor(_ua) + s",
            "pl_h(texture2D(_us, pl_in_uv))",
            "highp float _uc = pl_h(_uh);",
            "pl_add(_ua, _uc)",
            "(pl_FragColor = vec4(_ua, _ub, (-_uc), _ut.x))",
        ] {
            assert!(body.contains(want), "`{want}` missing from:\n{out}");
        }
        assert!(out.contains("highp float pl_add(inout highp float x, in highp float y)"));
        assert!(out.contains("highp vec4 pl_h(in highp vec4 x)"), "{out}");
        // fract is not exact: of a negative value it needs more bits than its input.
        let out = fragment(
            "precision mediump float; uniform float u; void main() { gl_FragColor = vec4(fract(u)); }",
            &FP16,
        );
        assert!(out.contains("pl_h(fract(pl_in_uu))"), "{out}");
        // highp stays fp32 where the stage has it: a highp expression is not rounded, only its
        // store into gl_FragColor, which GLSL ES 1.00 declares mediump.
        let out = fragment(
            "precision highp float; uniform float h; void main() { gl_FragColor = vec4(h * h); }",
            &FP16,
        );
        assert!(
            out.contains("(pl_FragColor = pl_h(vec4((_uh * _uh))))"),
            "{out}"
        );
    }

    #[test]
    fn essl300_prints_the_300_forms_and_rounds_on_the_bits() {
        // ANGLE-like text (names `_u`-prefixed, precisions written), with a name ESSL 3.00
        // reserves.
        let fs = "#extension GL_EXT_draw_buffers : require
#extension GL_EXT_frag_depth : require
precision mediump float;
uniform lowp sampler2D _us;
uniform lowp samplerCube _uc;
varying mediump vec2 _uv;
invariant varying mediump vec3 _uw;
uniform mediump float layout;
void main(){
  (gl_FragData[0] = (texture2D(_us, _uv) * layout));
  (gl_FragData[1] = textureCube(_uc, _uw));
  (gl_FragDepthEXT = 0.5);
}
";
        let out = transform_to(fs, Stage::Fragment, &FP16, DriverEssl::V300).unwrap();
        assert!(out.starts_with("#version 300 es\n"), "{out}");
        for want in [
            "in highp vec2 _uv;",
            "in highp vec3 _uw;",
            "uniform highp float pl_w_layout;",
            "pl_in_uv = pl_h(_uv);",
            "pl_inlayout = pl_h(pl_w_layout);",
            "texture(_us, pl_in_uv)",
            "texture(_uc, pl_in_uw)",
            "layout(location = 0) out highp vec4 pl_out_FragData[2];",
            "pl_out_FragData[0] = pl_FragData[0];",
            "pl_out_FragData[1] = pl_FragData[1];",
            "gl_FragDepth = pl_FragDepth;",
            "highp uvec4 b = floatBitsToUint(x);",
            "highp uint b = floatBitsToUint(x);",
        ] {
            assert!(out.contains(want), "`{want}` missing from:\n{out}");
        }
        for gone in [
            "#extension",
            "varying",
            "invariant",
            "texture2D",
            "textureCube",
            "gl_FragData",
            "gl_FragDepthEXT",
            "step(",
        ] {
            assert!(!out.contains(gone), "`{gone}` left in:\n{out}");
        }
        // The same text as ESSL 1.00 keeps ANGLE's forms and the binade search.
        let out = transform_to(fs, Stage::Fragment, &FP16, DriverEssl::V100).unwrap();
        for want in [
            "#extension GL_EXT_draw_buffers : require",
            "invariant varying highp vec3 _uw;",
            "uniform highp float layout;",
            "texture2D(_us, pl_in_uv)",
            "gl_FragData[1] = pl_FragData[1];",
            "gl_FragDepthEXT = pl_FragDepth;",
            "b = step(65536.0, s);",
        ] {
            assert!(out.contains(want), "`{want}` missing from:\n{out}");
        }
        assert!(!out.contains("#version") && !out.contains("floatBitsToUint"));
        let vs = "attribute highp vec4 _up;
attribute mediump vec2 _ut;
uniform lowp sampler2D _us;
invariant varying mediump vec2 _uv;
void main(){
  (_uv = texture2DLod(_us, _ut, 0.0).xy);
  (gl_Position = _up);
}
";
        let out = transform_to(vs, Stage::Vertex, &FP16, DriverEssl::V300).unwrap();
        for want in [
            "#version 300 es\n",
            "in highp vec4 _up;",
            "in highp vec2 _ut;",
            "invariant out highp vec2 _uv;",
            "textureLod(_us, pl_in_ut, 0.0)",
        ] {
            assert!(out.contains(want), "`{want}` missing from:\n{out}");
        }
        assert!(
            !out.contains("attribute") && !out.contains("texture2DLod"),
            "{out}"
        );
    }

    #[test]
    fn arguments_and_returns_are_stores_into_their_precision() {
        // A vertex stage with fp32 highp and fp16 mediump (mobile's, min's).
        let src = "attribute vec4 p; uniform highp float h; varying mediump float v;
            mediump float f(mediump float x) { return x * 3.0; }
            mediump float g(highp float y) { return y; }
            void main() { v = f(h) + g(h * h); gl_Position = p; }";
        let t = translate(Stage::Vertex, "t.vert", src, &Tier::min(), &[]).unwrap();
        let out = transform(&t.code, Stage::Vertex, &FP16).unwrap();
        for want in [
            "return pl_h((_ux * s", // the product rounded (x is fp16 already)
            "return pl_h(_uy);",    // a highp value returned as mediump
            "_uf(pl_h(_uh))",       // a highp argument stored into a mediump parameter
            "_ug((_uh * _uh))",     // highp stays fp32
            "pl_h((_uf(pl_h(_uh)) + _ug((_uh * _uh))))", // the mediump sum rounded
        ] {
            assert!(out.contains(want), "`{want}` missing from:\n{out}");
        }
        // The attribute p and the uniform h are highp: read as they are, no new main.
        assert!(!out.contains("pl_in") && !out.contains("pl_main"), "{out}");
    }

    #[test]
    fn what_cannot_be_transformed_is_an_error_with_its_line() {
        let code = "uniform mediump vec4 _uu[2];\nvoid _uf(in mediump vec4 _ua[2]){\n}\nvoid main(){\n  _uf(_uu);\n}\n";
        let e = transform(code, Stage::Fragment, &FP16).unwrap_err();
        assert_eq!(e.line, 5, "{e}");
        assert!(e.message.contains("whole struct or array"), "{e}");
        // The same shader at fp32 needs no rounding and transforms.
        assert!(transform(code, Stage::Fragment, &StageModel::FP32).is_ok());
        let e = transform(
            "void main(){\n  gl_FragColor = vec4(1.0) @ 2;\n}",
            Stage::Fragment,
            &FP16,
        )
        .unwrap_err();
        assert_eq!(e.line, 2);
    }

    #[test]
    fn every_pipeline_shader_transforms_at_every_tier() {
        for tier in Tier::BUILT_IN.map(|n| Tier::resolve(n).unwrap()) {
            let mut transformed = 0;
            let webgl1 = ProfileKind::Webgl1;
            for (file, label) in crate::shaders::entries(webgl1) {
                let stage = Stage::from_path(std::path::Path::new(label)).unwrap();
                let src = crate::shaders::load(webgl1, file, &[]).unwrap();
                let Ok(t) = translate(stage, label, &src.text, &tier, &Extension::ALL) else {
                    continue; // a shader the tier cannot run (e.g. 16 samplers on min)
                };
                transformed += 1;
                for switch in [PrecisionSwitch::Tier, PrecisionSwitch::Fp32] {
                    let model = StageModel::of(&tier, stage, switch);
                    let out = transform(&t.code, stage, &model)
                        .unwrap_or_else(|e| panic!("{label} at {}: {e}", tier.name));
                    assert!(!out.contains("mediump") && !out.contains("lowp"), "{label}");
                }
            }
            // Most entry files run on every tier (min lacks the 16-sampler ones).
            assert!(
                transformed >= 10,
                "{}: only {transformed} shaders",
                tier.name
            );
        }
    }

    #[test]
    fn stage_models_come_from_the_tier_formats() {
        use FloatModel::{Fp16, Fp32};
        let m = StageModel::of(&Tier::mobile(), Stage::Fragment, PrecisionSwitch::Tier);
        assert_eq!((m.highp, m.mediump, m.lowp), (Fp16, Fp16, Fp16));
        let m = StageModel::of(&Tier::mobile(), Stage::Vertex, PrecisionSwitch::Tier);
        assert_eq!((m.highp, m.mediump, m.lowp), (Fp32, Fp16, Fp16));
        let m = StageModel::of(&Tier::min(), Stage::Vertex, PrecisionSwitch::Tier);
        assert_eq!(
            (m.highp, m.mediump),
            (Fp32, Fp16),
            "min's 16-bit highp runs at fp32"
        );
        assert_eq!(
            StageModel::of(&Tier::desktop(), Stage::Fragment, PrecisionSwitch::Tier),
            StageModel::FP32
        );
        assert_eq!(
            StageModel::of(&Tier::min(), Stage::Fragment, PrecisionSwitch::Fp32),
            StageModel::FP32
        );
    }
}
