//! The tier's precision model, enforced on this machine's Mesa whatever it does with precision
//! qualifiers (`webgl1::precision`): probe shaders written as a page would write them give the
//! fp32 answer on `desktop` and the binary16 answer on `mobile` and `min`, read back exactly,
//! and the geometry pass's webgl1 depth is gl4's on `desktop` and gl4's rounded to fp16 on a
//! `mobile` tier.
//!
//! `mobile` and `min` have no float colour buffers, so their probes run on test tiers derived
//! from them with `OES_texture_float` and `WEBGL_color_buffer_float` granted (their precision
//! formats unchanged): the fp16 values then arrive in an RGBA32F target and `readPixels(FLOAT)`
//! reads them back bit for bit.

use portloss::context::{GlContext, Headless};
use portloss::passes::geometry::GeometryPass;
use portloss::passes::FrameParams;
use portloss::profile::{Extension, ProfileKind, Tier};
use portloss::render::native::NativeGpu;
use portloss::render::webgl1::Webgl1Gpu;
use portloss::render::Gpu;
use portloss::scene::Scene;
use portloss::webgl1::gate::{Gate, ShaderFile};
use portloss::webgl1::precision::{round_fp16, DriverEssl, PrecisionSwitch};

const FLOAT_TARGETS: [Extension; 2] = [
    Extension::OES_texture_float,
    Extension::WEBGL_color_buffer_float,
];

fn context(profile: ProfileKind) -> GlContext {
    let ctx = Headless::open().unwrap().create(profile).unwrap();
    ctx.make_current().unwrap();
    ctx
}

/// A tier with float colour buffers granted on top, its name kept.
fn with_float_targets(tier: Tier) -> Tier {
    tier.with_extensions(&FLOAT_TARGETS)
}

/// A gate with a 1x1 RGBA32F target bound and a full-screen triangle in attribute 0.
fn probe_gate(ctx: &GlContext, tier: Tier, switch: PrecisionSwitch) -> Gate {
    probe_gate_sized(ctx, tier, switch, 1)
}

/// [`probe_gate`] with an `n`×`n` target.
fn probe_gate_sized(ctx: &GlContext, tier: Tier, switch: PrecisionSwitch, n: u32) -> Gate {
    let mut g = Gate::with_precision(ctx.gl.clone(), tier, switch);
    for e in FLOAT_TARGETS {
        assert!(g.get_extension(e), "the probe tier grants {}", e.name());
    }
    let tex = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(tex)).unwrap();
    for (p, v) in [
        (glow::TEXTURE_MIN_FILTER, glow::NEAREST),
        (glow::TEXTURE_MAG_FILTER, glow::NEAREST),
        (glow::TEXTURE_WRAP_S, glow::CLAMP_TO_EDGE),
        (glow::TEXTURE_WRAP_T, glow::CLAMP_TO_EDGE),
    ] {
        g.tex_parameter_i(glow::TEXTURE_2D, p, v).unwrap();
    }
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        n,
        n,
        glow::RGBA,
        glow::FLOAT,
        None,
    )
    .unwrap();
    let fb = g.create_framebuffer().unwrap();
    g.bind_framebuffer(Some(fb));
    g.framebuffer_texture_2d(glow::COLOR_ATTACHMENT0, Some(tex))
        .unwrap();
    g.viewport(0, 0, n as i32, n as i32).unwrap();
    let buf = g.create_buffer().unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, Some(buf)).unwrap();
    let tri: Vec<u8> = [-1.0f32, -1.0, 3.0, -1.0, -1.0, 3.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    g.buffer_data(glow::ARRAY_BUFFER, &tri, glow::STATIC_DRAW)
        .unwrap();
    g.vertex_attrib_pointer(0, 2, glow::FLOAT, false, 0, 0)
        .unwrap();
    g.enable_vertex_attrib_array(0).unwrap();
    g
}

/// Draw with `vs` + `fs`, uniforms set by name, and read the texel back.
fn probe(
    g: &mut Gate,
    vs: &str,
    fs: &str,
    floats: &[(&str, &[f32])],
    ints: &[(&str, i32)],
) -> [f32; 4] {
    let program = g
        .create_program(
            ShaderFile {
                label: "probe.vert",
                source: vs,
            },
            ShaderFile {
                label: "probe.frag",
                source: fs,
            },
            &["p"],
        )
        .unwrap_or_else(|e| panic!("{e:#}\n{fs}"));
    g.use_program(Some(program));
    for (name, v) in floats {
        let loc = g.get_uniform_location(program, name);
        assert!(loc.is_some(), "uniform {name} is active");
        match v.len() {
            1 => g.uniform_1_f(loc.as_ref(), v[0]),
            3 => g.uniform_3_f(loc.as_ref(), [v[0], v[1], v[2]]),
            n => panic!("{n} components"),
        }
    }
    for (name, v) in ints {
        let loc = g.get_uniform_location(program, name);
        g.uniform_1_i(loc.as_ref(), *v).unwrap();
    }
    g.clear_color(0.0, 0.0, 0.0, 0.0);
    g.clear(glow::COLOR_BUFFER_BIT).unwrap();
    g.draw_arrays(glow::TRIANGLES, 0, 3).unwrap();
    let px = g.read_pixels_rgba_f32(0, 0, 1, 1).unwrap();
    g.delete_program(program);
    [px[0], px[1], px[2], px[3]]
}

/// [`probe`] with the float uniforms `a`, `b`, `c`, `d` set to `values`, in that order.
fn probe_floats(g: &mut Gate, fs: &str, values: &[f32]) -> [f32; 4] {
    let floats: Vec<(&str, &[f32])> = ["a", "b", "c", "d"]
        .into_iter()
        .zip(values.chunks(1))
        .collect();
    probe(g, VS, fs, &floats, &[])
}

const VS: &str = "attribute vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }";

/// The probes of issue 9 in one mediump fragment shader, each value computed from uniforms
/// (ANGLE folds constant expressions): a value written inside an `if`; 2049 + 1; 300 * 300;
/// the length of a vector of magnitude about 37.
const PROBES: &str = "precision mediump float;
uniform int k;
uniform float u, a, one, big;
uniform vec3 v;
void main() {
    vec4 r = vec4(a + one, big * big, length(v), 0.0);
    if (k == 0) {
        gl_FragColor = vec4(r.xyz, u);
    } else {
        gl_FragColor = vec4(1.0);
    }
}";

const U: f32 = 37.123455;
const V: [f32; 3] = [1.2345678, -2.3456789, -37.123456];

/// What the probes give when every value is fp32.
fn fp32_answers() -> [f32; 4] {
    let len = (V[0] * V[0] + V[1] * V[1] + V[2] * V[2]).sqrt();
    [2050.0, 90000.0, len, U]
}

/// What they give when every mediump value is binary16: the uniforms read rounded, each
/// operation's result rounded.
fn fp16_answers() -> [f32; 4] {
    let h = round_fp16;
    let v = V.map(h);
    let len = h((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
    [h(h(2049.0) + h(1.0)), h(h(300.0) * h(300.0)), len, h(U)]
}

fn run_probes(ctx: &GlContext, tier: Tier, switch: PrecisionSwitch) -> [f32; 4] {
    let mut g = probe_gate(ctx, tier, switch);
    probe(
        &mut g,
        VS,
        PROBES,
        &[
            ("u", &[U]),
            ("a", &[2049.0]),
            ("one", &[1.0]),
            ("big", &[300.0]),
            ("v", &V),
        ],
        &[("k", 0)],
    )
}

/// The fp32 answers: exact but for the length, which the driver may round differently from
/// Rust by an ulp or two (the order of the dot product's additions).
fn assert_fp32(got: [f32; 4], what: &str) {
    let want = fp32_answers();
    assert_eq!(
        [got[0], got[1], got[3]],
        [want[0], want[1], want[3]],
        "{what}"
    );
    assert!(
        ((got[2] - want[2]) / want[2]).abs() <= 2.0 * f32::EPSILON,
        "{what}: length {} (fp32 {})",
        got[2],
        want[2]
    );
}

#[test]
fn fp16_answers_are_the_binary16_ones() {
    // What the fp16 probes must read: 2049 + 1 -> 2048 (2049 rounds to 2048, 2049 again),
    // 300 * 300 -> 65504 (clamped), the length 37.21797 -> 37.21875, 37.123455 -> 37.125.
    assert_eq!(fp16_answers(), [2048.0, 65504.0, 37.21875, 37.125]);
}

#[test]
fn probes_give_fp32_on_desktop_and_fp16_on_mobile_and_min() {
    let ctx = context(ProfileKind::Webgl1);
    let desktop = run_probes(&ctx, Tier::desktop(), PrecisionSwitch::Tier);
    assert_fp32(desktop, "desktop: fp32 for every qualifier");
    for tier in [Tier::mobile(), Tier::min()] {
        let name = tier.name.clone();
        let got = run_probes(
            &ctx,
            with_float_targets(tier.clone()),
            PrecisionSwitch::Tier,
        );
        assert_eq!(got, fp16_answers(), "{name}: mediump is binary16");
        // The switch turns the rounding off: the same tier at fp32.
        let fp32 = run_probes(&ctx, with_float_targets(tier), PrecisionSwitch::Fp32);
        assert_fp32(fp32, &format!("{name} with PrecisionSwitch::Fp32"));
    }
}

/// `chromium-swiftshader` reports mediump as binary16 ([15, 15, 10]) and, as measured in that
/// browser, computes it at fp32: the gate answers getShaderPrecisionFormat with the report and
/// the probes give the fp32 answers.
#[test]
fn a_tier_that_computes_otherwise_than_it_reports_computes_what_it_computes() {
    let ctx = context(ProfileKind::Webgl1);
    let tier = Tier::resolve("chromium-swiftshader").unwrap();
    let g = probe_gate(&ctx, tier.clone(), PrecisionSwitch::Tier);
    let f = g
        .get_shader_precision_format(glow::FRAGMENT_SHADER, glow::MEDIUM_FLOAT)
        .unwrap();
    assert_eq!([f.range_min, f.range_max, f.precision], [15, 15, 10]);
    drop(g);
    assert_fp32(
        run_probes(&ctx, tier, PrecisionSwitch::Tier),
        "chromium-swiftshader: computed at fp32",
    );
}

#[test]
fn a_highp_value_written_in_a_branch_stays_fp32() {
    // This Mesa stores a gl_FragColor written inside an `if` at fp16 even in a highp shader;
    // the transform writes it once, at the end, from a highp global.
    let ctx = context(ProfileKind::Webgl1);
    let mut g = probe_gate(&ctx, Tier::desktop(), PrecisionSwitch::Tier);
    let fs = "precision highp float; uniform int k; uniform float u;
        void main() { if (k == 0) gl_FragData[0] = vec4(u, -u, u * 3.0, 1.0); else discard; }";
    let got = probe(&mut g, VS, fs, &[("u", &[U])], &[("k", 0)]);
    assert_eq!(got, [U, -U, U * 3.0, 1.0]);
    // Early return from main keeps its meaning.
    let fs = "precision highp float; uniform int k; uniform float u;
        void main() { gl_FragColor = vec4(u); if (k == 0) { gl_FragColor = vec4(u * 2.0); return; } gl_FragColor = vec4(0.0); }";
    let got = probe(&mut g, VS, fs, &[("u", &[U])], &[("k", 0)]);
    assert_eq!(got, [U * 2.0; 4]);
}

#[test]
fn vertex_stage_follows_its_own_formats() {
    // mobile: vertex highp fp32, vertex mediump fp16; the fragment stage reads the varying as
    // a mediump (fp16) value, which 2050 and 2048 are.
    let ctx = context(ProfileKind::Webgl1);
    let mut g = probe_gate(
        &ctx,
        with_float_targets(Tier::mobile()),
        PrecisionSwitch::Tier,
    );
    let fs = "precision mediump float; varying vec4 r; void main() { gl_FragColor = r; }";
    for (precision, sum) in [("highp", 2050.0), ("mediump", 2048.0)] {
        let vs = format!(
            "attribute vec2 p; uniform {precision} float a, one; varying vec4 r;
             void main() {{ {precision} float s = a + one; r = vec4(s); gl_Position = vec4(p, 0.0, 1.0); }}"
        );
        let got = probe(&mut g, &vs, fs, &[("a", &[2049.0]), ("one", &[1.0])], &[]);
        assert_eq!(got, [sum; 4], "vertex {precision}");
    }
}

#[test]
fn subnormals_are_kept_and_ties_go_to_even() {
    let ctx = context(ProfileKind::Webgl1);
    let mut g = probe_gate(&ctx, with_float_targets(Tier::min()), PrecisionSwitch::Tier);
    let fs = "precision mediump float; uniform float a, b, c, d;
        void main() { gl_FragColor = vec4(a, b, c, d); }";
    // 2^-20 + 2^-26 (a subnormal, kept to 2^-24 steps), 1 + 2^-11 (a tie: to 1),
    // 1 + 3 * 2^-11 (a tie: to 1 + 2^-9... i.e. the even neighbour), -70000 (clamped).
    let tiny = 2f32.powi(-20) + 2f32.powi(-26);
    let inputs = [
        tiny,
        1.0 + 2f32.powi(-11),
        1.0 + 3.0 * 2f32.powi(-11),
        -70000.0,
    ];
    let got = probe_floats(&mut g, fs, &inputs);
    assert_eq!(
        got,
        [2f32.powi(-20), 1.0, 1.0 + 2f32.powi(-9), -65504.0],
        "subnormal kept, ties to even, clamped to 65504"
    );
    assert_eq!(
        got,
        inputs.map(round_fp16),
        "the shader and round_fp16 agree"
    );
}

#[test]
fn fract_of_a_negative_value_is_rounded_to_binary16() {
    // fract(x) = x - floor(x) of a negative binary16 x needs more bits than x: fract(-2^-14) =
    // 1 - 2^-14 rounds to 1.0, fract(-0.30004883) = 0.69995117 is a tie between two binary16
    // neighbours and goes to the even one, 0.7001953; fract(2.75) is exact.
    let ctx = context(ProfileKind::Webgl1);
    let mut g = probe_gate(&ctx, with_float_targets(Tier::min()), PrecisionSwitch::Tier);
    let fs = "precision mediump float; uniform float a, b, c;
        void main() { gl_FragColor = vec4(fract(a), fract(b), fract(c), 0.0); }";
    let inputs = [-(2f32.powi(-14)), -0.3, 2.75];
    let got = probe_floats(&mut g, fs, &inputs);
    let want = inputs.map(|x| {
        let x = round_fp16(x);
        round_fp16(x - x.floor())
    });
    assert_eq!(want, [1.0, 0.7001953, 0.75]);
    assert_eq!(got, [want[0], want[1], want[2], 0.0]);
}

/// The geometry pass's linear depth of `hall` at 320x180 under a webgl1 tier, and under gl4.
fn geometry_depths(tier: Tier) -> (Vec<f32>, Vec<f32>) {
    let (w, h) = (320, 180);
    let scene = Scene::builtin("hall").unwrap().load_mesh().unwrap();
    let frame = FrameParams::from_camera(&scene.camera, w, h);
    let mut depths = Vec::new();
    for profile in [ProfileKind::Gl4, ProfileKind::Webgl1] {
        let ctx = context(profile);
        let mut gpu: Box<dyn Gpu> = match profile {
            ProfileKind::Gl4 => Box::new(NativeGpu::new(ctx.gl.clone()).unwrap()),
            ProfileKind::Webgl1 => Box::new(Webgl1Gpu::new(ctx.gl.clone(), tier.clone()).unwrap()),
            ProfileKind::Webgl2 | ProfileKind::Webgpu => {
                unreachable!("only gl4 and webgl1 are compared here")
            }
        };
        let mesh = gpu.upload_mesh(&scene.mesh).unwrap();
        let pass = GeometryPass::new(gpu.as_mut(), w, h).unwrap();
        pass.draw(gpu.as_mut(), &mesh, &frame).unwrap();
        depths.push(pass.read(gpu.as_mut(), frame.far).unwrap().depth);
    }
    let webgl1 = depths.pop().unwrap();
    (depths.pop().unwrap(), webgl1)
}

#[test]
fn geometry_depth_is_fp32_on_desktop_and_fp16_on_mobile() {
    // desktop: before the precision model this Mesa stored the branch-written depth at fp16
    // (relative error up to 2^-11 = 4.9e-4 against gl4); now it is gl4's.
    let (gl4, webgl1) = geometry_depths(Tier::desktop());
    let covered: Vec<(f32, f32)> = gl4
        .iter()
        .zip(&webgl1)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (*a, *b))
        .collect();
    assert!(covered.len() > gl4.len() / 4, "the hall covers the frame");
    let max_rel = covered
        .iter()
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0f32, f32::max);
    let identical = covered.iter().filter(|(a, b)| a == b).count();
    println!(
        "desktop: {identical} of {} depths identical to gl4's, max rel {max_rel:e}",
        covered.len()
    );
    // Measured: every depth identical to gl4's.
    assert!(
        max_rel <= 4.0 * f32::EPSILON,
        "desktop depth is fp32: max rel {max_rel:e}"
    );
    assert!(
        identical >= covered.len() * 99 / 100,
        "{identical} of {} depths identical to gl4's",
        covered.len()
    );

    // mobile, with float targets granted so that the depth is stored as computed: every depth
    // is a binary16 value, gl4's rounded to fp16.
    let (gl4, webgl1) = geometry_depths(with_float_targets(Tier::mobile()));
    let covered: Vec<(f32, f32)> = gl4
        .iter()
        .zip(&webgl1)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (*a, *b))
        .collect();
    let not_fp16 = covered.iter().filter(|(_, b)| round_fp16(*b) != *b).count();
    let rounded = covered.iter().filter(|(a, b)| round_fp16(*a) == *b).count();
    let max_rel = covered
        .iter()
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0f32, f32::max);
    // Measured: all of them.
    println!(
        "mobile: {rounded} of {} depths are gl4's rounded to fp16, max rel {max_rel:e}",
        covered.len()
    );
    assert_eq!(not_fp16, 0, "mobile depths are binary16 values");
    assert!(
        max_rel <= 2f32.powi(-11) * 1.01,
        "within half an fp16 step: {max_rel:e}"
    );
    assert!(
        rounded >= covered.len() * 99 / 100,
        "{rounded} of {} depths equal gl4's rounded to fp16",
        covered.len()
    );
}

/// Every conformance case ANGLE accepts (`tests/data/webgl1-cts`, tier `min` with the case's
/// extensions), transformed by `min`'s model and at fp32, printed as ESSL 1.00 and as ESSL 3.00,
/// compiles on this driver wherever ANGLE's own translation does: the transform covers what
/// ANGLE emits for the whole suite, not only portloss's shaders.
#[test]
fn every_accepted_conformance_case_transforms_and_compiles() {
    use glow::HasContext;
    use portloss::webgl1::angle::{translate, Stage};
    use portloss::webgl1::precision::{transform_to, StageModel};
    let ctx = context(ProfileKind::Webgl1);
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/webgl1-cts/cases.jsonl"
    ))
    .unwrap();
    let (mut compiled, mut driver_lacks) = (0, 0);
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let case: serde_json::Value = serde_json::from_str(line).unwrap();
        let id = case["id"].as_str().unwrap();
        let stage = Stage::parse(case["stage"].as_str().unwrap()).unwrap();
        let exts: Vec<Extension> = case["extensions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| Extension::from_name(e.as_str().unwrap()).unwrap())
            .collect();
        let tier = Tier::min().with_extensions(&exts);
        let Ok(t) = translate(stage, id, case["source"].as_str().unwrap(), &tier, &exts) else {
            continue;
        };
        let compile = |code: &str| unsafe {
            let shader = ctx.gl.create_shader(stage.gl_enum()).unwrap();
            ctx.gl.shader_source(shader, code);
            ctx.gl.compile_shader(shader);
            let ok = ctx.gl.get_shader_compile_status(shader);
            let log = ctx.gl.get_shader_info_log(shader);
            ctx.gl.delete_shader(shader);
            ok.then_some(()).ok_or(log)
        };
        if let Err(log) = compile(&t.code) {
            // The driver cannot take ANGLE's translation as it is (this Mesa's ES context has
            // no GL_EXT_shader_texture_lod, for one): nothing for the transform to answer for.
            println!(
                "{id}: the driver refuses ANGLE's own translation: {}",
                log.trim()
            );
            driver_lacks += 1;
            continue;
        }
        for switch in [PrecisionSwitch::Tier, PrecisionSwitch::Fp32] {
            for language in [DriverEssl::V100, DriverEssl::V300] {
                let model = StageModel::of(&tier, stage, switch);
                let code = transform_to(&t.code, stage, &model, language)
                    .unwrap_or_else(|e| panic!("{id} ({switch:?}, {language:?}): {e}\n{}", t.code));
                if let Err(log) = compile(&code) {
                    panic!("{id} ({switch:?}, {language:?}) does not compile:\n{log}\n{code}");
                }
                compiled += 1;
            }
        }
    }
    println!("{compiled} transformed conformance shaders compiled, {driver_lacks} cases skipped");
    assert!(compiled > 200, "only {compiled} cases compiled");
}

/// The values the rounding is checked on, 256×256×4 of them: in every fp32 binade from below
/// binary16's smallest subnormal to above its largest value, each of the 2048 steps of 2^-11 of
/// the significand (a binary16 value at even steps, a tie at odd ones) and the same plus one
/// fp32 ulp (just above the tie), negated; then ±0, ±infinity, the clamp's neighbours, a NaN, and
/// pseudo-random bit patterns (no fp32 subnormals: a driver may flush those on upload).
fn rounding_inputs() -> Vec<f32> {
    let mut v = Vec::new();
    for e in 97u32..=143 {
        for k in 0u32..2048 {
            v.push(f32::from_bits((e << 23) | (k << 12)));
            v.push(-f32::from_bits((e << 23) | (k << 12) | 1));
        }
    }
    v.extend([
        0.0,
        -0.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
        65504.0,
        65519.996,
        65520.0,
        -65520.0,
        f32::NAN,
    ]);
    let mut x = 0x2545_f491_4f6c_dd1du64;
    while v.len() < 256 * 256 * 4 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let bits = (x >> 32) as u32;
        if bits & 0x7F80_0000 != 0 {
            v.push(f32::from_bits(bits));
        }
    }
    v
}

/// A texture lookup on a lowp sampler at `min` is rounded once on its way to the mediump
/// `gl_FragColor`: drawn over a 256×256 RGBA32F texture of [`rounding_inputs`], ESSL 3.00's
/// `pl_h` reads back [`round_fp16`]'s bits for every value, NaN a NaN and −0 −0. The ESSL 1.00
/// binade search gives the same bits but for those two, which it leaves to the driver: a NaN
/// goes through `min(abs(x), 65504.0)`, and a zero takes the sign of `sign(x)`, which is +0 for
/// −0 on this Mesa (measured), so there only the value is asked for.
#[test]
fn either_printed_rounding_is_round_fp16_to_the_bit() {
    let inputs = rounding_inputs();
    let bytes: Vec<u8> = inputs.iter().flat_map(|v| v.to_le_bytes()).collect();
    let fs = "precision mediump float; uniform sampler2D s;
        void main() { gl_FragColor = texture2D(s, gl_FragCoord.xy / 256.0); }";
    let ctx = context(ProfileKind::Webgl1);
    for language in [DriverEssl::V300, DriverEssl::V100] {
        let tier = with_float_targets(Tier::min());
        let mut g = probe_gate_sized(&ctx, tier, PrecisionSwitch::Tier, 256);
        if language == DriverEssl::V300 {
            assert_eq!(
                g.driver_essl(),
                language,
                "this ES 3 context gets ESSL 3.00"
            );
        }
        g.set_driver_essl(language).unwrap();
        g.active_texture(1).unwrap();
        let tex = g.create_texture().unwrap();
        g.bind_texture(glow::TEXTURE_2D, Some(tex)).unwrap();
        for (p, v) in [
            (glow::TEXTURE_MIN_FILTER, glow::NEAREST),
            (glow::TEXTURE_MAG_FILTER, glow::NEAREST),
        ] {
            g.tex_parameter_i(glow::TEXTURE_2D, p, v).unwrap();
        }
        g.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            glow::RGBA,
            256,
            256,
            glow::RGBA,
            glow::FLOAT,
            Some(&bytes),
        )
        .unwrap();
        let program = g
            .create_program(
                ShaderFile {
                    label: "round.vert",
                    source: VS,
                },
                ShaderFile {
                    label: "round.frag",
                    source: fs,
                },
                &["p"],
            )
            .unwrap_or_else(|e| panic!("{e:#}"));
        g.use_program(Some(program));
        let loc = g.get_uniform_location(program, "s");
        g.uniform_1_i(loc.as_ref(), 1).unwrap();
        g.draw_arrays(glow::TRIANGLES, 0, 3).unwrap();
        let got = g.read_pixels_rgba_f32(0, 0, 256, 256).unwrap();
        let mut wrong = Vec::new();
        for (x, y) in inputs.iter().zip(&got) {
            let want = round_fp16(*x);
            let ok = match language {
                DriverEssl::V300 if x.is_nan() => y.is_nan(),
                DriverEssl::V100 if x.is_nan() => true,
                DriverEssl::V100 if *x == 0.0 => *y == 0.0,
                _ => y.to_bits() == want.to_bits(),
            };
            if !ok {
                wrong.push((*x, *y, want));
            }
        }
        assert!(
            wrong.is_empty(),
            "{language:?}: {} of {} values are not round_fp16's, e.g. (input, read, round_fp16) {:?}",
            wrong.len(),
            inputs.len(),
            &wrong[..wrong.len().min(8)]
        );
    }
}

/// Every pass's read-back as bits, by pass.
fn pass_bits(r: &crate::support::ao::AoRun) -> [(&'static str, Vec<u32>); 6] {
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
    let g = &r.gbuffer;
    let normals: Vec<f32> = g.normals.iter().flat_map(|n| n.to_array()).collect();
    [
        ("geometry normals", bits(&normals)),
        ("geometry depth", bits(&g.depth)),
        ("linearize-depth", bits(&r.depth)),
        ("method", bits(&r.unblurred)),
        ("blur", bits(&r.ao)),
        ("composite", bits(&r.final_image.rgba)),
    ]
}

/// The ESSL 3.00 rounding the gate prints on this ES 3 context (integer operations on the bits)
/// against the ESSL 1.00 binade search it replaced, kept as the reference: every pass of `hall`
/// at 640×360 reads back the same bits with either, for every method at `min` and `mobile`, and
/// at both with float targets granted (the G-buffer and AO then hold the fp16 values unpacked,
/// not through RGBA8). The one difference allowed is the sign of a zero: the binade search
/// rounds −0 to the driver's `sign(-0.0)`, +0 on this Mesa, where binary16 and ESSL 3.00's
/// rounding keep −0 ([`either_printed_rounding_is_round_fp16_to_the_bit`]). Measured: 7512 of
/// the float-target G-buffer's normal components are −0 against +0, nothing else differs in any
/// pass, and no later pass changes by a bit.
#[test]
fn every_hall_pass_reads_back_the_same_bits_with_either_printed_rounding() {
    use crate::support::ao::{hall, render_ao};
    use portloss::passes::ao::AoParams;
    use portloss::scene::AoMethod;
    let (mesh, camera) = hall();
    let params = AoParams::default();
    let tiers = [
        Tier::min(),
        Tier::mobile(),
        with_float_targets(Tier::min()),
        with_float_targets(Tier::mobile()),
    ];
    let mut failed = Vec::new();
    for (t, tier) in tiers.iter().enumerate() {
        for method in AoMethod::ALL {
            let what = format!("{} (float targets: {}) {method}", tier.name, t >= 2);
            let mut runs = Vec::new();
            for language in [DriverEssl::V300, DriverEssl::V100] {
                let ctx = context(ProfileKind::Webgl1);
                let mut gpu = Webgl1Gpu::new(ctx.gl.clone(), tier.clone()).unwrap();
                if language == DriverEssl::V300 {
                    assert_eq!(gpu.gate().driver_essl(), language, "this ES 3 context");
                }
                gpu.gate().set_driver_essl(language).unwrap();
                let run = render_ao(&mut gpu, &mesh, &camera, (640, 360), method, &params, 1)
                    .unwrap_or_else(|e| panic!("{what} {language:?}: {e:#}"));
                let n = run.unblurred.len() as f64;
                let mean = run.unblurred.iter().map(|&v| v as f64).sum::<f64>() / n;
                assert!(
                    mean < 0.95,
                    "{what}: the hall is occluded (mean raw AO {mean})"
                );
                runs.push(pass_bits(&run));
            }
            for ((pass, new), (_, old)) in runs[0].iter().zip(&runs[1]) {
                assert_eq!(new.len(), old.len(), "{what} {pass}");
                let differ: Vec<usize> = (0..new.len()).filter(|&i| new[i] != old[i]).collect();
                let zero_signs = differ
                    .iter()
                    .filter(|&&i| (new[i] | old[i]) & 0x7FFF_FFFF == 0)
                    .count();
                eprintln!(
                    "{what} {pass}: {} of {} differ, {zero_signs} of them only in the sign of zero{}",
                    differ.len(),
                    new.len(),
                    differ
                        .iter()
                        .find(|&&i| (new[i] | old[i]) & 0x7FFF_FFFF != 0)
                        .map(|&i| format!(
                            "; first other at {i}: {:e} against {:e}",
                            f32::from_bits(new[i]),
                            f32::from_bits(old[i])
                        ))
                        .unwrap_or_default()
                );
                if differ.len() > zero_signs {
                    failed.push(format!("{what} {pass}"));
                }
            }
        }
    }
    assert!(
        failed.is_empty(),
        "passes whose bits differ beyond the sign of a zero: {failed:?}"
    );
}
