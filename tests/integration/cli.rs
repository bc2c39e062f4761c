//! The `portloss` binary as a user types it.

use std::process::Command;

fn portloss() -> Command {
    Command::new(env!("CARGO_BIN_EXE_portloss"))
}

/// `portloss run` with no arguments: the showcase (the PN-tessellated blob on a floor in a wall
/// corner) at its own size, both profiles, the three AO methods, and report.html with a section
/// for each, every AO image measured against the ray-traced truth (traced with an empty cache:
/// cheap at the showcase's size).
#[test]
fn run_with_no_arguments_shows_the_whole_pipeline_against_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let out = portloss()
        .arg("run")
        .current_dir(dir.path())
        .env("XDG_CACHE_HOME", dir.path().join("empty-cache"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}\n{stderr}", out.status);
    assert!(
        stderr.contains("portloss: scene `showcase`"),
        "progress lines on stderr: {stderr}"
    );
    let base = dir.path().join("portloss-out");
    for f in [
        "gl4/final.png",
        "webgl1/final.png",
        "side-by-side.png",
        "run.json",
        "report.html",
        "gl4/ao/ssao.png",
        "webgl1/ao/hbao.png",
        "webgl1/ao/hbao+.png",
    ] {
        assert!(base.join(f).is_file(), "{f} missing");
    }
    let png = image::open(base.join("gl4/final.png")).unwrap();
    assert_eq!(
        (png.width(), png.height()),
        (384, 216),
        "the showcase's size"
    );
    let sbs = image::open(base.join("side-by-side.png")).unwrap();
    assert_eq!(sbs.width(), 3 * 384 + 2 * 4);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("final image webgl1 vs gl4"), "{stdout}");
    assert!(stdout.contains("AO ground truth: "), "{stdout}");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(base.join("run.json")).unwrap()).unwrap();
    let passes: Vec<&str> = record["pass_plan"]["run"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    for pass in [
        "tessellate",
        "geometry",
        "ssao",
        "hbao",
        "hbao+",
        "blur",
        "composite",
    ] {
        assert!(passes.contains(&pass), "{pass} not run: {passes:?}");
    }
    // The planes keep their face normals: PN leaves them flat.
    assert_eq!(record["scene"]["normals"], "procedural_smooth_and_face");
    assert!(
        record["ao_truth"]["summary"].is_object(),
        "{}",
        record["ao_truth"]
    );
    let html = std::fs::read_to_string(base.join("report.html")).unwrap();
    for section in [
        "<h2>Scene showcase (384×216)</h2>",
        "What you are looking at: The whole pipeline",
        "<h4>AO: ssao (blurred, the composite&#39;s input)</h4>",
        "<h4>AO: hbao (blurred, the composite&#39;s input)</h4>",
        "<h4>AO: hbao+ (blurred, the composite&#39;s input)</h4>",
        "<td>tessellate</td>",
        "reference: ray-traced truth",
    ] {
        assert!(html.contains(section), "report.html lacks {section}");
    }
    assert!(!html.contains("no truth in this run"));
}

#[test]
fn check_rejects_a_while_loop_and_names_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("loop.frag");
    std::fs::write(
        &bad,
        "precision mediump float;\nvoid main() {\n    float x = 0.0;\n    while (x < 1.0) { x += 0.25; }\n    gl_FragColor = vec4(x);\n}\n",
    )
    .unwrap();
    let good = dir.path().join("ok.vert");
    std::fs::write(
        &good,
        "attribute vec4 p;\nvoid main() { gl_Position = p; }\n",
    )
    .unwrap();

    let out = portloss()
        .arg("check")
        .arg(&good)
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "one line per file: {stdout}");
    assert!(
        lines[0].contains("ok.vert: ok (vertex, tier min)"),
        "{stdout}"
    );
    assert!(
        lines[1].contains("loop.frag: rejected") && lines[1].contains("line 4"),
        "{stdout}"
    );
    assert!(
        lines[1].contains("[rule: loops-for-only ("),
        "the WebGL rule is named: {stdout}"
    );

    let only_good = portloss().arg("check").arg(&good).output().unwrap();
    assert_eq!(only_good.status.code(), Some(0));
}

#[test]
fn check_expands_includes_and_names_the_included_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    // A library beside the shader with an error in its function at line 3; the shader also
    // includes a file of the embedded library (glsl_shared/horizon.glsl, which needs
    // DIRECTIONS, STEPS, FULL_RES_FIRST_STEP, FIRST_GRID_STEP, depthAt and cellDepthAt).
    std::fs::write(
        dir.path().join("mine.glsl"),
        "// my helper\nfloat twice(float x) {\n    return x * undeclaredScale;\n}\n",
    )
    .unwrap();
    let shader = |include: &str| {
        format!(
            "precision mediump float;\n#define DIRECTIONS 4\n#define STEPS 2\n\
             #define FULL_RES_FIRST_STEP 0\n#define FIRST_GRID_STEP 0\n\
             float depthAt(vec2 p) {{ return 1.0; }}\nfloat cellDepthAt(vec2 c) {{ return 1.0; }}\n\
             #include \"horizon.glsl\"\n#include \"{include}\"\n\
             void main() {{ gl_FragColor = vec4(0.0); }}\n"
        )
    };
    let broken = dir.path().join("broken.frag");
    std::fs::write(&broken, shader("mine.glsl")).unwrap();
    let missing = dir.path().join("missing.frag");
    std::fs::write(&missing, shader("absent.glsl")).unwrap();

    let out = portloss()
        .arg("check")
        .arg(&broken)
        .arg(&missing)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "one line per file: {stdout}");
    let mine = dir.path().join("mine.glsl");
    assert!(
        lines[0].starts_with(&format!(
            "{}: rejected: line 3 of {}: 'undeclaredScale'",
            broken.display(),
            mine.display()
        )),
        "the included file and its line: {stdout}"
    );
    assert_eq!(
        lines[1],
        format!(
            "{}: rejected: {}:9: #include \"absent.glsl\": no such file",
            missing.display(),
            missing.display()
        )
    );

    // An entry that breaks the embedded library's contract (depthAt must return a float): the
    // error is inside glsl_shared/horizon.glsl, and named there.
    let repo = env!("CARGO_MANIFEST_DIR");
    let horizon = std::fs::read_to_string(format!("{repo}/glsl_shared/horizon.glsl")).unwrap();
    let call = horizon
        .lines()
        .position(|l| l.contains("float da = inside(pa, size) ? depthAt(pa) : 0.0;"))
        .expect("minDiff's first depth read")
        + 1;
    let contract = dir.path().join("contract.frag");
    std::fs::write(
        &contract,
        shader("packing.glsl").replace(
            "float depthAt(vec2 p) { return 1.0; }",
            "vec2 depthAt(vec2 p) { return p; }",
        ),
    )
    .unwrap();
    let out = portloss().arg("check").arg(&contract).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.starts_with(&format!(
            "{}: rejected: line {call} of glsl_shared/horizon.glsl: ",
            contract.display()
        )),
        "the embedded library file and its line: {stdout}"
    );

    // The repository's own entry files check clean with their includes.
    let ok = portloss()
        .args(["check", "--tier", "desktop"])
        .arg(format!("{repo}/glsl_es2/hbao.frag"))
        .arg(format!("{repo}/glsl_es2/pn_lattice.vert"))
        .output()
        .unwrap();
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stdout)
    );
}

#[test]
fn check_extension_flag_enables_what_the_shader_needs() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("deriv.frag");
    std::fs::write(
        &f,
        "#extension GL_OES_standard_derivatives : enable\nprecision mediump float;\nvarying vec2 uv;\nvoid main() { gl_FragColor = vec4(dFdx(uv), 0.0, 1.0); }\n",
    )
    .unwrap();
    let without = portloss().arg("check").arg(&f).output().unwrap();
    assert_eq!(
        without.status.code(),
        Some(1),
        "min grants no OES_standard_derivatives"
    );
    let with = portloss()
        .args(["check", "--ext", "OES_standard_derivatives"])
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(
        with.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&with.stdout)
    );
}

#[test]
fn bad_arguments_are_clear_errors_not_panics() {
    let out = portloss()
        .args(["run", "--tier", "ultra"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown tier 'ultra'"));

    let out = portloss()
        .args(["run", "--scene", "/nonexistent/scene.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/scene.toml") && !err.contains("panicked"),
        "{err}"
    );

    let out = portloss()
        .args(["run", "--size", "12xabc"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("'abc' is not a whole number"));
}

#[test]
fn bench_ao_writes_its_table_and_json_and_refuses_zero_rounds() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("bench");
    let out = portloss()
        .args([
            "bench", "ao", "--size", "64x36", "--frames", "1", "--rounds", "1",
        ])
        .args(["--warmup", "0", "--tier", "desktop", "--quiet", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("hbao+/hbao") && stdout.contains("webgl1/gl4"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("bench-ao.json")).unwrap()).unwrap();
    // gl4 and webgl1 desktop, three methods each.
    assert_eq!(json["rows"].as_array().unwrap().len(), 6);

    let out = portloss()
        .args(["bench", "ao", "--rounds", "0", "--out"])
        .arg(dir.path().join("none"))
        .output()
        .unwrap();
    assert_ne!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--rounds") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!dir.path().join("none").exists());
}

/// An octahedron, 8 triangles, no normals (face normals, or rebuilt when tessellated).
const OCTAHEDRON: &str = "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n\
f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";

#[test]
fn an_obj_file_is_a_scene_in_run_and_tess() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("octa.obj");
    std::fs::write(&obj, OCTAHEDRON).unwrap();
    let out_dir = dir.path().join("out");
    let out = portloss()
        .args(["run", "--size", "64x64", "--no-truth", "--quiet", "--scene"])
        .arg(&obj)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["scene"]["name"], "octa");
    assert_eq!(record["scene"]["triangles"], 8);
    assert!(record["scene"]["mesh"]
        .as_str()
        .unwrap()
        .ends_with("octa.obj"));
    // No needs of its own: geometry and shade; the camera frames the mesh, so it is drawn.
    assert_eq!(
        record["pass_plan"]["run"],
        serde_json::json!(["geometry", "shade"])
    );
    let png = image::open(out_dir.join("gl4/final.png"))
        .unwrap()
        .to_rgba8();
    let lit = png.pixels().filter(|p| p[0] > 50).count();
    assert!(lit > 64 * 64 / 20, "{lit} pixels show the mesh");

    // `tess` takes the same file (what `tess --mesh` did) and tessellates it.
    let out = portloss()
        .args([
            "tess",
            "--profile",
            "webgl1",
            "--level",
            "1",
            "--json",
            "--scene",
        ])
        .arg(&obj)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows[0]["triangles"], 8 * 4, "level 1: 4 triangles a patch");
    assert_eq!(rows[0]["tier"], "desktop");
}

#[test]
fn a_broken_obj_names_its_file_and_line_and_other_files_say_what_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("broken.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    let out = portloss()
        .args(["run", "--no-truth", "--scene"])
        .arg(&obj)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("portloss: error: ") && err.contains("broken.obj:4:"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists());

    let txt = dir.path().join("notes.txt");
    std::fs::write(&txt, "a scene?\n").unwrap();
    let out = portloss()
        .args(["run", "--scene"])
        .arg(&txt)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("notes.txt: not a scene")
            && err.contains(".toml")
            && err.contains(".obj")
            && err.contains("showcase, blob, blob-ao, hall"),
        "{err}"
    );
}

#[test]
fn bad_choices_are_clap_errors_with_the_valid_values() {
    let dir = tempfile::tempdir().unwrap();
    for (args, values) in [
        (
            &["run", "--profile", "vulkan"][..],
            "[possible values: gl4, webgl1, webgl2, webgpu, both, all]",
        ),
        (
            &["run", "--ao", "ssao,gtao"][..],
            "[possible values: ssao, hbao, hbao+]",
        ),
        (
            &["sweep", "--ao", "hbao++"][..],
            "[possible values: ssao, hbao, hbao+]",
        ),
        (
            &["tess", "--tess-mode", "adaptive"][..],
            "[possible values: oneshot, recursive, vertex-shader]",
        ),
        (
            &["tess", "--spacing", "odd"][..],
            "[possible values: equal, fractional-odd, fractional-even]",
        ),
    ] {
        let out = portloss()
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("portloss: error: invalid value") && err.contains(values),
            "{args:?}: {err}"
        );
    }
    // Refused before anything was rendered or written.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn bench_is_a_group_whose_subcommands_have_their_own_flags() {
    let out = portloss().arg("bench").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let help = String::from_utf8_lossy(&out.stderr);
    assert!(help.contains("tess") && help.contains("ao"), "{help}");

    // --runs is bench tess's, not bench ao's.
    let out = portloss()
        .args(["bench", "ao", "--runs", "3"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unexpected argument '--runs'"));

    let dir = tempfile::tempdir().unwrap();
    let out = portloss()
        .args([
            "bench", "tess", "--level", "1", "--runs", "1", "--warmup", "0",
        ])
        .arg("--json")
        .arg("--assets")
        .arg(dir.path().join("no-assets"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    // The blob at level 1, single-threaded and on all cores; the missing meshes are skipped
    // with a message.
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert!(rows.iter().all(|r| r["mesh"] == "blob" && r["level"] == 1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("suzanne"));
}

/// `portloss ARGS --json` in `dir`: its stdout parsed as JSON (nothing else may be on it).
fn json_of(dir: &std::path::Path, args: &[&str]) -> serde_json::Value {
    let out = portloss()
        .args(args)
        .arg("--json")
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON ({e})"))
}

#[test]
fn commands_that_print_tables_print_json_with_json() {
    let dir = tempfile::tempdir().unwrap();
    let small = ["--size", "64x36", "--frames", "1", "--warmup", "0"];
    let run = json_of(
        dir.path(),
        &[&["run", "--no-truth", "--quiet"][..], &small[..]].concat(),
    );
    // The record run.json holds, on stdout.
    let written: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("portloss-out/run.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(run, written);
    let sweep = json_of(
        dir.path(),
        &[
            &["sweep", "--ao", "ssao", "--cache-dir", "cache", "--quiet"][..],
            &small[..],
        ]
        .concat(),
    );
    // 4 sample counts under gl4 and webgl1 desktop, each against the truth.
    let rows = sweep.as_array().unwrap();
    assert_eq!(rows.len(), 8, "{sweep}");
    assert!(
        rows.iter().all(|r| r["flip_vs_truth"].is_number()),
        "{sweep}"
    );
    // The run and the sweep merged: a section per scene, the sweep's points in its plot.
    let out = portloss()
        .args(["report", "portloss-out", "portloss-sweep"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let html = std::fs::read_to_string(dir.path().join("portloss-report.html")).unwrap();
    assert!(
        html.contains("<h2>Scene showcase (64×36)</h2>")
            && html.contains("<h2>Scene hall (64×36)</h2>")
    );
    let start = html
        .find("<svg class=\"plot\" id=\"plot-1-sweep-0\"")
        .expect("sweep plot");
    let plot = &html[start..start + html[start..].find("</svg>").unwrap()];
    // 8 points and 2 legend marks.
    assert_eq!(plot.matches("<circle").count(), 8 + 2, "{plot}");
    let bench = json_of(
        dir.path(),
        &[
            "bench", "ao", "--size", "64x36", "--frames", "1", "--rounds", "1", "--warmup", "0",
            "--quiet",
        ],
    );
    // gl4, webgl1 desktop and min, three methods each.
    assert_eq!(bench["rows"].as_array().unwrap().len(), 9, "{bench}");
}

/// `check` takes WGSL beside GLSL: naga's validation with WebGPU's baseline, one line a file,
/// an error with its line, column and rule, exit 1 when any file is refused.
#[test]
fn check_validates_wgsl_files_naming_line_column_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let ok = dir.path().join("ok.wgsl");
    std::fs::write(
        &ok,
        "@fragment fn fs() -> @location(0) vec4f {\n    return vec4f(1.0);\n}\n",
    )
    .unwrap();
    let bad = dir.path().join("bad.wgsl");
    std::fs::write(
        &bad,
        "@fragment fn fs() -> @location(0) vec4f {\n    return vec4f(x, 0.0, 0.0, 1.0);\n}\n",
    )
    .unwrap();
    let out = portloss().arg("check").arg(&ok).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        format!("{}: ok (wgsl, WebGPU baseline: fragment fs)", ok.display())
    );
    let out = portloss().arg("check").arg(&ok).arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout.lines().nth(1).unwrap();
    assert!(
        line.starts_with(&format!("{}: rejected: line 2, column 18: ", bad.display()))
            && line.contains("`x`")
            && line.contains("[rule: WGSL"),
        "{stdout}"
    );
}
