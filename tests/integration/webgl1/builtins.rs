//! Every built-in function of GLSL ES 1.00 (§8, every overload) and of the WebGL 1 extensions
//! (OES_standard_derivatives, EXT_shader_texture_lod), and the built-in variables (§7, with
//! EXT_frag_depth's `gl_FragDepthEXT` and WEBGL_draw_buffers' `gl_FragData[n]`), each called
//! in a shader of its own, in both stages, at every built-in tier, through the function
//! `portloss check` runs on a file (`webgl1::check::check_source`). The shaders are generated
//! from the table below, with uniforms as arguments so that ANGLE folds nothing away and emits
//! whatever helper functions it emulates the built-in with.
//!
//! What Chromium does (its ANGLE, WebGL 1): a built-in the stage has compiles, with its
//! extension enabled where it needs one; a lookup of the other stage (`texture2DLod` in a
//! fragment shader, a bias in a vertex shader, a derivative or a `LodEXT` lookup in a vertex
//! shader) is refused as `'NAME' : no matching overloaded function found`, which portloss cites as
//! rule `builtin-stage`; an extension's built-in without
//! the page enabling the extension is refused citing the extension's rule. A single shader is
//! checked without a program, so a vertex texture lookup compiles even at a tier with no vertex
//! texture units (the link refuses it: `link::check_link`, not this test).
//!
//! The table's verdicts were checked once against Chromium 156 (SwiftShader, WebGL 1, the
//! same 496 function shaders with their extensions enabled): all 496 agree, the 24 refused
//! ones with the message asserted here. Every accepted translation is also read by the
//! precision transform, the render path's reader of the same text.

use portloss::profile::{Extension, Tier};
use portloss::webgl1::angle::{translate, ShaderError, Stage};
use portloss::webgl1::check::check_source;
use portloss::webgl1::link::UniformCount;
use portloss::webgl1::precision::{transform, PrecisionSwitch, StageModel};

/// Where a built-in exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stages {
    Both,
    VertexOnly,
    FragmentOnly,
}

impl Stages {
    fn has(self, stage: Stage) -> bool {
        match self {
            Stages::Both => true,
            Stages::VertexOnly => stage == Stage::Vertex,
            Stages::FragmentOnly => stage == Stage::Fragment,
        }
    }
}

/// One row: a function, its result and parameter types, where it exists and the extension it
/// needs. In the types, `G` is genType (float, vec2, vec3, vec4), `V` a float vector, `I` an int
/// vector, `B` a bool vector (2 to 4 components), `M` a square matrix (2 to 4): every letter
/// of one signature takes the same size, so `lessThan(V, V) -> B` is three overloads.
struct Row {
    name: &'static str,
    ret: &'static str,
    params: &'static [&'static str],
    stages: Stages,
    ext: Option<Extension>,
}

const fn both(name: &'static str, ret: &'static str, params: &'static [&'static str]) -> Row {
    Row {
        name,
        ret,
        params,
        stages: Stages::Both,
        ext: None,
    }
}

const fn only(
    stages: Stages,
    ext: Option<Extension>,
    name: &'static str,
    ret: &'static str,
    params: &'static [&'static str],
) -> Row {
    Row {
        name,
        ret,
        params,
        stages,
        ext,
    }
}

const DERIVATIVES: Option<Extension> = Some(Extension::OES_standard_derivatives);
const LOD: Option<Extension> = Some(Extension::EXT_shader_texture_lod);
use Stages::{Both as BOTH, FragmentOnly as FRAG, VertexOnly as VERT};

/// GLSL ES 1.00 §8.1 to §8.8 and the extensions' functions, overload by overload.
const ROWS: &[Row] = &[
    // §8.1 Angle and trigonometry functions.
    both("radians", "G", &["G"]),
    both("degrees", "G", &["G"]),
    both("sin", "G", &["G"]),
    both("cos", "G", &["G"]),
    both("tan", "G", &["G"]),
    both("asin", "G", &["G"]),
    both("acos", "G", &["G"]),
    both("atan", "G", &["G", "G"]),
    both("atan", "G", &["G"]),
    // §8.2 Exponential functions.
    both("pow", "G", &["G", "G"]),
    both("exp", "G", &["G"]),
    both("log", "G", &["G"]),
    both("exp2", "G", &["G"]),
    both("log2", "G", &["G"]),
    both("sqrt", "G", &["G"]),
    both("inversesqrt", "G", &["G"]),
    // §8.3 Common functions.
    both("abs", "G", &["G"]),
    both("sign", "G", &["G"]),
    both("floor", "G", &["G"]),
    both("ceil", "G", &["G"]),
    both("fract", "G", &["G"]),
    both("mod", "G", &["G", "float"]),
    both("mod", "G", &["G", "G"]),
    both("min", "G", &["G", "G"]),
    both("min", "G", &["G", "float"]),
    both("max", "G", &["G", "G"]),
    both("max", "G", &["G", "float"]),
    both("clamp", "G", &["G", "G", "G"]),
    both("clamp", "G", &["G", "float", "float"]),
    both("mix", "G", &["G", "G", "G"]),
    both("mix", "G", &["G", "G", "float"]),
    both("step", "G", &["G", "G"]),
    both("step", "G", &["float", "G"]),
    both("smoothstep", "G", &["G", "G", "G"]),
    both("smoothstep", "G", &["float", "float", "G"]),
    // §8.4 Geometric functions.
    both("length", "float", &["G"]),
    both("distance", "float", &["G", "G"]),
    both("dot", "float", &["G", "G"]),
    both("cross", "vec3", &["vec3", "vec3"]),
    both("normalize", "G", &["G"]),
    both("faceforward", "G", &["G", "G", "G"]),
    both("reflect", "G", &["G", "G"]),
    both("refract", "G", &["G", "G", "float"]),
    // §8.5 Matrix functions.
    both("matrixCompMult", "M", &["M", "M"]),
    // §8.6 Vector relational functions.
    both("lessThan", "B", &["V", "V"]),
    both("lessThan", "B", &["I", "I"]),
    both("lessThanEqual", "B", &["V", "V"]),
    both("lessThanEqual", "B", &["I", "I"]),
    both("greaterThan", "B", &["V", "V"]),
    both("greaterThan", "B", &["I", "I"]),
    both("greaterThanEqual", "B", &["V", "V"]),
    both("greaterThanEqual", "B", &["I", "I"]),
    both("equal", "B", &["V", "V"]),
    both("equal", "B", &["I", "I"]),
    both("equal", "B", &["B", "B"]),
    both("notEqual", "B", &["V", "V"]),
    both("notEqual", "B", &["I", "I"]),
    both("notEqual", "B", &["B", "B"]),
    both("any", "bool", &["B"]),
    both("all", "bool", &["B"]),
    both("not", "B", &["B"]),
    // §8.7 Texture lookup functions: the bias forms are the fragment stage's, the Lod forms
    // the vertex stage's.
    both("texture2D", "vec4", &["sampler2D", "vec2"]),
    only(
        FRAG,
        None,
        "texture2D",
        "vec4",
        &["sampler2D", "vec2", "float"],
    ),
    both("texture2DProj", "vec4", &["sampler2D", "vec3"]),
    only(
        FRAG,
        None,
        "texture2DProj",
        "vec4",
        &["sampler2D", "vec3", "float"],
    ),
    both("texture2DProj", "vec4", &["sampler2D", "vec4"]),
    only(
        FRAG,
        None,
        "texture2DProj",
        "vec4",
        &["sampler2D", "vec4", "float"],
    ),
    only(
        VERT,
        None,
        "texture2DLod",
        "vec4",
        &["sampler2D", "vec2", "float"],
    ),
    only(
        VERT,
        None,
        "texture2DProjLod",
        "vec4",
        &["sampler2D", "vec3", "float"],
    ),
    only(
        VERT,
        None,
        "texture2DProjLod",
        "vec4",
        &["sampler2D", "vec4", "float"],
    ),
    both("textureCube", "vec4", &["samplerCube", "vec3"]),
    only(
        FRAG,
        None,
        "textureCube",
        "vec4",
        &["samplerCube", "vec3", "float"],
    ),
    only(
        VERT,
        None,
        "textureCubeLod",
        "vec4",
        &["samplerCube", "vec3", "float"],
    ),
    // §8.8 Fragment processing functions (OES_standard_derivatives).
    only(FRAG, DERIVATIVES, "dFdx", "G", &["G"]),
    only(FRAG, DERIVATIVES, "dFdy", "G", &["G"]),
    only(FRAG, DERIVATIVES, "fwidth", "G", &["G"]),
    // EXT_shader_texture_lod: fragment-stage lookups at a level and with gradients.
    only(
        FRAG,
        LOD,
        "texture2DLodEXT",
        "vec4",
        &["sampler2D", "vec2", "float"],
    ),
    only(
        FRAG,
        LOD,
        "texture2DProjLodEXT",
        "vec4",
        &["sampler2D", "vec3", "float"],
    ),
    only(
        FRAG,
        LOD,
        "texture2DProjLodEXT",
        "vec4",
        &["sampler2D", "vec4", "float"],
    ),
    only(
        FRAG,
        LOD,
        "textureCubeLodEXT",
        "vec4",
        &["samplerCube", "vec3", "float"],
    ),
    // The gradient forms compile in the vertex stage too (Chromium 156, measured; its ANGLE
    // declares them for both stages).
    only(
        BOTH,
        LOD,
        "texture2DGradEXT",
        "vec4",
        &["sampler2D", "vec2", "vec2", "vec2"],
    ),
    only(
        BOTH,
        LOD,
        "texture2DProjGradEXT",
        "vec4",
        &["sampler2D", "vec3", "vec2", "vec2"],
    ),
    only(
        BOTH,
        LOD,
        "texture2DProjGradEXT",
        "vec4",
        &["sampler2D", "vec4", "vec2", "vec2"],
    ),
    only(
        BOTH,
        LOD,
        "textureCubeGradEXT",
        "vec4",
        &["samplerCube", "vec3", "vec3", "vec3"],
    ),
];

/// `ty` with its size letter replaced for size `n`: `G` of 1 is `float`.
fn concrete(ty: &str, n: u8) -> String {
    match ty {
        "G" if n == 1 => "float".into(),
        "G" | "V" => format!("vec{n}"),
        "I" => format!("ivec{n}"),
        "B" => format!("bvec{n}"),
        "M" => format!("mat{n}"),
        t => t.into(),
    }
}

/// The sizes a row's letters take.
fn sizes(row: &Row) -> Vec<u8> {
    let letters: Vec<&str> = row.params.iter().chain([&row.ret]).copied().collect();
    if letters.contains(&"G") {
        vec![1, 2, 3, 4]
    } else if letters.iter().any(|t| ["V", "I", "B", "M"].contains(t)) {
        vec![2, 3, 4]
    } else {
        vec![0]
    }
}

/// One shader to check: what it calls, the text per stage, and what it needs.
struct Case {
    call: String,
    stages: Stages,
    ext: Option<Extension>,
    /// The text for a stage.
    source: fn(&Case, Stage) -> String,
    /// The function's name (for its "no matching overloaded function" refusal), when a call.
    function: Option<&'static str>,
    ret: String,
    params: Vec<String>,
}

/// The `#extension` line a shader using `ext`'s built-ins writes (WEBGL_draw_buffers is
/// GL_EXT_draw_buffers to the shader).
fn directive(ext: Option<Extension>) -> String {
    match ext {
        Some(Extension::WEBGL_draw_buffers) => "#extension GL_EXT_draw_buffers : require\n".into(),
        Some(e) => format!("#extension GL_{} : enable\n", e.name()),
        None => String::new(),
    }
}

/// A scalar read of a value of type `ty`, as a float.
fn as_float(value: &str, ty: &str) -> String {
    let leaf = if ty.starts_with("mat") {
        format!("{value}[0].x")
    } else if ty.contains("vec") {
        format!("{value}.x")
    } else {
        value.to_string()
    };
    format!("float({leaf})")
}

/// `ret r = name(a0, a1, ...);` with uniform arguments, written to the stage's output.
fn call_source(case: &Case, stage: Stage) -> String {
    let mut s = directive(case.ext);
    s.push_str("precision mediump float;\n");
    for (i, p) in case.params.iter().enumerate() {
        s.push_str(&format!("uniform {p} a{i};\n"));
    }
    let args: Vec<String> = (0..case.params.len()).map(|i| format!("a{i}")).collect();
    let out = match stage {
        Stage::Vertex => "gl_Position",
        Stage::Fragment => "gl_FragColor",
    };
    s.push_str(&format!(
        "void main() {{\n    {} r = {}({});\n    {out} = vec4({});\n}}\n",
        case.ret,
        case.function.expect("a call"),
        args.join(", "),
        as_float("r", &case.ret)
    ));
    s
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for row in ROWS {
        for n in sizes(row) {
            let params: Vec<String> = row.params.iter().map(|p| concrete(p, n)).collect();
            let call = format!("{}({})", row.name, params.join(", "));
            // `mod(float, float)` is both `mod(G, float)` and `mod(G, G)` of size 1.
            if out.iter().any(|c: &Case| c.call == call) {
                continue;
            }
            out.push(Case {
                call,
                stages: row.stages,
                ext: row.ext,
                source: call_source,
                function: Some(row.name),
                ret: concrete(row.ret, n),
                params,
            });
        }
    }
    out
}

/// What one check gave, as a line for a failure list.
fn describe(result: &Result<UniformCount, ShaderError>) -> String {
    match result {
        Ok(UniformCount::Used(_)) => "accepted".into(),
        Ok(c) => format!(
            "accepted with a warning: {}",
            c.warning().unwrap_or_default()
        ),
        Err(e) => format!("rejected: {e}"),
    }
}

/// Every overload compiles in each stage that has it, with its extension enabled, at every tier;
/// in a stage without it, it is refused as ANGLE (Chromium) refuses it; without its extension
/// enabled, refused citing the extension. Every accepted shader's translation is read in full
/// (no warning).
#[test]
fn every_builtin_function_compiles_where_the_spec_has_it_at_every_tier() {
    let cases = cases();
    assert!(cases.len() > 200, "{} overloads", cases.len());
    let mut failures = Vec::new();
    let mut checked = 0;
    for name in Tier::BUILT_IN {
        let base = Tier::resolve(name).unwrap();
        for case in &cases {
            for stage in [Stage::Vertex, Stage::Fragment] {
                let source = (case.source)(case, stage);
                let exts: Vec<Extension> = case.ext.into_iter().collect();
                let tier = base.clone().with_extensions(&exts);
                let result = check_source(stage, &case.call, &source, &tier, &exts);
                checked += 1;
                let want = if case.stages.has(stage) {
                    "accepted, every line of ANGLE's translation read"
                } else {
                    "refused: no such function in this stage [rule: builtin-stage]"
                };
                let ok = match (&result, case.stages.has(stage)) {
                    (Ok(UniformCount::Used(_)), true) => true,
                    (Err(e), false) => case.function.is_some_and(|f| {
                        e.message
                            .contains(&format!("'{f}' : no matching overloaded function found"))
                            && e.rule.is_some_and(|r| r.id == "builtin-stage")
                    }),
                    _ => false,
                };
                if !ok {
                    failures.push(format!(
                        "{name} {stage} {}: {} (want {want})\n{source}",
                        case.call,
                        describe(&result)
                    ));
                }
                // The render path reads the same translation: the precision transform the gate
                // sends to the driver takes every accepted one.
                if ok && result.is_ok() {
                    let t = translate(stage, &case.call, &source, &tier, &exts).unwrap();
                    let model = StageModel::of(&tier, stage, PrecisionSwitch::Tier);
                    if let Err(e) = transform(&t.code, stage, &model) {
                        failures.push(format!(
                            "{name} {stage} {}: the precision transform cannot read {e}\n{}",
                            case.call, t.code
                        ));
                    }
                }
                // Without the extension enabled: refused for the extension, in the stage that
                // would have it.
                if let (Some(ext), true) = (case.ext, case.stages.has(stage)) {
                    let result = check_source(stage, &case.call, &source, &base, &[]);
                    let cites = |e: &ShaderError| {
                        e.rule
                            .is_some_and(|r| ["shader-extension", ext_rule(ext)].contains(&r.id))
                    };
                    if !result.as_ref().is_err_and(cites) {
                        failures.push(format!(
                            "{name} {stage} {} without {}: {} (want refused citing the extension)",
                            case.call,
                            ext.name(),
                            describe(&result)
                        ));
                    }
                }
            }
        }
    }
    println!(
        "{} overloads, {checked} shaders checked at {} tiers, {} failures",
        cases.len(),
        Tier::BUILT_IN.len(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {checked}:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The rule id an extension's built-ins cite when the page did not enable it.
fn ext_rule(ext: Extension) -> &'static str {
    match ext {
        Extension::OES_standard_derivatives => "ext-standard-derivatives",
        Extension::EXT_shader_texture_lod => "ext-shader-texture-lod",
        Extension::EXT_frag_depth => "ext-frag-depth",
        Extension::WEBGL_draw_buffers => "frag-data-draw-buffers",
        _ => "shader-extension",
    }
}

/// Built-in variables (§7) and the extensions' fragment outputs: a name, where it exists, the
/// extension it needs, and `main`'s body using it (the body writes the stage's output itself).
const VARIABLES: &[(&str, Stages, Option<Extension>, &str)] = &[
    ("gl_Position", VERT, None, "gl_Position = vec4(1.0);"),
    (
        "gl_PointSize",
        VERT,
        None,
        "gl_PointSize = 2.0; gl_Position = vec4(1.0);",
    ),
    (
        "gl_FragCoord",
        FRAG,
        None,
        "vec4 v = gl_FragCoord; gl_FragColor = v;",
    ),
    (
        "gl_FrontFacing",
        FRAG,
        None,
        "float v = float(gl_FrontFacing); gl_FragColor = vec4(v);",
    ),
    (
        "gl_PointCoord",
        FRAG,
        None,
        "vec2 v = gl_PointCoord; gl_FragColor = vec4(v, 0.0, 1.0);",
    ),
    ("gl_FragColor", FRAG, None, "gl_FragColor = vec4(1.0);"),
    ("gl_FragData", FRAG, None, "gl_FragData[0] = vec4(1.0);"),
    (
        "gl_FragDepthEXT",
        FRAG,
        Some(Extension::EXT_frag_depth),
        "gl_FragDepthEXT = 0.5; gl_FragColor = vec4(1.0);",
    ),
];

/// A stage's output written from `value`, a float expression.
fn write_output(stage: Stage, value: &str) -> String {
    match stage {
        Stage::Vertex => format!("gl_Position = vec4({value});"),
        Stage::Fragment => format!("gl_FragColor = vec4({value});"),
    }
}

fn variable_source(ext: Option<Extension>, body: &str) -> String {
    format!(
        "{}precision mediump float;\nvoid main() {{\n    {body}\n}}\n",
        directive(ext)
    )
}

/// Every built-in variable is there in the stage that has it and undeclared in the other;
/// `gl_DepthRange` and the `gl_Max*` constants are in both; `gl_FragDepthEXT` needs
/// EXT_frag_depth; with WEBGL_draw_buffers, `gl_FragData` has MAX_DRAW_BUFFERS elements
/// (the tier's, at least 4), without it one. At every tier, through `check_source`.
#[test]
fn every_builtin_variable_is_where_the_spec_has_it_at_every_tier() {
    let mut failures = Vec::new();
    let mut checked = 0;
    let mut check = |tier: &Tier,
                     exts: &[Extension],
                     stage,
                     label: String,
                     source: String,
                     want_ok: bool,
                     want_message: &str| {
        let result = check_source(stage, &label, &source, tier, exts);
        checked += 1;
        let ok = match &result {
            Ok(UniformCount::Used(_)) => want_ok,
            Ok(_) => false,
            Err(e) => !want_ok && e.message.contains(want_message),
        };
        if !ok {
            let want = if want_ok {
                "accepted".to_string()
            } else {
                format!("refused: {want_message}")
            };
            failures.push(format!(
                "{} {stage} {label}: {} (want {want})\n{source}",
                tier.name,
                describe(&result)
            ));
        }
    };
    let constants = [
        "gl_MaxVertexAttribs",
        "gl_MaxVertexUniformVectors",
        "gl_MaxVaryingVectors",
        "gl_MaxVertexTextureImageUnits",
        "gl_MaxCombinedTextureImageUnits",
        "gl_MaxTextureImageUnits",
        "gl_MaxFragmentUniformVectors",
        "gl_MaxDrawBuffers",
    ];
    for name in Tier::BUILT_IN {
        let base = Tier::resolve(name).unwrap();
        for stage in [Stage::Vertex, Stage::Fragment] {
            for (var, stages, ext, body) in VARIABLES {
                let exts: Vec<Extension> = ext.iter().copied().collect();
                let tier = base.clone().with_extensions(&exts);
                let source = variable_source(*ext, body);
                let undeclared = format!("'{var}' : undeclared identifier");
                check(
                    &tier,
                    &exts,
                    stage,
                    var.to_string(),
                    source,
                    stages.has(stage),
                    &undeclared,
                );
            }
            let both = [
                (
                    "gl_DepthRange",
                    "gl_DepthRange.near + gl_DepthRange.far + gl_DepthRange.diff".to_string(),
                ),
                ("gl_Max*", format!("float({})", constants.join(" + "))),
            ];
            for (label, value) in both {
                let source = variable_source(None, &write_output(stage, &value));
                check(&base, &[], stage, label.into(), source, true, "");
            }
        }
        // gl_FragData[i] for every draw buffer of the tier with WEBGL_draw_buffers, and one
        // past them refused.
        let exts = [Extension::WEBGL_draw_buffers];
        let tier = base.clone().with_extensions(&exts);
        let n = tier.max_draw_buffers;
        let all: String = (0..n)
            .map(|i| format!("gl_FragData[{i}] = vec4({i}.0); "))
            .collect();
        let source = variable_source(Some(exts[0]), &all);
        check(
            &tier,
            &exts,
            Stage::Fragment,
            format!("gl_FragData[0..{n}]"),
            source,
            true,
            "",
        );
        let past = variable_source(Some(exts[0]), &format!("gl_FragData[{n}] = vec4(1.0);"));
        check(
            &tier,
            &exts,
            Stage::Fragment,
            format!("gl_FragData[{n}]"),
            past,
            false,
            "array index out of range",
        );
        // Without the extension only gl_FragData[0] exists.
        let second = variable_source(None, "gl_FragData[1] = vec4(1.0);");
        check(
            &base,
            &[],
            Stage::Fragment,
            "gl_FragData[1] without WEBGL_draw_buffers".into(),
            second,
            false,
            "gl_FragData",
        );
    }
    println!(
        "{checked} shaders with built-in variables checked at {} tiers, {} failures",
        Tier::BUILT_IN.len(),
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {checked}:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
