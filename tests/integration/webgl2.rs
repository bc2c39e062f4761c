//! The webgl2 profile: the same passes on an OpenGL ES 3 context behind the WebGL 2 gate
//! (ANGLE's WebGL 2 validator, the tier's limits), beside gl4 and webgl1 in one run; and what the
//! gate refuses, each with its rule.

use crate::support::run_all;
use portloss::passes::port::PortChange;
use portloss::passes::PassId;
use portloss::render::{ColorFormat, ShaderSource};
use portloss::rig::{Rig, Under};
use portloss::scene::AoMethod;
use portloss::webgl2::Webgl2Tier;
use std::process::Command;

/// HBAO+ under webgl2 (and webgpu) against gl4's, after the blur, on `hall` at 640x360: the
/// issue's bound. Measured here (Mesa 22.3 llvmpipe): webgl2 (ES 3.2 context) FLIP 0.0000, the AO
/// images equal to the bit (gl4's shaders as GLSL ES 3.00, gl4's texture-array path); webgpu
/// (naga's GLSL of the WGSL passes on the 4.5 context) FLIP mean 0.000035, p99 0.00059.
const HBAO_PLUS_FLIP_VS_GL4: f64 = 0.01;

#[test]
fn hbao_plus_under_webgl2_matches_gl4_on_hall_in_a_run_of_every_profile() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let summary = run_all("hall", (640, 360), &["--ao", "hbao+"], &out);
    let labels: Vec<String> = summary.profiles.iter().map(|p| p.under.label()).collect();
    assert_eq!(
        labels,
        [
            "gl4",
            "webgl1 (desktop)",
            "webgl2 (desktop)",
            "webgpu (default)"
        ]
    );
    let webgl2 = &summary.profiles[2];
    assert!(webgl2.context.contains("OpenGL ES 3"), "{}", webgl2.context);

    let vs_gl4 = summary.ao[2][0]
        .vs_gl4
        .as_ref()
        .expect("webgl2 hbao+ against gl4");
    println!(
        "webgl2 hbao+ vs gl4: FLIP mean {:.6}, p99 {:.6}, PSNR {:?}",
        vs_gl4.flip_mean, vs_gl4.flip_p99, vs_gl4.psnr_db
    );
    assert!(
        vs_gl4.flip_mean <= HBAO_PLUS_FLIP_VS_GL4,
        "FLIP {}",
        vs_gl4.flip_mean
    );
    let webgpu = summary.ao[3][0]
        .vs_gl4
        .as_ref()
        .expect("webgpu hbao+ against gl4");
    println!(
        "webgpu hbao+ vs gl4: FLIP mean {:.6}, p99 {:.6}, PSNR {:?}",
        webgpu.flip_mean, webgpu.flip_p99, webgpu.psnr_db
    );
    assert!(
        webgpu.flip_mean <= HBAO_PLUS_FLIP_VS_GL4,
        "FLIP {}",
        webgpu.flip_mean
    );
    // What WebGL 2 has, used: the texture-array HBAO+ and gl4's single-channel float targets, so
    // none of webgl1's fallbacks; only the tessellation (none in hall) would fall back.
    let hbao_plus = &webgl2.ao[0];
    assert_eq!(hbao_plus.method, AoMethod::HbaoPlus);
    for record in &hbao_plus.passes {
        assert_eq!(record.fallbacks, [], "{:?}: {}", record.pass, record.params);
    }
    assert!(hbao_plus.passes.iter().any(|r| r.pass == PassId::HbaoPlus));

    // run.json: each profile against gl4, with its own heat maps; the verdict a column per profile.
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let compared: Vec<&str> = record["differences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["compared"].as_str().unwrap())
        .collect();
    assert_eq!(compared, ["webgl1", "webgl2", "webgpu"]);
    assert_eq!(
        record["differences"][1]["heat_map"],
        "diff/webgl2/final-heat.png"
    );
    assert!(out.join("diff/webgl2/final-heat.png").is_file());
    assert_eq!(record["profiles"][2]["webgl2_tier"]["name"], "desktop");
    assert_eq!(record["profiles"][3]["webgpu_tier"]["name"], "default");
    assert!(out.join("diff/webgpu/final-heat.png").is_file());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for column in [
        "<th>webgl1 ms</th>",
        "<th>webgl2 ms</th>",
        "<th>webgl2 / gl4</th>",
        "<th>webgpu ms</th>",
        "<th>webgpu / gl4</th>",
    ] {
        assert!(html.contains(column), "verdict lacks {column}");
    }
}

/// The rule id a refusal cites.
fn rule_of(e: &anyhow::Error) -> String {
    let text = format!("{e:#}");
    let at = text
        .find("[rule: ")
        .unwrap_or_else(|| panic!("no rule in: {text}"));
    text[at + 7..].split(' ').next().unwrap().to_string()
}

#[test]
fn the_webgl2_gate_refuses_what_webgl2_lacks_with_the_rule() {
    // The WebGL 2 minimums have no float colour buffers.
    let mut min = Rig::open_one(Under::Webgl2(Webgl2Tier::min())).unwrap();
    let e = min
        .gpu()
        .create_target(64, 64, &[ColorFormat::R32F], false)
        .unwrap_err();
    assert_eq!(rule_of(&e), "webgl2-float-render-target", "{e:#}");
    assert!(min
        .gpu()
        .create_target(64, 64, &[ColorFormat::Rgba8], false)
        .is_ok());
    let e = min
        .gpu()
        .create_target(4096, 64, &[ColorFormat::Rgba8], false)
        .unwrap_err();
    assert_eq!(rule_of(&e), "webgl2-limit", "{e:#}");

    let mut desktop = Rig::open_one(Under::Webgl2(Webgl2Tier::desktop())).unwrap();
    let gpu = desktop.gpu();
    let e = gpu.tess_program(Default::default()).unwrap_err();
    assert_eq!(rule_of(&e), "webgl2-no-tessellation", "{e:#}");
    // Nine layers in one draw: the tier has 8 draw buffers.
    let array = gpu
        .create_texture_array(16, 16, 16, ColorFormat::R32F)
        .unwrap();
    let e = gpu.create_layer_target(&array, 0, 9).unwrap_err();
    assert_eq!(rule_of(&e), "webgl2-limit", "{e:#}");
    assert!(gpu.create_layer_target(&array, 0, 8).is_ok());
    // A GLSL 4.50 construct in an ES 3.00 source: ANGLE's WebGL 2 validator names the line.
    let source = |text: &str, label: &str| ShaderSource::expand(label, text, &|_, _| None).unwrap();
    let vs = source(
        "#version 300 es\nvoid main() { gl_Position = vec4(0.0); }\n",
        "v.vert",
    );
    let fs = source(
        "#version 300 es\nprecision highp float;\nout vec4 o;\nvoid main() {\n  float x = 1;\n  o = vec4(x);\n}\n",
        "f.frag",
    );
    let e = gpu.link_program(&vs, &fs, &[]).unwrap_err();
    let text = format!("{e:#}");
    assert!(text.contains("f.frag:5:"), "{text}");
    assert_eq!(rule_of(&e), "webgl2-shader", "{text}");
}

#[test]
fn check_profile_webgl2_validates_glsl_es_300_files() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let ok = write(
        "ok.frag",
        "#version 300 es\nprecision highp float;\nprecision highp sampler2DArray;\n\
         uniform sampler2DArray a;\nout vec4 o;\nvoid main() { o = texelFetch(a, ivec3(0), 0); }\n",
    );
    let bad = write(
        "bad.frag",
        "#version 300 es\nprecision highp float;\nout vec4 o;\nvoid main() {\n  float x = 1;\n  o = vec4(x);\n}\n",
    );
    let tesc = write(
        "p.tesc",
        "#version 450 core\nlayout(vertices = 3) out;\nvoid main() {}\n",
    );
    let out = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args(["check", "--profile", "webgl2"])
        .args([&ok, &bad, &tesc])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 3, "{stdout}");
    assert!(
        lines[0].ends_with("ok.frag: ok (fragment, webgl2 tier min)"),
        "{}",
        lines[0]
    );
    assert!(
        lines[1].contains("bad.frag: rejected: line 5:"),
        "{}",
        lines[1]
    );
    assert!(lines[1].contains("[rule: webgl2-shader"), "{}", lines[1]);
    assert!(
        lines[2].contains("[rule: webgl2-no-tessellation"),
        "{}",
        lines[2]
    );
    // The same ES 3.00 file is not a WebGL 1 shader.
    let out = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .arg("check")
        .arg(&ok)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("[rule: glsl-version"), "{stdout}");
}

/// The driver fact the webgl2 figures rest on, measured on this machine's Mesa 22.3: an ES 3.00
/// `out` written inside an `if` keeps fp32 into an RGBA32F target (webgl1's `gl_FragColor`
/// written there is stored at fp16: docs/DESIGN.md §1, tests/integration/webgl1/precision.rs), so
/// webgl2 runs gl4's shaders, early returns included, at gl4's precision.
#[test]
fn a_branch_written_es300_output_keeps_fp32_on_this_driver() {
    let mut rig = Rig::open_one(Under::Webgl2(Webgl2Tier::desktop())).unwrap();
    let gpu = rig.gpu();
    let source = |text: &str, label: &str| ShaderSource::expand(label, text, &|_, _| None).unwrap();
    let vs = source(
        "#version 300 es\nvoid main() {\n  vec2 c = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);\n  gl_Position = vec4(c, 0.0, 1.0);\n}\n",
        "probe.vert",
    );
    let fs = source(
        "#version 300 es\nprecision highp float;\nuniform float uValue;\nout vec4 o;\n\
         void main() {\n  if (uValue > 0.0) {\n    o = vec4(uValue);\n    return;\n  }\n  o = vec4(0.0);\n}\n",
        "probe.frag",
    );
    let program = gpu.link_program(&vs, &fs, &[]).unwrap();
    let target = gpu
        .create_target(4, 4, &[ColorFormat::RgbaF32], false)
        .unwrap();
    gpu.bind_target(&target).unwrap();
    gpu.use_program(&program);
    gpu.set_uniform(
        &program,
        "uValue",
        portloss::render::Uniform::Float(37.123455),
    )
    .unwrap();
    gpu.draw_fullscreen().unwrap();
    let texels = gpu.read_rgba_f32(&target).unwrap();
    // fp16 would read 37.125.
    assert_eq!(texels[0], 37.123455f32, "{:?}", &texels[..4]);
}

/// `sweep --webgl2-tier desktop` adds webgl2 rows beside gl4's and webgl1's, each on its own
/// Pareto front, with its port loss against gl4's row of the same parameters.
#[test]
fn sweep_adds_webgl2_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args([
            "sweep",
            "--ao",
            "hbao+",
            "--scene",
            "hall",
            "--size",
            "160x90",
            "--webgl2-tier",
            "desktop",
            "--no-truth",
            "--frames",
            "1",
            "--warmup",
            "0",
            "--quiet",
            "--out",
        ])
        .arg(dir.path().join("s"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s/sweep.json")).unwrap())
            .unwrap();
    let rows = rows["rows"].as_array().unwrap();
    let of = |p: &str| {
        rows.iter()
            .filter(|r| r["profile"] == p)
            .collect::<Vec<_>>()
    };
    assert_eq!(
        (of("gl4").len(), of("webgl1").len(), of("webgl2").len()),
        (4, 4, 4)
    );
    for r in of("webgl2") {
        assert_eq!(r["tier"], "desktop", "{r}");
        assert_eq!(r["flip_vs_gl4"].as_f64(), Some(0.0), "{r}");
    }
}

/// webgl2 tessellates in the vertex shader (glsl_gl4/pn_lattice.vert, instanced a patch), webgpu
/// in a WGSL compute pass, webgl1 on the CPU, all on the lattice of L splits of the same
/// original PN patch: their G-buffers agree to rounding. Measured on the blob at L3, 320x180
/// (Mesa 22.3 llvmpipe), against webgl1's: webgl2 normals mean 6.3e-4° (max 0.034°), depth max
/// 6.3e-7 relative; webgpu normals mean 4.3e-4° (max 0.028°), depth max 2.5e-6 (its raster is
/// flipped: WebGPU's rows run top-down); coverage identical. A lattice point on a patch edge is
/// evaluated by each of its patches on the GPU and once on the CPU, so a silhouette pixel may
/// fall on either side (the coverage bound).
const LATTICE_NORMAL_MEAN_DEG: f64 = 1e-3;
const LATTICE_DEPTH_MAX_REL: f64 = 1e-5;
const LATTICE_COVERAGE_PX: usize = 4;

#[test]
fn the_webgl2_and_webgpu_lattices_draw_webgl1s_cpu_lattice() {
    let dir = tempfile::tempdir().unwrap();
    let summary = run_all(
        "blob",
        (320, 180),
        &["--tess", "3"],
        &dir.path().join("out"),
    );
    let webgl1 = &summary.profiles[1];
    for (k, path, triangles) in [
        (
            2,
            PortChange::TessellationInVertexShader,
            "triangles_per_patch",
        ),
        (
            3,
            PortChange::TessellationInComputePass,
            "lattice_triangles_per_patch",
        ),
    ] {
        let web = &summary.profiles[k];
        let tess = web
            .passes
            .iter()
            .find(|r| r.pass == PassId::Tessellate)
            .expect("a tessellate record");
        let kinds: Vec<PortChange> = tess.fallbacks.iter().map(|f| f.kind).collect();
        assert_eq!(kinds, [path], "{tess:?}");
        assert_eq!(tess.params[triangles], 64, "{tess:?}");
        let d = portloss::passes::geometry::compare(&webgl1.gbuffer, &web.gbuffer);
        println!(
            "{} lattice vs webgl1 CPU lattice, blob L3: {d:?}",
            web.under.label()
        );
        assert!(d.normal_mean_deg <= LATTICE_NORMAL_MEAN_DEG, "{d:?}");
        assert!(d.depth_max_rel <= LATTICE_DEPTH_MAX_REL, "{d:?}");
        assert!(d.coverage_mismatch <= LATTICE_COVERAGE_PX, "{d:?}");
    }
}

/// `tess --profile all`: webgl2's rows are its vertex-shader lattice, the same triangles as
/// webgl1's CPU one-shot at each level, so the same error against the exact surface; and what
/// its vertex shader evaluated, captured by transform feedback, agrees with the CPU PN module
/// (bounds of tests/integration/tess/vs.rs; measured at L2: 2.9e-8 of the diagonal, 0.0000°).
#[test]
fn tess_gives_webgl2_rows_on_the_lattice() {
    let rows = crate::support::tess_blob_rows("all");
    let row = |p: &str| {
        rows.as_array()
            .unwrap()
            .iter()
            .find(|r| r["profile"] == p)
            .unwrap_or_else(|| panic!("no {p} row in {rows}"))
            .clone()
    };
    let (w1, w2) = (row("webgl1"), row("webgl2"));
    assert_eq!(w2["mode"], "vertex-shader (instanced)");
    assert_eq!(w2["tier"], "desktop");
    assert_eq!(w2["triangles"], w1["triangles"]);
    assert_eq!(w2["err_max_rel"], w1["err_max_rel"]);
    assert!(w2["draw_ms"].as_f64().unwrap() > 0.0);
    assert!(w2["agree_pos_max_rel"].as_f64().unwrap() < 1e-6, "{w2}");
    assert!(w2["agree_normal_max_deg"].as_f64().unwrap() < 1e-3, "{w2}");
}

/// The flags that give Chromium a WebGL 2 context headless here: ANGLE on SwiftShader.
const WEBGL2_FLAGS: [&str; 2] = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"];

/// The page for [`every_webgl2_program_compiles_and_links_in_chromiums_webgl2`]: each shader
/// through `compileShader`, each program through `linkProgram`, on a `webgl2` context; every
/// failure with its info log.
const PROGRAMS_SCRIPT: &str = r#"
(() => {
  const r = {compiled: 0, linked: 0, errors: []};
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) throw new Error('no WebGL 2 context');
    const shaders = {};
    for (const [label, source] of Object.entries(DATA.shaders)) {
      const s = gl.createShader(label.endsWith('.vert') ? gl.VERTEX_SHADER : gl.FRAGMENT_SHADER);
      gl.shaderSource(s, source);
      gl.compileShader(s);
      if (gl.getShaderParameter(s, gl.COMPILE_STATUS)) r.compiled++;
      else r.errors.push(`${label}: ${gl.getShaderInfoLog(s)}`);
      shaders[label] = s;
    }
    for (const [vertex, fragment] of DATA.programs) {
      const p = gl.createProgram();
      gl.attachShader(p, shaders[vertex]);
      gl.attachShader(p, shaders[fragment]);
      gl.linkProgram(p);
      if (gl.getProgramParameter(p, gl.LINK_STATUS)) r.linked++;
      else r.errors.push(`${vertex} + ${fragment}: ${gl.getProgramInfoLog(p)}`);
    }
  } catch (e) { r.errors.push(String(e)); }
  console.log('PORTLOSS_RESULT ' + JSON.stringify(r));
})();
"#;

/// Every webgl2 entry file, as portloss gives it to the driver (gl4's source as GLSL ES 3.00
/// with the webgl2 header), compiles in Chromium's WebGL 2, and every pass's program links: the
/// sources are a WebGL 2 page's, not only ANGLE-in-portloss's. Measured here (Chromium 156,
/// ANGLE on SwiftShader): 15 shaders compiled, 13 programs linked, no message.
#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn every_webgl2_program_compiles_and_links_in_chromiums_webgl2() {
    let shaders = crate::support::entry_sources(portloss::profile::ProfileKind::Webgl2);
    let fragments = [
        "shade.frag",
        "linearize.frag",
        "ssao.frag",
        "hbao.frag",
        "hbao_deinterleave.frag",
        "hbao_layer.frag",
        "hbao_reinterleave.frag",
        "blur.frag",
        "composite.frag",
        "slice_ids.frag",
        "slice_check.frag",
    ];
    let mut programs = vec![
        ("geometry.vert", "geometry.frag"),
        ("pn_lattice.vert", "geometry.frag"),
    ];
    programs.extend(fragments.iter().map(|f| ("fullscreen.vert", *f)));
    for (v, f) in &programs {
        assert!(
            shaders.contains_key(*v) && shaders.contains_key(*f),
            "{v} + {f}"
        );
    }
    let data = serde_json::json!({"shaders": shaders, "programs": programs});
    let result = crate::support::browser_page::script_result(
        &format!("const DATA = {data};\n{PROGRAMS_SCRIPT}"),
        &WEBGL2_FLAGS,
    );
    println!("Chromium WebGL 2, portloss's webgl2 sources: {result}");
    assert_eq!(result["errors"], serde_json::json!([]), "{result}");
    assert_eq!(result["compiled"], shaders.len() as u64, "{result}");
    assert_eq!(result["linked"], programs.len() as u64, "{result}");
}

/// What the AO pages below share, on a `webgl2` context with EXT_color_buffer_float: a program
/// from two sources, uniforms set by name (a number array of 1, 2 or 4 floats), R32F/RGBA32F
/// textures and arrays (NEAREST: the passes use texelFetch; a float texture is not filterable
/// in WebGL 2 core), a framebuffer on texture layers, and an R32F read-back compared with
/// portloss's image (`compareAo`, tests/support).
const GL_LIBRARY: &str = r#"
const gl = document.createElement('canvas').getContext('webgl2');
if (!gl) throw new Error('no WebGL 2 context');
if (!gl.getExtension('EXT_color_buffer_float')) throw new Error('no EXT_color_buffer_float');
function program(vertex, fragment) {
  const p = gl.createProgram();
  for (const [type, source] of [[gl.VERTEX_SHADER, vertex], [gl.FRAGMENT_SHADER, fragment]]) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    gl.attachShader(p, s);
  }
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
  gl.useProgram(p);
  return p;
}
// Uniforms a program declares but does not use have no location (GLSL ES 3.00 § 4.3.5): listed
// in `inactive`, reported with the result.
const inactive = [];
function uniforms(p, values) {
  for (const [name, v] of Object.entries(values)) {
    const at = gl.getUniformLocation(p, name);
    if (at === null) { inactive.push(name); continue; }
    if (v.length === 4) gl.uniform4fv(at, v);
    else if (v.length === 2) gl.uniform2fv(at, v);
    else gl.uniform1f(at, v[0]);
  }
}
function sampler(p, name, unit) {
  const at = gl.getUniformLocation(p, name);
  if (at === null) throw new Error(`no sampler ${name}`);
  gl.uniform1i(at, unit);
}
function nearest(target) {
  for (const k of [gl.TEXTURE_MIN_FILTER, gl.TEXTURE_MAG_FILTER])
    gl.texParameteri(target, k, gl.NEAREST);
  for (const k of [gl.TEXTURE_WRAP_S, gl.TEXTURE_WRAP_T])
    gl.texParameteri(target, k, gl.CLAMP_TO_EDGE);
}
function texture(unit, width, height, channels, data) {
  const t = gl.createTexture();
  gl.activeTexture(gl.TEXTURE0 + unit);
  gl.bindTexture(gl.TEXTURE_2D, t);
  const [internal, format] = channels === 4 ? [gl.RGBA32F, gl.RGBA] : [gl.R32F, gl.RED];
  gl.texImage2D(gl.TEXTURE_2D, 0, internal, width, height, 0, format, gl.FLOAT,
    data === null ? null : new Float32Array(data));
  nearest(gl.TEXTURE_2D);
  return t;
}
function r32fArray(unit, width, height, layers) {
  const t = gl.createTexture();
  gl.activeTexture(gl.TEXTURE0 + unit);
  gl.bindTexture(gl.TEXTURE_2D_ARRAY, t);
  gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, gl.R32F, width, height, layers);
  nearest(gl.TEXTURE_2D_ARRAY);
  return t;
}
// A framebuffer on `attach`: a 2D texture, or [array, first layer, count] (a layer an attachment).
function framebuffer(attach) {
  const fb = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
  if (Array.isArray(attach)) {
    const [array, first, count] = attach;
    const buffers = [];
    for (let i = 0; i < count; i++) {
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0 + i, array, 0, first + i);
      buffers.push(gl.COLOR_ATTACHMENT0 + i);
    }
    gl.drawBuffers(buffers);
  } else {
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, attach, 0);
  }
  if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE)
    throw new Error('an incomplete framebuffer');
  return fb;
}
// Channel 0 of the bound R32F framebuffer against `expected`: the statistics of the difference.
function compare(w, h, expected) {
  const rgba = new Float32Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.FLOAT, rgba);
  const error = gl.getError();
  if (error !== gl.NO_ERROR) throw new Error(`getError ${error}`);
  return Object.assign({inactive}, compareAo(rgba, expected, 4));
}
"#;

/// One full-screen pass (SSAO, HBAO): its inputs as textures on units in the order given, its
/// uniforms, drawn into an R32F target.
const PASS_SCRIPT: &str = r#"
const [w, h] = [DATA.width, DATA.height];
const p = program(DATA.vertex, DATA.fragment);
DATA.textures.forEach((t, unit) => {
  texture(unit, t.width, t.height, t.channels, t.data);
  sampler(p, t.name, unit);
});
uniforms(p, DATA.uniforms);
framebuffer(texture(DATA.textures.length, w, h, 1, null));
gl.viewport(0, 0, w, h);
gl.drawArrays(gl.TRIANGLES, 0, 3);
return compare(w, h, DATA.expected);
"#;

/// HBAO+ as portloss's webgl2 runs it: the depth deinterleaved into a 16-layer R32F array by two
/// draws of 8 targets (`framebufferTextureLayer` per attachment), AO on each slice into a layer
/// of a second array (16 draws), the reinterleave into a full-resolution R32F target.
const HBAO_PLUS_SCRIPT: &str = r#"
const [w, h, qw, qh] = [DATA.width, DATA.height, DATA.quarter[0], DATA.quarter[1]];
texture(0, w, h, 1, DATA.depth);
const slices = r32fArray(1, qw, qh, 16);
const results = r32fArray(2, qw, qh, 16);
const de = program(DATA.vertex, DATA.deinterleave);
sampler(de, 'uDepth', 0);
gl.viewport(0, 0, qw, qh);
for (const first of [0, 8]) {
  framebuffer([slices, first, 8]);
  uniforms(de, {uSize: DATA.size, uFirstSlice: [first]});
  gl.drawArrays(gl.TRIANGLES, 0, 3);
}
const layer = program(DATA.vertex, DATA.layer);
sampler(layer, 'uSliceDepth', 1);
sampler(layer, 'uDepth', 0);
uniforms(layer, DATA.horizon);
DATA.slices.forEach((s, k) => {
  framebuffer([results, k, 1]);
  uniforms(layer, {uLayer: [k], uJitter: s.jitter, uOffset: s.offset});
  gl.drawArrays(gl.TRIANGLES, 0, 3);
});
const re = program(DATA.vertex, DATA.reinterleave);
sampler(re, 'uResults', 2);
uniforms(re, {uQuarterSize: DATA.horizon.uQuarterSize, uFirstSlice: [0], uSize: DATA.size});
framebuffer(texture(3, w, h, 1, null));
gl.viewport(0, 0, w, h);
gl.drawArrays(gl.TRIANGLES, 0, 3);
return compare(w, h, DATA.expected);
"#;

/// A page that runs [`GL_LIBRARY`] and `body` on `data` and logs the body's result (or the error
/// that stopped it).
fn in_chromiums_webgl2(body: &str, data: &serde_json::Value) -> serde_json::Value {
    use crate::support::browser_page::{script_result, COMPARE_JS};
    script_result(
        &format!(
            "const DATA = {data};\n{COMPARE_JS}\nlet r;\ntry {{ r = (() => {{\n{GL_LIBRARY}\n\
             {body}\n}})(); }} catch (e) {{ r = {{error: String(e)}}; }}\n\
             console.log('PORTLOSS_RESULT ' + JSON.stringify(r));"
        ),
        &WEBGL2_FLAGS,
    )
}

/// The raw AO image of a real browser's WebGL 2 against portloss's webgl2 profile: the same
/// GLSL ES 3.00, the same inputs and (HBAO+) the same texture-array passes, ANGLE on
/// SwiftShader against Mesa's ES 3.2 on llvmpipe. Measured here (Chromium 156, hall at 320x180,
/// the default parameters): SSAO all 57 600 pixels equal to the bit; HBAO 34 397 differ, by
/// 2.6e-5 on average, 20 by more than 1e-3, 5 by more than 0.01, the largest by 0.30 (cos, sin
/// and atan differ in their last bits on the two, and a sample at the angle bias flips); HBAO+
/// 33 999 differ, by 1.8e-5 on average, 5 by more than 1e-3, 2 by more than 0.01, the largest
/// by 0.11. The bounds: [`crate::support::browser_page::assert_browser_ao_agrees`].
#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_ao_passes_in_chromiums_webgl2_give_portloss_webgl2_images() {
    use portloss::passes::ao::hbao::{horizon_defines, horizon_uniforms};
    use portloss::passes::ao::hbao_plus::{slice_offset, SLICES};
    use portloss::profile::ProfileKind;
    use portloss::render::{shaders, Uniform};
    use serde_json::{json, Value};
    let case = crate::support::ao::BrowserAo::hall();
    let ((w, h), params, tables, view) = (case.size, &case.params, &case.tables, &case.view);
    let table = |name: &str, (tw, th, data): (u32, u32, Vec<f32>)| json!({"name": name, "width": tw, "height": th, "channels": 4, "data": data});
    let source = |file, defines: &[(&str, String)]| {
        shaders::load(ProfileKind::Webgl2, file, defines)
            .unwrap()
            .text
    };
    // portloss reads images back top-down; a GL texture's first row is its bottom one.
    let bottom_up = |values: &[f32], channels: usize| -> Vec<f32> {
        values
            .chunks(w as usize * channels)
            .rev()
            .flatten()
            .copied()
            .collect()
    };
    // The horizon uniforms as the page sets them: name, then 1 or 4 floats.
    let mut horizon = serde_json::Map::new();
    for (name, value) in horizon_uniforms(params, view) {
        let floats = match value {
            Uniform::Vec4(v) => v.to_vec(),
            Uniform::Float(f) => vec![f],
            other => panic!("{name}: {other:?}"),
        };
        horizon.insert(name.to_string(), json!(floats));
    }
    horizon.insert("uSize".to_string(), json!(view.size));
    for method in [AoMethod::Ssao, AoMethod::Hbao, AoMethod::HbaoPlus] {
        let run = case.run(&Under::Webgl2(Webgl2Tier::desktop()), method);
        let depth = bottom_up(&run.depth, 1);
        let depth_texture =
            json!({"name": "uDepth", "width": w, "height": h, "channels": 1, "data": depth});
        let expected = bottom_up(&run.unblurred, 1);
        let vertex = source("fullscreen.vert", &[]);
        let (script, data) = match method {
            AoMethod::Ssao => {
                // The float G-buffer texel: view normal, linear depth.
                let gbuffer: Vec<f32> = run
                    .gbuffer
                    .normals
                    .iter()
                    .zip(&run.gbuffer.depth)
                    .flat_map(|(n, d)| [n.x, n.y, n.z, *d])
                    .collect();
                let textures = [
                    depth_texture,
                    json!({"name": "uNormals", "width": w, "height": h, "channels": 4,
                        "data": bottom_up(&gbuffer, 4)}),
                    table("uKernel", tables.kernel_f32()),
                    table("uNoise", tables.noise_f32()),
                ];
                let uniforms = json!({"uSize": view.size, "uProjInfo": view.proj_info,
                    "uParams": [params.radius, params.ssao_bias_px, params.intensity, view.far]});
                let samples = [("SAMPLES", params.ssao_samples.to_string())];
                let fragment = source("ssao.frag", &samples);
                (
                    PASS_SCRIPT,
                    json!({"width": w, "height": h, "textures": textures, "uniforms": uniforms,
                        "vertex": vertex, "fragment": fragment, "expected": expected}),
                )
            }
            AoMethod::Hbao => {
                let textures = [depth_texture, table("uJitter", tables.jitter_f32())];
                let fragment = source("hbao.frag", &horizon_defines(params, false));
                (
                    PASS_SCRIPT,
                    json!({"width": w, "height": h, "textures": textures, "uniforms": horizon,
                        "vertex": vertex, "fragment": fragment, "expected": expected}),
                )
            }
            AoMethod::HbaoPlus => {
                let (qw, qh) = (w.div_ceil(4), h.div_ceil(4));
                let quarter = [qw as f32, qh as f32, 1.0 / qw as f32, 1.0 / qh as f32];
                let mut layer_uniforms = horizon.clone();
                layer_uniforms.insert("uQuarterSize".to_string(), json!(quarter));
                let slices: Vec<Value> = (0..SLICES)
                    .map(|k| {
                        let j = tables.hbao_jitter[k as usize];
                        let (ox, oy) = slice_offset(k);
                        json!({"jitter": [j[0], j[1], j[2], 0.0],
                            "offset": [ox as f32, oy as f32]})
                    })
                    .collect();
                (
                    HBAO_PLUS_SCRIPT,
                    json!({"width": w, "height": h, "quarter": [qw, qh], "size": view.size,
                        "depth": depth, "horizon": layer_uniforms, "slices": slices,
                        "vertex": vertex,
                        "deinterleave": source("hbao_deinterleave.frag", &[]),
                        "layer": source("hbao_layer.frag", &horizon_defines(params, true)),
                        "reinterleave": source("hbao_reinterleave.frag", &[]),
                        "expected": expected}),
                )
            }
        };
        let result = in_chromiums_webgl2(script, &data);
        println!("Chromium WebGL 2 vs portloss webgl2, raw {method}, hall {w}x{h}: {result}");
        crate::support::browser_page::assert_browser_ao_agrees(method, &result, w * h);
    }
}
