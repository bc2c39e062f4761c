//! The shared GLSL library (`glsl_shared/`) on both profiles: every library file compiles in
//! both dialects, and a compile error inside a library function is reported with the library
//! file and its line, through ANGLE (webgl1) and through the gl4 driver; link checks name
//! original lines too. (`portloss check` is tested in tests/cli.rs.)

use portloss::context::{GlContext, Headless};
use portloss::profile::{ProfileKind, Tier};
use portloss::render::native::NativeGpu;
use portloss::render::webgl1::Webgl1Gpu;
use portloss::render::{Gpu, ShaderSource, FULLSCREEN_ATTRIBUTES};
use portloss::shaders::{self, entries, library_files, load, standalone, WEBGL2_HEADER_LABEL};
use portloss::webgl1::angle::{self, ShaderError, Stage};
use portloss::webgl1::link::LinkError;

fn context(profile: ProfileKind) -> GlContext {
    let ctx = Headless::open().unwrap().create(profile).unwrap();
    ctx.make_current().unwrap();
    ctx
}

fn fullscreen(profile: ProfileKind) -> ShaderSource {
    shaders::load(profile, "fullscreen.vert", &[]).unwrap()
}

#[test]
fn every_library_file_compiles_in_both_dialects() {
    let ctx = context(ProfileKind::Gl4);
    let mut gl4 = NativeGpu::new(ctx.gl.clone()).unwrap();
    let vs = fullscreen(ProfileKind::Gl4);
    for (name, label, _) in library_files() {
        let fs = standalone(ProfileKind::Gl4, name).unwrap();
        let p = gl4
            .link_program(&vs, &fs, &[])
            .unwrap_or_else(|e| panic!("gl4: {label}: {e:#}"));
        gl4.delete_program(p);
    }
    drop(ctx);
    for tier in [Tier::desktop(), Tier::min()] {
        let ctx = context(ProfileKind::Webgl1);
        let mut webgl1 = Webgl1Gpu::new(ctx.gl.clone(), tier.clone()).unwrap();
        let vs = fullscreen(ProfileKind::Webgl1);
        for (name, label, _) in library_files() {
            let fs = standalone(ProfileKind::Webgl1, name).unwrap();
            let p = webgl1
                .link_program(&vs, &fs, &FULLSCREEN_ATTRIBUTES)
                .unwrap_or_else(|e| panic!("webgl1/{}: {label}: {e:#}", tier.name));
            webgl1.delete_program(p);
        }
    }
}

/// `file` of `profile` (with `defines`) expanded against the embedded library, except that
/// `glsl_shared/view.glsl` has `viewPos`'s return replaced by a use of an undeclared name.
/// Returns the source and the broken line's number in view.glsl.
fn with_broken_view(
    profile: ProfileKind,
    file: &str,
    defines: &[(&str, String)],
) -> (ShaderSource, u32) {
    let (_, view) = shaders::library("view.glsl").unwrap();
    let target = "    return vec3((uv * proj.xy + proj.zw) * d, -d);";
    let line = view
        .lines()
        .position(|l| l == target)
        .expect("viewPos's return") as u32
        + 1;
    let broken = view.replacen(target, "    return vec3(undeclaredName);", 1);
    let resolve = move |including: &str, name: &str| {
        if name == "view.glsl" {
            Some(("glsl_shared/view.glsl".to_string(), broken.clone()))
        } else {
            shaders::resolve_library(including, name)
        }
    };
    let (label, text) = shaders::source(profile, file).unwrap();
    let source = ShaderSource::expand(label, text, &resolve)
        .unwrap()
        .with_defines(defines);
    (source, line)
}

/// The loop bounds and variants the HBAO pass compiles hbao.frag with.
fn hbao_defines() -> Vec<(&'static str, String)> {
    [
        "PACKED_DEPTH",
        "PACKED_NORMALS",
        "DATA_RGBA8",
        "DIRECTIONS",
        "STEPS",
    ]
    .iter()
    .zip(["0", "0", "0", "8", "4"])
    .map(|(n, v)| (*n, v.to_string()))
    .collect()
}

#[test]
fn a_library_error_names_the_library_file_and_line_through_angle() {
    let (fs, line) = with_broken_view(ProfileKind::Webgl1, "hbao.frag", &hbao_defines());
    // The error is far below line `line` of the expanded source: it comes after the defines,
    // hbao.frag's own lines and the other includes.
    assert!(fs.text.lines().count() as u32 > line + 50);
    let ctx = context(ProfileKind::Webgl1);
    let mut gpu = Webgl1Gpu::new(ctx.gl.clone(), Tier::desktop()).unwrap();
    let e = gpu
        .link_program(
            &fullscreen(ProfileKind::Webgl1),
            &fs,
            &FULLSCREEN_ATTRIBUTES,
        )
        .unwrap_err();
    let shader = e.downcast_ref::<ShaderError>().expect("a ShaderError");
    assert_eq!(shader.file, "glsl_shared/view.glsl", "{shader}");
    assert_eq!(shader.line, Some(line), "{shader}");
    assert!(shader.message.contains("undeclaredName"), "{shader}");
    assert!(
        shader.log.contains(&format!(
            "ERROR: glsl_shared/view.glsl:{line}: 'undeclaredName'"
        )),
        "the whole log in original lines: {}",
        shader.log
    );
    assert!(!shader.log.contains("ERROR: 0:"), "{}", shader.log);
    assert!(
        format!("{e:#}").starts_with(&format!(
            "glsl_es2/hbao.frag: glsl_shared/view.glsl:{line}: 'undeclaredName'"
        )),
        "{e:#}"
    );
}

#[test]
fn a_library_error_names_the_library_file_and_line_through_the_gl4_driver() {
    let (fs, line) = with_broken_view(ProfileKind::Gl4, "hbao.frag", &hbao_defines());
    let ctx = context(ProfileKind::Gl4);
    let mut gpu = NativeGpu::new(ctx.gl.clone()).unwrap();
    let e = gpu
        .link_program(&fullscreen(ProfileKind::Gl4), &fs, &FULLSCREEN_ATTRIBUTES)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("glsl_gl4/hbao.frag: the driver rejected it:"),
        "{e}"
    );
    let first = e.lines().nth(1).unwrap_or_default();
    assert!(
        first.starts_with(&format!("glsl_shared/view.glsl:{line}("))
            && first.contains("undeclaredName"),
        "Mesa's `0:LINE(COL)` in original lines: {e}"
    );
    assert!(!e.contains("\n0:"), "{e}");
}

#[test]
fn link_checks_name_original_lines() {
    // A varying whose types differ, each declared below an include and the inserted defines.
    let vs = "#version 100\n#include \"packing.glsl\"\nattribute vec2 aCorner;\nvarying vec3 vX;\nvoid main() { vX = vec3(aCorner, 0.0); gl_Position = vec4(aCorner, 0.0, 1.0); }\n";
    let fs = "#version 100\nprecision mediump float;\n#include \"interleave.glsl\"\nvarying vec2 vX;\nvoid main() { gl_FragColor = vec4(vX, 0.0, 1.0); }\n";
    let expand = |label: &str, text: &str| {
        ShaderSource::expand(label, text, &shaders::resolve_library)
            .unwrap()
            .with_defines(&[("N", "1".to_string())])
    };
    let (vs, fs) = (expand("x.vert", vs), expand("x.frag", fs));
    let ctx = context(ProfileKind::Webgl1);
    let mut gpu = Webgl1Gpu::new(ctx.gl.clone(), Tier::desktop()).unwrap();
    let e = gpu
        .link_program(&vs, &fs, &FULLSCREEN_ATTRIBUTES)
        .unwrap_err();
    let link = e.downcast_ref::<LinkError>().expect("a LinkError");
    assert!(
        link.message.contains("x.vert (line 4)") && link.message.contains("x.frag (line 4)"),
        "{}",
        link.message
    );
}

// Every entry and library file through ANGLE's validators, no GL context needed.

#[test]
fn every_library_file_compiles_alone_through_angle() {
    for (name, label, _) in library_files() {
        let expanded = standalone(ProfileKind::Webgl1, name).unwrap();
        if let Err(e) = angle::translate(
            Stage::Fragment,
            label,
            &expanded.text,
            &Tier::desktop(),
            &[],
        ) {
            panic!(
                "{label}: {}\n{}",
                e.in_sources(&expanded.lines),
                expanded.text
            );
        }
    }
}

#[test]
fn every_es2_entry_expands_and_translates_with_its_defaults() {
    let tier = Tier::desktop();
    for (file, label) in entries(ProfileKind::Webgl1) {
        let s = load(ProfileKind::Webgl1, file, &[]).unwrap();
        let stage = Stage::from_path(std::path::Path::new(file)).unwrap();
        if let Err(e) = angle::translate(stage, label, &s.text, &tier, &[]) {
            panic!("{}", e.in_sources(&s.lines));
        }
    }
}

#[test]
fn every_webgl2_entry_and_library_file_passes_angles_webgl2_validation() {
    let tier = portloss::webgl2::Webgl2Tier::desktop();
    let mut checked = 0;
    for (file, _) in entries(ProfileKind::Webgl2) {
        let s = load(ProfileKind::Webgl2, file, &[]).unwrap();
        assert!(
            s.text
                .starts_with("#version 300 es\nprecision highp float;"),
            "{file}"
        );
        let stage = Stage::from_path(std::path::Path::new(file)).unwrap();
        if let Err(e) = portloss::webgl2::validate(stage, &s, &tier) {
            panic!("{e}\n{}", e.log);
        }
        checked += 1;
    }
    // gl4's entries less its three tessellation-program stages.
    assert_eq!(
        checked,
        shaders::entries(ProfileKind::Gl4).count() - shaders::TESSELLATION_FILES.len()
    );
    for (name, _, _) in library_files() {
        let s = standalone(ProfileKind::Webgl2, name).unwrap();
        if let Err(e) = portloss::webgl2::validate(Stage::Fragment, &s, &tier) {
            panic!("{e}\n{}", s.text);
        }
    }
    let e = load(ProfileKind::Webgl2, "pn.tesc", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("has no tessellation stages"), "{e}");
}

#[test]
fn a_webgl2_error_names_the_gl4_file_and_line() {
    let s = load(ProfileKind::Webgl2, "linearize.frag", &[("X", "1".into())]).unwrap();
    // Line 1 #version, line 2 the define, lines 3-6 the header, line 7 is the file's line 2.
    assert_eq!(
        s.lines.origin(2),
        Some((portloss::shaders::include::DEFINES_LABEL, 1))
    );
    assert_eq!(s.lines.origin(3), Some((WEBGL2_HEADER_LABEL, 1)));
    assert_eq!(s.lines.origin(7), Some(("glsl_gl4/linearize.frag", 2)));
}
