//! `run --trace` and `browser-check`: the trace of a run is complete (every pass marked with its
//! outputs and the emulator's read-back, every blob and source there, sources as a page submits
//! them), and replayed in headless Chromium it agrees with the emulator, with every WebGL error
//! named by call index and name, and hostile trace contents reported, not obeyed; so for the
//! webgl1 profile's traces (a WebGL 1 context) and the webgl2 profile's (a WebGL 2 context).
//!
//! The tests that start Chromium are compiled as ignored, with the reason, where build.rs found
//! no Chromium (`cfg(portloss_no_chromium)`; `bash scripts/setup.sh` installs it).

use portloss::browser::chromium::{Backend, Chromium};
use portloss::browser::server::{Event, Server};
use portloss::browser::{
    check, Browser, BrowserOptions, CheckReport, Outcome, FLIP_MEAN_BAR, SHADING_FLIP_MEAN_BAR,
};
use portloss::cli::run::{run, RunOptions};
use portloss::context::Headless;
use portloss::passes::PassId;
use portloss::profile::{ProfileChoice, ProfileKind, Tier};
use portloss::render::native::NativeGpu;
use portloss::rig::frames::FrameOptions;
use portloss::scene::{Scene, Size};
use portloss::webgl1::angle::{self, Stage};
use portloss::webgl1::gate::{Gate, ShaderFile};
use portloss::webgl1::precision::round_fp16;
use portloss::webgl1::trace::{Call, TraceFile, WebglVersion};
use portloss::webgl2::Webgl2Tier;
use std::collections::HashSet;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

/// A webgl1-only traced run of `scene` at `width`×`height`, one warm-up and one measured frame.
pub(super) fn traced_run(out: &Path, scene: &str, tier: &str, width: u32, height: u32) {
    traced_run_of(ProfileChoice::Webgl1, out, scene, tier, width, height);
}

/// [`traced_run`] of `profile` (webgl1 or webgl2, `tier` that profile's).
pub(super) fn traced_run_of(
    profile: ProfileChoice,
    out: &Path,
    scene: &str,
    tier: &str,
    width: u32,
    height: u32,
) {
    let mut args = RunOptions {
        scene: Some(Scene::resolve(scene).unwrap()),
        profile,
        tier: match profile {
            ProfileChoice::Webgl1 => Tier::resolve(tier).unwrap(),
            _ => Tier::desktop(),
        },
        webgl2_tier: match profile {
            ProfileChoice::Webgl2 => Webgl2Tier::resolve(tier).unwrap(),
            _ => Webgl2Tier::desktop(),
        },
        size: Some(Size::new(width, height).unwrap()),
        out: out.to_path_buf(),
        frames: FrameOptions {
            frames: 1,
            warmup: 1,
        },
        quiet: true,
        trace: true,
        ..RunOptions::default()
    };
    args.truth.no_truth = true;
    run(&args).unwrap();
}

fn options(backend: Backend) -> BrowserOptions {
    BrowserOptions {
        browser: Browser::Chromium(backend),
        executable: None,
        timeout: Duration::from_secs(300),
    }
}

/// The pass marks of a frame of an AO scene: the geometry pass, then per method its four passes.
pub(super) fn expected_marks(methods: &[&str]) -> Vec<(PassId, Option<String>)> {
    let mut v = vec![(PassId::Geometry, None)];
    for m in methods {
        let method = match *m {
            "ssao" => PassId::Ssao,
            "hbao" => PassId::Hbao,
            _ => PassId::HbaoPlus,
        };
        for pass in [
            PassId::LinearizeDepth,
            method,
            PassId::Blur,
            PassId::Composite,
        ] {
            v.push((pass, Some(m.to_string())));
        }
    }
    v
}

/// Every pass of `trace`'s AO frame (SSAO, HBAO, HBAO+ on a desktop tier) is marked, each with
/// the one target it left (float but the composite's RGBA8), `width`×`height`, and the
/// emulator's read-back; and the traced frame is the run's: the first composite's read-back is
/// the run's `<profile>/final.png` (run folder `out`).
fn assert_desktop_marks_and_the_runs_frame(out: &Path, trace: &TraceFile, width: u32, height: u32) {
    let trace_dir = out.join("trace");
    let marks: Vec<_> = trace
        .marks()
        .map(|(_, pass, section, _)| (*pass, section.map(str::to_string)))
        .collect();
    assert_eq!(marks, expected_marks(&["ssao", "hbao", "hbao+"]));
    for (i, pass, _, outputs) in trace.marks() {
        assert_eq!(outputs.len(), 1, "{pass} at call {i}: {outputs:?}");
        let o = &outputs[0];
        assert_eq!((o.width, o.height), (width, height));
        let float = *pass != PassId::Composite;
        assert_eq!(
            o.ty,
            if float {
                glow::FLOAT
            } else {
                glow::UNSIGNED_BYTE
            }
        );
        let bytes = std::fs::metadata(trace_dir.join(&o.reference))
            .unwrap()
            .len();
        assert_eq!(
            bytes,
            (width * height * 4 * if float { 4 } else { 1 }) as u64
        );
    }
    let (_, _, _, outputs) = trace
        .marks()
        .find(|(_, pass, _, _)| **pass == PassId::Composite)
        .unwrap();
    let reference = std::fs::read(trace_dir.join(&outputs[0].reference)).unwrap();
    let png = out.join(trace.webgl.profile().name()).join("final.png");
    let png = image::open(&png).unwrap().to_rgba8();
    let rows: Vec<u8> = png
        .as_raw()
        .chunks_exact(width as usize * 4)
        .rev()
        .flatten()
        .copied()
        .collect();
    assert_eq!(
        rows, reference,
        "the first composite is the run's final image"
    );
}

/// What [`checked_calls`] found in a trace.
struct CheckedCalls {
    /// The extensions asked for and granted.
    granted: Vec<String>,
    /// The text of each shader source, in order.
    sources: Vec<String>,
    /// Every call's name.
    names: HashSet<String>,
    programs: usize,
}

/// Check that every blob and source of `trace` is in `trace_dir` with the size its call says
/// and that every object a call uses was made by an earlier call; what it found.
fn checked_calls(trace_dir: &Path, trace: &TraceFile) -> CheckedCalls {
    let mut made: HashSet<(&str, u32)> = HashSet::new();
    let mut found = CheckedCalls {
        granted: vec![],
        sources: vec![],
        names: HashSet::new(),
        programs: 0,
    };
    for e in &trace.calls {
        found.names.insert(e.call.name());
        let need = |kind: &'static str, id: Option<u32>, made: &HashSet<(&str, u32)>| {
            if let Some(id) = id {
                assert!(
                    made.contains(&(kind, id)),
                    "call {}: {kind} {id} never made",
                    e.i
                );
            }
        };
        let file = |f: &portloss::webgl1::trace::FileRef| {
            let len = std::fs::metadata(trace_dir.join(&f.file)).unwrap().len();
            assert_eq!(len as usize, f.bytes, "call {}: {}", e.i, f.file);
        };
        match &e.call {
            Call::GetExtension {
                name,
                granted: true,
            } => found.granted.push(name.clone()),
            Call::CreateBuffer { ret } => drop(made.insert(("buffer", *ret))),
            Call::CreateTexture { ret } => drop(made.insert(("texture", *ret))),
            Call::CreateFramebuffer { ret } => drop(made.insert(("framebuffer", *ret))),
            Call::CreateRenderbuffer { ret } => drop(made.insert(("renderbuffer", *ret))),
            Call::CreateVertexArray { ret } => drop(made.insert(("vertex array", *ret))),
            Call::CreateProgram { ret } => {
                found.programs += 1;
                made.insert(("program", *ret));
            }
            Call::CreateShader { ret, .. } => drop(made.insert(("shader", *ret))),
            Call::GetUniformLocation { program, ret, .. } => {
                need("program", Some(*program), &made);
                made.insert(("location", *ret));
            }
            Call::BindBuffer { buffer, .. } => need("buffer", *buffer, &made),
            Call::BufferData { data, .. } => file(data),
            Call::BindTexture { texture, .. } => need("texture", *texture, &made),
            Call::TexImage2d { pixels, .. } => pixels.iter().for_each(file),
            Call::BindFramebuffer { framebuffer, .. } => need("framebuffer", *framebuffer, &made),
            Call::FramebufferTexture2d { texture, .. }
            | Call::FramebufferTextureLayer { texture, .. } => need("texture", *texture, &made),
            Call::FramebufferRenderbuffer { renderbuffer, .. } => {
                need("renderbuffer", *renderbuffer, &made)
            }
            Call::BindVertexArray { array } => need("vertex array", *array, &made),
            Call::ShaderSource { shader, source, .. } => {
                need("shader", Some(*shader), &made);
                file(source);
                found
                    .sources
                    .push(std::fs::read_to_string(trace_dir.join(&source.file)).unwrap());
            }
            Call::UseProgram { program } => need("program", *program, &made),
            Call::Uniform1i { location, .. } | Call::Uniform1f { location, .. } => {
                need("location", *location, &made)
            }
            _ => {}
        }
    }
    found
}

#[test]
fn a_traced_runs_trace_is_complete_and_its_frame_is_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run(&out, "hall", "desktop", 64, 36);
    let trace_dir = out.join("trace");
    let trace = TraceFile::read(&trace_dir).unwrap();
    assert_eq!(trace.tier, "desktop");
    assert_eq!(trace.webgl, WebglVersion::Webgl1);
    for (k, e) in trace.calls.iter().enumerate() {
        assert_eq!(e.i, k, "calls are numbered in order");
    }

    assert_desktop_marks_and_the_runs_frame(&out, &trace, 64, 36);

    // Every blob and source is there with the size the call says; every object a call uses was
    // made by an earlier call; the extensions the tier grants were asked for.
    let calls = checked_calls(&trace_dir, &trace);
    let granted = &calls.granted;
    for text in &calls.sources {
        assert!(text.starts_with("#version 100"), "{text}");
    }
    assert_eq!(
        calls.sources.len(),
        2 * 15,
        "two shaders a program, 15 programs"
    );
    let tier = Tier::resolve("desktop").unwrap();
    for name in [
        "OES_texture_float",
        "WEBGL_color_buffer_float",
        "WEBGL_draw_buffers",
    ] {
        assert!(tier.extensions.iter().any(|e| e.name() == name));
        assert!(granted.iter().any(|g| g == name), "{name} not asked for");
    }

    // The RGBA8 G-buffer of `min`: the geometry pass leaves both targets; HBAO+'s 16
    // single-target slices and two reinterleave draws leave one.
    let min_out = dir.path().join("min");
    traced_run(&min_out, "blob-ao", "min", 32, 18);
    let min = TraceFile::read(&min_out.join("trace")).unwrap();
    let outputs_of = |pass: PassId| -> Vec<u32> {
        let (_, _, _, o) = min.marks().find(|(_, p, _, _)| **p == pass).unwrap();
        o.iter().map(|o| o.ty).collect()
    };
    assert_eq!(outputs_of(PassId::Geometry), [glow::UNSIGNED_BYTE; 2]);
    assert_eq!(outputs_of(PassId::HbaoPlus), [glow::UNSIGNED_BYTE]);
    assert!(!min.fragment_precision_high && trace.fragment_precision_high);
    // run.json names the trace.
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["profiles"][0]["trace"], "trace/trace.json");
}

#[test]
fn a_traced_webgl2_runs_trace_is_complete_and_its_frame_is_the_runs() {
    // blob-ao: the instanced lattice (drawElementsInstanced, the corners' float data texture),
    // the float G-buffer, HBAO+'s texture arrays drawn a layer per colour attachment.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run_of(ProfileChoice::Webgl2, &out, "blob-ao", "desktop", 64, 36);
    let trace_dir = out.join("trace");
    let trace = TraceFile::read(&trace_dir).unwrap();
    assert_eq!(
        (trace.webgl, trace.tier.as_str()),
        (WebglVersion::Webgl2, "desktop")
    );
    assert!(
        trace.fragment_precision_high,
        "GLSL ES 3.00 has fragment highp"
    );
    for (k, e) in trace.calls.iter().enumerate() {
        assert_eq!(e.i, k, "calls are numbered in order");
    }
    assert_desktop_marks_and_the_runs_frame(&out, &trace, 64, 36);

    let calls = checked_calls(&trace_dir, &trace);
    assert_eq!(
        calls.granted,
        ["EXT_color_buffer_float", "OES_texture_float_linear"]
    );
    assert_eq!(
        calls.sources.len(),
        2 * calls.programs,
        "two shaders a program"
    );
    for text in &calls.sources {
        assert!(text.starts_with("#version 300 es"), "{text}");
    }
    // The WebGL 2 calls a page makes for it, and none of WebGL 1's extension calls.
    for name in [
        "createVertexArray",
        "bindVertexArray",
        "texStorage2D",
        "texStorage3D",
        "framebufferTextureLayer",
        "drawBuffers",
        "drawElementsInstanced",
        "texImage2D",
        "clearDepth",
    ] {
        assert!(calls.names.contains(name), "no {name}: {:?}", calls.names);
    }
    for name in [
        "drawBuffersWEBGL",
        "vertexAttribDivisorANGLE",
        "drawArraysInstancedANGLE",
    ] {
        assert!(!calls.names.contains(name), "{name} in a webgl2 trace");
    }
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["profiles"][0]["profile"], "webgl2");
    assert_eq!(record["profiles"][0]["trace"], "trace/trace.json");

    // The min tier grants neither extension: asked for and refused, so the replay does not
    // enable them (the pipeline then refuses its float targets: no run).
    let headless = Headless::open().unwrap();
    let ctx = headless.create(ProfileKind::Webgl2).unwrap();
    ctx.make_current().unwrap();
    let mut gpu = NativeGpu::webgl2_recording(ctx.gl.clone(), Webgl2Tier::min()).unwrap();
    let min = gpu.take_trace().unwrap();
    let asked: Vec<(String, bool)> = min
        .calls
        .iter()
        .filter_map(|c| match c {
            Call::GetExtension { name, granted } => Some((name.clone(), *granted)),
            _ => None,
        })
        .collect();
    assert_eq!(
        asked,
        [
            ("EXT_color_buffer_float".to_string(), false),
            ("OES_texture_float_linear".to_string(), false)
        ]
    );
    assert_eq!(
        (min.webgl, min.tier.as_str()),
        (WebglVersion::Webgl2, "min")
    );
}

#[test]
fn the_trace_holds_the_source_the_page_gave_not_angles_translation() {
    let headless = Headless::open().unwrap();
    let ctx = headless.create(ProfileKind::Webgl1).unwrap();
    ctx.make_current().unwrap();
    let tier = Tier::resolve("desktop").unwrap();
    let mut gate = Gate::new(ctx.gl.clone(), tier.clone());
    gate.start_recording();
    let vs = "#version 100\n// a page's vertex shader\nattribute vec2 aCorner;\nvoid main() { gl_Position = vec4(aCorner, 0.0, 1.0); }\n";
    let fs = "#version 100\nprecision mediump float;\nuniform vec4 uColor;\nvoid main() { gl_FragColor = uColor; }\n";
    gate.create_program(
        ShaderFile {
            label: "page.vert",
            source: vs,
        },
        ShaderFile {
            label: "page.frag",
            source: fs,
        },
        &["aCorner"],
    )
    .unwrap();
    let trace = gate.take_recording().unwrap();
    let file = |name: &str| -> String {
        let (_, bytes) = trace.files.iter().find(|(f, _)| f == name).unwrap();
        String::from_utf8(bytes.clone()).unwrap()
    };
    let sources: Vec<(String, String)> = trace
        .calls
        .iter()
        .filter_map(|c| match c {
            Call::ShaderSource { label, source, .. } => Some((label.clone(), file(&source.file))),
            _ => None,
        })
        .collect();
    assert_eq!(
        sources,
        [
            ("page.vert".to_string(), vs.to_string()),
            ("page.frag".to_string(), fs.to_string())
        ]
    );
    let translated = angle::translate(Stage::Fragment, "page.frag", fs, &tier, &[]).unwrap();
    assert_ne!(
        translated.code, fs,
        "ANGLE's output differs from the page's source"
    );
    // The page's names, in the order a page calls: attribute bound by its own name, then link.
    let names: Vec<String> = trace.calls.iter().map(Call::name).collect();
    let at = |n: &str| names.iter().position(|x| x == n).unwrap();
    assert!(at("createShader") < at("shaderSource") && at("shaderSource") < at("compileShader"));
    assert!(at("bindAttribLocation") < at("linkProgram"));
    assert!(trace.calls.iter().any(|c| matches!(c,
        Call::BindAttribLocation { name, index: 0, .. } if name == "aCorner")));
}

#[test]
fn browser_check_without_a_trace_or_of_another_version_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let e = check(dir.path(), &options(Backend::Swiftshader))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no trace") && e.contains("run --trace"), "{e}");
    std::fs::create_dir_all(dir.path().join("trace")).unwrap();
    std::fs::write(
        dir.path().join("trace/trace.json"),
        r#"{"format": "portloss-webgl-trace", "version": 3, "webgl": "webgl2", "calls": []}"#,
    )
    .unwrap();
    let e = format!(
        "{:#}",
        check(dir.path(), &options(Backend::Swiftshader)).unwrap_err()
    );
    assert!(e.contains("trace.json") && e.contains("version 3"), "{e}");
    // A trace of the webgl1-only format portloss wrote before webgl2's: what to do.
    std::fs::write(
        dir.path().join("trace/trace.json"),
        r#"{"format": "portloss-webgl1-trace", "version": 1, "calls": []}"#,
    )
    .unwrap();
    let e = format!(
        "{:#}",
        check(dir.path(), &options(Backend::Swiftshader)).unwrap_err()
    );
    assert!(
        e.contains("trace.json") && e.contains("older portloss") && e.contains("run --trace"),
        "{e}"
    );
}

#[test]
fn trace_needs_one_webgl_profile() {
    let refusal = |profile| {
        let args = RunOptions {
            profile,
            trace: true,
            ..RunOptions::default()
        };
        run(&args)
            .err()
            .unwrap_or_else(|| panic!("{profile:?} --trace ran"))
            .to_string()
    };
    // gl4 and webgpu make no WebGL calls.
    for profile in [ProfileChoice::Gl4, ProfileChoice::Webgpu] {
        let e = refusal(profile);
        assert!(
            e.contains("--trace") && e.contains("webgl1") && e.contains("webgl2"),
            "{e}"
        );
        assert!(e.contains(&format!("not {}", profile.name())), "{e}");
    }
    // `all` runs both WebGL profiles, and a run folder has one trace.
    let e = refusal(ProfileChoice::All);
    assert!(
        e.contains("one WebGL profile") && e.contains("webgl1 and webgl2"),
        "{e}"
    );
}

/// The report's pass rows that are over the bar, as `label view FLIP` strings (the whole
/// image's, then the pass's own shading).
pub(super) fn over_bar(report: &CheckReport) -> Vec<String> {
    report
        .over_bar()
        .iter()
        .map(|r| {
            let f = r.figures.as_ref().unwrap();
            let own = f.coverage.as_ref().and_then(|c| c.shading.as_ref());
            format!(
                "{} {} {:.4} (own {:?})",
                r.label(),
                f.view.name(),
                f.flip_mean,
                own.map(|s| s.flip_mean)
            )
        })
        .collect()
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn a_small_ao_run_replays_on_swiftshader_within_the_bar_without_webgl_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run(&out, "blob-ao", "desktop", 160, 90);
    let report = check(&out, &options(Backend::Swiftshader)).unwrap();
    assert_eq!(report.webgl, WebglVersion::Webgl1);
    assert_replayed_within_the_bar(&out, &report);
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn a_small_webgl2_ao_run_replays_on_swiftshader_within_the_bar_without_webgl_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run_of(ProfileChoice::Webgl2, &out, "blob-ao", "desktop", 160, 90);
    let report = check(&out, &options(Backend::Swiftshader)).unwrap();
    assert_eq!(report.webgl, WebglVersion::Webgl2);
    let version = report.context["VERSION"].as_str().unwrap_or_default();
    assert!(version.starts_with("WebGL 2.0"), "{}", report.context);
    assert_eq!(report.final_png(), "webgl2/final.png");
    assert_replayed_within_the_bar(&out, &report);
}

/// A desktop-tier AO run's replay (run folder `out`): no WebGL error, every call replayed,
/// every view of every pass output within the bar and finite, the final image too, the
/// browser's read-backs kept.
fn assert_replayed_within_the_bar(out: &Path, report: &CheckReport) {
    assert_eq!(report.outcome, Outcome::NoWebglErrors, "{report:#?}");
    assert_eq!(report.calls_replayed, report.calls_in_trace);
    assert!(
        report.notes.is_empty(),
        "desktop has fragment highp: {:?}",
        report.notes
    );
    // Every view of every pass output compared: geometry has two, the rest one.
    assert_eq!(
        report.passes.len(),
        1 + expected_marks(&["ssao", "hbao", "hbao+"]).len()
    );
    assert!(
        report.passes.iter().all(|r| r.figures.is_some()),
        "{report:#?}"
    );
    // Whole images within portloss's bar; every pass after the geometry within the shading bar
    // on the emulator's inputs. (The geometry pass's own figures hold the rasterizers' sub-pixel
    // placement, which a curved blob at 160x90 shows more than hall does; the hall test below
    // holds it to the shading bar.)
    for r in &report.passes {
        let f = r.figures.as_ref().unwrap();
        assert!(f.flip_mean <= FLIP_MEAN_BAR, "{} {f:?}", r.label());
        let own = f.coverage.as_ref().unwrap().shading.as_ref().unwrap();
        assert!(
            r.pass == PassId::Geometry || own.flip_mean <= SHADING_FLIP_MEAN_BAR,
            "{} {own:?}",
            r.label()
        );
        assert_eq!(
            (f.nonfinite_emulator, f.nonfinite_browser),
            (0, 0),
            "{}",
            r.label()
        );
    }
    let fin = report.final_image.as_ref().expect("final image compared");
    assert!(fin.flip_mean <= FLIP_MEAN_BAR, "{fin:?}");
    // The browser's read-backs are kept beside the run, named as the references.
    assert!(out.join("browser/swiftshader/000-0.bin").is_file());
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn on_chromium_over_this_mesa_the_replay_differs_only_by_mesas_fp16_stores() {
    // Chromium's ANGLE on this machine's Mesa (gles-egl) runs the page's shaders without
    // portloss's precision transform, so it meets the driver defect the transform avoids: Mesa
    // stores a fragment output written inside an `if` at fp16. The geometry pass writes its
    // outputs in a branch; its float G-buffer there must be exactly the emulator's rounded to
    // binary16 (nearest, ties to even) and nothing else: any other difference is something
    // the trace missed.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run(&out, "hall", "desktop", 160, 90);
    let report = check(&out, &options(Backend::GlesEgl)).unwrap();
    assert_eq!(report.outcome, Outcome::NoWebglErrors, "{report:#?}");
    let geometry: Vec<_> = report
        .passes
        .iter()
        .filter(|r| r.pass == PassId::Geometry)
        .collect();
    assert_eq!(geometry.len(), 2, "normals and depth");
    let floats = |path: std::path::PathBuf| -> Vec<f32> {
        std::fs::read(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    };
    for r in geometry {
        let name = format!("{:03}-{}.bin", r.mark, r.output);
        let emulator = floats(out.join("trace/reference").join(&name));
        let browser = floats(out.join("browser/gles-egl").join(&name));
        assert_eq!(emulator.len(), browser.len(), "{name}");
        let rounded = emulator
            .iter()
            .zip(&browser)
            .filter(|(e, _)| round_fp16(**e) != **e);
        assert!(
            rounded.count() > emulator.len() / 2,
            "{name}: the emulator stores fp32"
        );
        for (k, (e, b)) in emulator.iter().zip(&browser).enumerate() {
            assert_eq!(
                round_fp16(*e),
                *b,
                "{name} value {k}: emulator {e}, browser {b}"
            );
        }
    }
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn hall_on_swiftshader_tells_coverage_apart_and_every_pass_shades_within_the_bar() {
    // SwiftShader and this machine's llvmpipe put some silhouette pixels on different surfaces;
    // every later pass spreads them. Told apart, what is left of each pass is its own shading.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run(&out, "hall", "desktop", 320, 180);
    let report = check(&out, &options(Backend::Swiftshader)).unwrap();
    assert_eq!(report.outcome, Outcome::NoWebglErrors, "{report:#?}");
    assert!(report.notes.is_empty(), "{:?}", report.notes);
    let pixels = 320 * 180;
    let mut whole_over = 0;
    for r in &report.passes {
        let f = r.figures.as_ref().unwrap();
        let c = f
            .coverage
            .as_ref()
            .unwrap_or_else(|| panic!("{}", r.label()));
        assert!(c.surfaces_differ > 0, "{}: {c:?}", r.label());
        assert!(c.reached >= c.surfaces_differ, "{}: {c:?}", r.label());
        assert_eq!(c.reached_share, c.reached as f64 / pixels as f64);
        // The passes that read the G-buffer at the pixel alone reach nothing more; AO reads
        // neighbourhoods.
        match r.pass {
            PassId::Geometry | PassId::LinearizeDepth => {
                assert_eq!(c.reached, c.surfaces_differ, "{}", r.label())
            }
            PassId::Ssao | PassId::Hbao | PassId::HbaoPlus => {
                assert!(c.reached > 10 * c.surfaces_differ, "{}: {c:?}", r.label())
            }
            _ => {}
        }
        let own = c.shading.as_ref().unwrap();
        let drawn_alike = if r.pass == PassId::Geometry {
            pixels - c.surfaces_differ
        } else {
            pixels
        };
        assert_eq!(own.pixels, drawn_alike, "{}", r.label());
        assert!(
            own.flip_mean <= SHADING_FLIP_MEAN_BAR,
            "{} {}: own shading {own:?}",
            r.label(),
            f.view.name()
        );
        whole_over += usize::from(f.flip_mean > SHADING_FLIP_MEAN_BAR);
    }
    assert!(over_bar(&report).is_empty(), "{:?}", over_bar(&report));
    // The whole images mix coverage in: most are over the bar the shading keeps.
    assert!(whole_over > report.passes.len() / 2, "{whole_over}");
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["shading_flip_mean_bar"], SHADING_FLIP_MEAN_BAR);
    let geometry = &json["passes"][0]["coverage"];
    for field in [
        "surfaces_differ",
        "surfaces_differ_share",
        "reached",
        "reached_share",
    ] {
        assert!(geometry[field].is_number(), "{field}: {geometry}");
    }
    assert!(geometry["shading"]["flip_mean"].is_number(), "{geometry}");
}

/// `trace.json` of `dir` with `edit` applied to its list of calls (renumbered after).
pub(super) fn edit_trace(dir: &Path, edit: impl FnOnce(&mut Vec<serde_json::Value>)) {
    let path = dir.join("trace/trace.json");
    let mut trace: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let calls = trace["calls"].as_array_mut().unwrap();
    edit(calls);
    for (i, c) in calls.iter_mut().enumerate() {
        c["i"] = i.into();
    }
    std::fs::write(&path, serde_json::to_vec(&trace).unwrap()).unwrap();
}

/// A small traced run with a call inserted that WebGL refuses (`bindTexture` of
/// TEXTURE_2D_ARRAY at index [`REFUSED_AT`]), checked by `browser-check` with `args`: exit 1, the
/// call named by index in the output, and the report's outcome and errors say so. Returns the
/// output and `browser-check.json`, for the browser's own messages.
pub(super) fn check_a_refused_call(args: &[&str]) -> (String, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run(&out, "blob", "min", 32, 18);
    // TEXTURE_2D_ARRAY (0x8C1A) is not a WebGL 1 texture target.
    let index = REFUSED_AT;
    edit_trace(&out, |calls| {
        calls.insert(
            index,
            serde_json::json!({"fn": "bindTexture", "target": 0x8C1A, "texture": null}),
        )
    });
    let output = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .arg("browser-check")
        .args(args)
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert_eq!(output.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(&format!("call {index} bindTexture: INVALID_ENUM")),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("browser-check.json")).unwrap()).unwrap();
    assert_eq!(json["outcome"], "webgl-errors");
    assert_eq!(
        json["webgl_errors"],
        serde_json::json!([{"i": index, "fn": "bindTexture", "error": "INVALID_ENUM"}])
    );
    (stdout, json)
}

/// Where [`check_a_refused_call`] inserts its call.
pub(super) const REFUSED_AT: usize = 5;

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn a_call_webgl_refuses_is_reported_with_its_index_and_name_and_exit_1() {
    let (stdout, json) = check_a_refused_call(&[]);
    assert!(
        stdout.contains("THE BROWSER REPORTED WEBGL ERRORS"),
        "{stdout}"
    );
    // Chromium's own console warning about it is collected too.
    let console = json["console"].to_string();
    assert!(
        console.contains("INVALID_ENUM") && console.contains("bindTexture"),
        "{console}"
    );
    // Chromium has fragment highp, the min tier not: the report says what that does.
    let notes = json["notes"].to_string();
    assert!(
        notes.contains("highp") && notes.contains("`min`"),
        "{notes}"
    );
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn hostile_trace_contents_are_reported_as_failed_calls_not_obeyed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    traced_run(&out, "blob", "desktop", 32, 18);
    std::fs::write(out.join("secret.txt"), "outside the trace").unwrap();
    let program = {
        let t = TraceFile::read(&out.join("trace")).unwrap();
        t.calls
            .iter()
            .find_map(|e| match e.call {
                Call::CreateProgram { ret } => Some(ret),
                _ => None,
            })
            .unwrap()
    };
    // Calls of the trace format with contents no trace of portloss has.
    let hostile = [
        serde_json::json!({"fn": "bufferData", "target": 34962, "usage": 35044,
                           "data": {"file": "../secret.txt", "bytes": 17}}),
        serde_json::json!({"fn": "bindBuffer", "target": 34962, "buffer": 99999}),
        serde_json::json!({"fn": "getUniformLocation", "program": program, "ret": 7777,
                           "name": "</pre><script>alert(1)</script>"}),
    ];
    let first = {
        let t = TraceFile::read(&out.join("trace")).unwrap();
        t.calls.len()
    };
    edit_trace(&out, |calls| calls.extend(hostile.iter().cloned()));
    let report = check(&out, &options(Backend::Swiftshader)).unwrap();
    assert_eq!(report.outcome, Outcome::WebglErrors);
    // Every call replayed, each hostile one refused at its own index, with its name.
    assert_eq!(report.calls_replayed, first + hostile.len());
    let failed: Vec<(usize, &str)> = report
        .failures
        .iter()
        .map(|f| (f.i, f.call.as_str()))
        .collect();
    assert_eq!(
        failed,
        [
            (first, "bufferData"),
            (first + 1, "bindBuffer"),
            (first + 2, "getUniformLocation"),
        ]
    );
    let message = |k: usize| report.failures[k].message.as_str();
    assert!(
        message(0).contains("404"),
        "the server refused ../: {}",
        message(0)
    );
    assert!(
        message(1).contains("buffer 99999 was never created"),
        "{}",
        message(1)
    );
    assert!(
        message(2).contains("</pre><script>"),
        "the name is text: {}",
        message(2)
    );
    // The passes before them still compare.
    assert!(report.passes.iter().all(|r| r.figures.is_some()));
}

/// What the page reports (its `done` JSON) of a trace of `webgl` with `calls`, fed to it
/// directly from `dir/trace/`, as a trace hosted anywhere could be.
fn replayed_by_the_page(dir: &Path, webgl: &str, calls: serde_json::Value) -> serde_json::Value {
    let trace = dir.join("trace");
    std::fs::create_dir_all(&trace).unwrap();
    let json = serde_json::json!({"format": "portloss-webgl-trace", "version": 2, "webgl": webgl,
                                  "calls": calls});
    std::fs::write(trace.join("trace.json"), json.to_string()).unwrap();
    let server = Server::start(Some(&trace)).unwrap();
    let chromium = portloss::browser::chromium::locate(None).unwrap();
    let browser = Chromium::launch(
        &chromium,
        Backend::Swiftshader,
        &server.page_url("trace=trace/trace.json&report"),
    )
    .unwrap();
    let done = loop {
        match server.next_event(Duration::from_secs(120)) {
            Some(Event::Done(json)) => break json,
            Some(_) => {}
            None => panic!("no answer from the page: {:?}", browser.stop()),
        }
    };
    drop(browser);
    serde_json::from_str(&done).unwrap()
}

/// The (index, name) of each call the page reports as failed.
fn failed_calls(done: &serde_json::Value) -> Vec<(u64, String)> {
    done["failures"]
        .as_array()
        .unwrap_or_else(|| panic!("{done}"))
        .iter()
        .map(|f| {
            (
                f["i"].as_u64().unwrap(),
                f["fn"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_page_refuses_calls_it_does_not_know_even_prototype_names() {
    // What portloss itself refuses to read (TraceFile::read), fed to the page directly, as a
    // trace hosted anywhere could be: names of Object.prototype are not calls.
    let dir = tempfile::tempdir().unwrap();
    let calls = serde_json::json!([
        {"i": 0, "fn": "__proto__"},
        {"i": 1, "fn": "constructor"},
        {"i": 2, "fn": "toString"},
        {"i": 3, "fn": "passEnd", "pass": "geometry", "outputs": "not a list"},
        {"i": 4, "fn": "clear", "mask": 0x4000},
    ]);
    let done = replayed_by_the_page(dir.path(), "webgl1", calls);
    let failed = failed_calls(&done);
    let failed: Vec<(u64, &str)> = failed.iter().map(|(i, f)| (*i, f.as_str())).collect();
    assert_eq!(
        failed,
        [
            (0, "__proto__"),
            (1, "constructor"),
            (2, "toString"),
            (3, "passEnd")
        ],
        "{done}"
    );
    assert_eq!(done["calls"], 5, "the replay goes on after a failed call");
    assert_eq!(done["webgl_errors"], serde_json::json!([]));
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_page_refuses_a_call_of_the_other_webgl_version() {
    // WebGL 2 calls in a webgl1 trace: refused by name, in the WebGL 1 context the trace asks
    // for, though a webgl2 trace has them.
    let dir = tempfile::tempdir().unwrap();
    let texture_array = serde_json::json!([
        {"i": 0, "fn": "createTexture", "ret": 1},
        {"i": 1, "fn": "bindTexture", "target": glow::TEXTURE_2D_ARRAY, "texture": 1},
        {"i": 2, "fn": "texStorage3D", "target": glow::TEXTURE_2D_ARRAY, "levels": 1,
         "internalformat": glow::R32F, "width": 4, "height": 4, "depth": 2},
    ]);
    let mut calls = texture_array.as_array().unwrap().clone();
    calls.push(
        serde_json::json!({"i": 3, "fn": "drawBuffers", "buffers": [glow::COLOR_ATTACHMENT0]}),
    );
    let done = replayed_by_the_page(dir.path(), "webgl1", calls.into());
    let version = done["context"]["VERSION"].as_str().unwrap_or_default();
    assert!(version.starts_with("WebGL 1.0"), "{done}");
    let failed = failed_calls(&done);
    // bindTexture(TEXTURE_2D_ARRAY) is a WebGL 1 call with an enum WebGL 1 lacks: the browser's
    // error, not the page's refusal.
    assert_eq!(
        failed,
        [
            (2, "texStorage3D".to_string()),
            (3, "drawBuffers".to_string())
        ],
        "{done}"
    );
    assert!(
        done["failures"][0]["message"]
            .as_str()
            .unwrap()
            .contains("not a call of a webgl1 trace"),
        "{done}"
    );
    assert_eq!(done["calls"], 4, "{done}");

    // In a webgl2 trace they run, in a WebGL 2 context; WebGL 1's extension call is refused.
    let mut calls = texture_array.as_array().unwrap().clone();
    calls.push(
        serde_json::json!({"i": 3, "fn": "drawBuffersWEBGL", "buffers": [glow::COLOR_ATTACHMENT0]}),
    );
    let done = replayed_by_the_page(dir.path(), "webgl2", calls.into());
    let version = done["context"]["VERSION"].as_str().unwrap_or_default();
    assert!(version.starts_with("WebGL 2.0"), "{done}");
    assert_eq!(
        failed_calls(&done),
        [(3, "drawBuffersWEBGL".to_string())],
        "{done}"
    );
    assert_eq!(done["webgl_errors"], serde_json::json!([]), "{done}");

    // A trace of no WebGL version the page knows does not run.
    let done = replayed_by_the_page(dir.path(), "webgl3", serde_json::json!([]));
    let fatal = done["fatal"].as_str().unwrap_or_default();
    assert!(fatal.contains("webgl3"), "{done}");
}

#[test]
fn the_page_never_writes_html() {
    // Everything the page shows goes through textContent: a trace's strings cannot become markup.
    let js = include_str!("../../browser/replay.js");
    for sink in [
        "innerHTML",
        "outerHTML",
        "insertAdjacentHTML",
        "document.write",
        "eval(",
    ] {
        assert!(!js.contains(sink), "replay.js uses {sink}");
    }
    assert!(js.contains("textContent"));
}

#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_capability_page_reports_limits_extensions_and_precision_formats() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("caps.json");
    let status = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args(["browser-check", "--caps"])
        .arg(&file)
        .status()
        .unwrap();
    assert!(status.success());
    let caps: serde_json::Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    assert_eq!(caps["format"], "portloss-webgl1-caps");
    assert_eq!(caps["version"], 2);
    for limit in [
        "MAX_TEXTURE_IMAGE_UNITS",
        "MAX_COMBINED_TEXTURE_IMAGE_UNITS",
        "MAX_VERTEX_TEXTURE_IMAGE_UNITS",
        "MAX_FRAGMENT_UNIFORM_VECTORS",
        "MAX_VERTEX_UNIFORM_VECTORS",
        "MAX_VARYING_VECTORS",
        "MAX_VERTEX_ATTRIBS",
        "MAX_TEXTURE_SIZE",
        "MAX_RENDERBUFFER_SIZE",
        "MAX_DRAW_BUFFERS_WEBGL",
    ] {
        assert!(
            caps["limits"][limit].as_u64().is_some_and(|v| v > 0),
            "{limit}: {caps}"
        );
    }
    let extensions = caps["extensions"].as_array().unwrap();
    assert!(extensions.iter().any(|e| e == "OES_texture_float"));
    for stage in ["VERTEX_SHADER", "FRAGMENT_SHADER"] {
        for ty in [
            "HIGH_FLOAT",
            "MEDIUM_FLOAT",
            "LOW_FLOAT",
            "HIGH_INT",
            "MEDIUM_INT",
            "LOW_INT",
        ] {
            let f = &caps["precision"][stage][ty];
            for field in ["rangeMin", "rangeMax", "precision"] {
                assert!(f[field].is_u64(), "{stage} {ty} {field}: {f}");
            }
        }
    }
    // What a WebGL 1 implementation must offer at least (GLSL ES 1.00 §4.5.2), and fragment
    // highp, which desktop Chromium has: the fields are read from the right formats.
    for stage in ["VERTEX_SHADER", "FRAGMENT_SHADER"] {
        for (ty, min) in [
            ("HIGH_FLOAT", [62, 62, 16]),
            ("MEDIUM_FLOAT", [14, 14, 10]),
            ("LOW_FLOAT", [1, 1, 8]),
        ] {
            let f = &caps["precision"][stage][ty];
            let got = ["rangeMin", "rangeMax", "precision"].map(|k| f[k].as_u64().unwrap());
            assert!(
                got.iter().zip(min).all(|(g, m)| *g >= m),
                "{stage} {ty}: {got:?} below {min:?}"
            );
            // SwiftShader computes every float qualifier at binary32, whatever it reports.
            assert_eq!(
                caps["measured_precision"][stage][ty]["precision"], 23,
                "{stage} {ty}: {}",
                caps["measured_precision"]
            );
        }
    }

    // `tier import` of what this Chromium reports is the shipped `chromium-swiftshader` tier.
    let tier_file = dir.path().join("chromium-swiftshader.toml");
    let status = Command::new(env!("CARGO_BIN_EXE_portloss"))
        .args(["tier", "import"])
        .arg(&file)
        .arg("--out")
        .arg(&tier_file)
        .status()
        .unwrap();
    assert!(status.success());
    let imported = Tier::resolve(tier_file.to_str().unwrap()).unwrap();
    assert_eq!(imported, Tier::resolve("chromium-swiftshader").unwrap());
}
