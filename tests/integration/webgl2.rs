//! The webgl2 profile: the same passes on an OpenGL ES 3 context behind the WebGL 2 gate
//! (ANGLE's WebGL 2 validator, the tier's limits), beside gl4 and webgl1 in one run; and what the
//! gate refuses, each with its rule.

use crate::support::run_all;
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
        assert_eq!(
            record.fallback, None,
            "{:?}: {}",
            record.pass, record.params
        );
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
        (2, "in the vertex shader", "triangles_per_patch"),
        (3, "compute pass", "lattice_triangles_per_patch"),
    ] {
        let web = &summary.profiles[k];
        let tess = web
            .passes
            .iter()
            .find(|r| r.pass == PassId::Tessellate)
            .expect("a tessellate record");
        assert!(tess.fallback.as_deref().unwrap().contains(path), "{tess:?}");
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
    let out = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args([
            "tess",
            "--profile",
            "all",
            "--scene",
            "blob",
            "--level",
            "2",
            "--size",
            "160x90",
            "--frames",
            "1",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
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
