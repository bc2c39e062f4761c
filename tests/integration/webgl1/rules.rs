//! WebGL 1 rules portloss must enforce and name: shader rules through ANGLE, link rules through
//! `webgl1::link`. Rules are asserted by their id in `webgl1::rules`.

use portloss::profile::Tier;
use portloss::webgl1::angle::{self, translate, Stage};
use portloss::webgl1::link::check_link;
use portloss::webgl1::rules;

/// The id of the rule a shader error cites.
fn rule_id(e: &angle::ShaderError) -> Option<&'static str> {
    e.rule.map(|r| r.id)
}

fn reject_fragment(label: &str, src: &str) -> angle::ShaderError {
    match translate(Stage::Fragment, label, src, &Tier::min(), &[]) {
        Ok(t) => panic!("{label} should be rejected; ANGLE produced:\n{}", t.code),
        Err(e) => e,
    }
}

#[test]
fn while_loop_is_rejected_with_the_loop_rule() {
    let src = "precision mediump float;\nuniform float n;\nvoid main() {\n    float x = 0.0;\n    while (x < n) { x += 1.0; }\n    gl_FragColor = vec4(x);\n}\n";
    let e = reject_fragment("glsl_es2/loop.frag", src);
    assert_eq!(e.line, Some(5));
    assert_eq!(e.stage, Stage::Fragment);
    assert_eq!(rule_id(&e), Some("loops-for-only"));
    assert_eq!(
        e.to_string(),
        format!(
            "glsl_es2/loop.frag:5: 'while' : This type of loop is not allowed [rule: {}]",
            rules::LOOPS_FOR_ONLY
        )
    );
}

#[test]
fn texel_fetch_is_rejected_with_the_texture2d_advice() {
    let src = "precision mediump float;\nuniform sampler2D depth;\nvoid main() {\n    gl_FragColor = texelFetch(depth, ivec2(gl_FragCoord.xy), 0);\n}\n";
    let e = reject_fragment("glsl_es2/fetch.frag", src);
    assert_eq!(e.line, Some(4));
    assert!(
        e.message
            .contains("'texelFetch' : no matching overloaded function found"),
        "{e}"
    );
    assert_eq!(rule_id(&e), Some("no-texel-fetch"));
}

#[test]
fn sampler_array_indexed_by_a_uniform_is_rejected() {
    let src = "precision mediump float;\nuniform sampler2D slices[16];\nuniform int slice;\nvarying vec2 uv;\nvoid main() {\n    gl_FragColor = texture2D(slices[slice], uv);\n}\n";
    let e = reject_fragment("glsl_es2/slices.frag", src);
    assert_eq!(e.line, Some(6));
    assert_eq!(rule_id(&e), Some("sampler-index-constant"));
    // A loop index is a constant-index-expression: the if-else-free unrolled form is fine.
    let ok = "precision mediump float;\nuniform sampler2D slices[8];\nvarying vec2 uv;\nvoid main() {\n    vec4 c = vec4(0.0);\n    for (int i = 0; i < 8; i++) { c += texture2D(slices[i], uv); }\n    gl_FragColor = c;\n}\n";
    assert!(translate(Stage::Fragment, "ok.frag", ok, &Tier::min(), &[]).is_ok());
}

#[test]
fn uniform_array_indexed_dynamically_in_the_fragment_shader_is_rejected() {
    let src = "precision mediump float;\nuniform vec4 kernel[4];\nuniform int k;\nvoid main() {\n    gl_FragColor = kernel[k];\n}\n";
    let e = reject_fragment("glsl_es2/kernel.frag", src);
    assert_eq!(rule_id(&e), Some("fragment-index-constant"));
    // The vertex shader may index uniforms freely.
    let vs = "attribute vec4 p;\nuniform vec4 offsets[4];\nuniform int k;\nvoid main() {\n    gl_Position = p + offsets[k];\n}\n";
    assert!(translate(Stage::Vertex, "o.vert", vs, &Tier::min(), &[]).is_ok());
}

#[test]
fn missing_fragment_precision_is_rejected() {
    let e = reject_fragment(
        "p.frag",
        "uniform vec4 c;\nvoid main() {\n    gl_FragColor = c;\n}\n",
    );
    assert_eq!(e.line, Some(1));
    assert_eq!(rule_id(&e), Some("fragment-precision-required"));
}

const VS_QUAD: &str = "attribute vec2 p;\nvarying vec2 uv;\nvoid main() {\n    uv = p * 0.5 + 0.5;\n    gl_Position = vec4(p, 0.0, 1.0);\n}\n";

#[test]
fn ten_samplers_exceed_min_but_fit_desktop() {
    let mut fs = String::from("precision mediump float;\nvarying vec2 uv;\n");
    for i in 0..10 {
        fs.push_str(&format!("uniform sampler2D t{i};\n"));
    }
    fs.push_str("void main() {\n    vec4 c = vec4(0.0);\n");
    for i in 0..10 {
        fs.push_str(&format!("    c += texture2D(t{i}, uv);\n"));
    }
    fs.push_str("    gl_FragColor = c;\n}\n");
    // ANGLE does not count samplers: it accepts the shader under min.
    assert!(translate(Stage::Fragment, "many.frag", &fs, &Tier::min(), &[]).is_ok());
    let e = check_link("quad.vert", VS_QUAD, "many.frag", &fs, &Tier::min(), &[]).unwrap_err();
    assert_eq!(e.rule.id, "max-fragment-samplers");
    assert_eq!(e.limit, Some(("MAX_TEXTURE_IMAGE_UNITS", 8)));
    assert_eq!(e.files, ["many.frag"]);
    let msg = e.to_string();
    assert!(
        msg.contains("10 samplers")
            && msg.contains("tier min")
            && msg.contains(&format!("[rule: {}]", e.rule)),
        "{msg}"
    );
    let info = check_link(
        "quad.vert",
        VS_QUAD,
        "many.frag",
        &fs,
        &Tier::desktop(),
        &[],
    )
    .unwrap();
    assert_eq!((info.fragment_samplers, info.combined_samplers), (10, 10));
}

#[test]
fn sampler_arrays_count_their_size() {
    let fs = "precision mediump float;\nvarying vec2 uv;\nuniform sampler2D s[9];\nvoid main() {\n    gl_FragColor = texture2D(s[0], uv);\n}\n";
    let e = check_link("quad.vert", VS_QUAD, "arr.frag", fs, &Tier::min(), &[]).unwrap_err();
    assert_eq!(e.rule.id, "max-fragment-samplers");
}

/// 7 vec3, 4 vec2 and 2 float varyings: 31 components, less than the 32 of 8 rows, but by the
/// spec's packing the third vec2 finds no place in 8 rows (column 3 of the vec3 rows is free, but
/// a vec2 needs two columns).
fn packing_pair() -> (String, String) {
    let mut decl = String::new();
    let mut write = String::new();
    let mut read = String::from("vec3(0.0)");
    for i in 0..7 {
        decl.push_str(&format!("varying vec3 n{i};\n"));
        write.push_str(&format!("    n{i} = p.xyz;\n"));
        read = format!("{read} + n{i}");
    }
    for i in 0..4 {
        decl.push_str(&format!("varying vec2 t{i};\n"));
        write.push_str(&format!("    t{i} = p.xy;\n"));
        read = format!("{read} + vec3(t{i}, 0.0)");
    }
    for i in 0..2 {
        decl.push_str(&format!("varying float f{i};\n"));
        write.push_str(&format!("    f{i} = p.w;\n"));
        read = format!("{read} * f{i}");
    }
    let vs = format!("attribute vec4 p;\n{decl}void main() {{\n{write}    gl_Position = p;\n}}\n");
    let fs = format!("precision mediump float;\n{decl}void main() {{\n    gl_FragColor = vec4({read}, 1.0);\n}}\n");
    (vs, fs)
}

#[test]
fn varying_packing_overflows_min_but_fits_desktop() {
    let (vs, fs) = packing_pair();
    // Each shader alone is fine for ANGLE.
    assert!(translate(Stage::Vertex, "pack.vert", &vs, &Tier::min(), &[]).is_ok());
    assert!(translate(Stage::Fragment, "pack.frag", &fs, &Tier::min(), &[]).is_ok());
    let e = check_link("pack.vert", &vs, "pack.frag", &fs, &Tier::min(), &[]).unwrap_err();
    assert_eq!(e.rule.id, "varying-packing");
    assert_eq!(e.variable.as_deref(), Some("t2"));
    assert_eq!(e.limit, Some(("MAX_VARYING_VECTORS", 8)));
    assert_eq!(e.files, ["pack.vert", "pack.frag"]);
    let msg = e.to_string();
    assert!(
        msg.contains("tier min") && msg.contains(&format!("[rule: {}]", e.rule)),
        "{msg}"
    );
    let info = check_link("pack.vert", &vs, "pack.frag", &fs, &Tier::desktop(), &[]).unwrap();
    assert_eq!(info.varying_rows, 13);
}

#[test]
fn fragment_varying_missing_in_the_vertex_shader() {
    let fs = "precision mediump float;\nvarying vec2 uv;\nvarying vec3 normal;\nvoid main() {\n    gl_FragColor = vec4(normal * uv.x, 1.0);\n}\n";
    let e = check_link("quad.vert", VS_QUAD, "lit.frag", fs, &Tier::desktop(), &[]).unwrap_err();
    assert_eq!(e.rule.id, "varying-declared");
    assert_eq!(e.variable.as_deref(), Some("normal"));
    let msg = e.to_string();
    assert!(
        msg.starts_with(
            "quad.vert + lit.frag: link: varying 'normal' (vec3) is used by lit.frag (line 3)"
        ),
        "{msg}"
    );
    assert!(msg.contains(&format!("[rule: {}]", e.rule)), "{msg}");
}
