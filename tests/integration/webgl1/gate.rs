//! The WebGL 1 gate on a real headless GLES context (llvmpipe): what a page may not do is refused
//! with the call, the rule (asserted by its id in `webgl1::rules`) and the tier named; what it may
//! do reaches the driver.

use portloss::context::{GlContext, Headless};
use portloss::profile::{Extension, ProfileKind, Tier};
use portloss::webgl1::angle::ShaderError;
use portloss::webgl1::gate::{Gate, GateError, ShaderFile};

fn webgl1() -> GlContext {
    let headless = Headless::open().expect("EGL device display");
    headless.create(ProfileKind::Webgl1).expect("GLES context")
}

fn gate(ctx: &GlContext, tier: Tier) -> Gate {
    ctx.make_current().unwrap();
    Gate::new(ctx.gl.clone(), tier)
}

/// The gate refused `call` under `tier` citing rule `rule_id`; the message names all of them. The
/// error is returned so that a test can check the values its `detail` names.
fn expect_rule(result: Result<(), GateError>, call: &str, rule_id: &str, tier: &str) -> GateError {
    let e = result.expect_err("the gate should refuse this");
    assert!(
        e.call.contains(call),
        "call `{}` should name {call}",
        e.call
    );
    assert_eq!(e.rule.id, rule_id, "{e}");
    assert_eq!(e.tier, tier);
    let text = e.to_string();
    for part in [
        tier,
        call,
        &e.detail,
        e.rule.id,
        e.rule.section,
        e.rule.text,
    ] {
        assert!(text.contains(part), "`{part}` missing from: {text}");
    }
    e
}

/// `expect_rule`, and the detail names `value` (a limit, an extension, a size).
fn expect_rule_naming(
    result: Result<(), GateError>,
    call: &str,
    rule_id: &str,
    tier: &str,
    value: &str,
) {
    let e = expect_rule(result, call, rule_id, tier);
    assert!(
        e.detail.contains(value),
        "detail `{}` should name {value}",
        e.detail
    );
}

#[test]
fn both_contexts_come_up_in_one_process() {
    let headless = Headless::open().unwrap();
    let gl4 = headless.create(ProfileKind::Gl4).unwrap();
    let es = headless.create(ProfileKind::Webgl1).unwrap();
    gl4.make_current().unwrap();
    assert!(
        gl4.version.starts_with("4.5"),
        "gl4 context: {}",
        gl4.version
    );
    es.make_current().unwrap();
    assert!(
        es.version.starts_with("OpenGL ES"),
        "webgl1 context: {}",
        es.version
    );
    // Switching back works: the two contexts live side by side.
    gl4.make_current().unwrap();
}

#[test]
fn float_texture_needs_the_extension_the_min_tier_lacks() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    assert!(
        !g.get_extension(Extension::OES_texture_float),
        "min grants no extensions"
    );
    let t = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    let r = g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        4,
        4,
        glow::RGBA,
        glow::FLOAT,
        None,
    );
    expect_rule_naming(
        r,
        "texImage2D",
        "extension-not-granted",
        "min",
        "OES_texture_float",
    );
    // RGBA8 is always allowed.
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        4,
        4,
        glow::RGBA,
        glow::UNSIGNED_BYTE,
        None,
    )
    .unwrap();
}

#[test]
fn granted_extensions_still_have_to_be_asked_for() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::desktop());
    let t = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    let r = g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        4,
        4,
        glow::RGBA,
        glow::FLOAT,
        None,
    );
    expect_rule_naming(
        r,
        "texImage2D",
        "extension-not-enabled",
        "desktop",
        "getExtension('OES_texture_float')",
    );
    assert!(g.get_extension(Extension::OES_texture_float));
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        4,
        4,
        glow::RGBA,
        glow::FLOAT,
        None,
    )
    .unwrap();
}

#[test]
fn texture_rules() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    let t = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    expect_rule(
        g.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            glow::RGBA8,
            4,
            4,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            None,
        ),
        "texImage2D",
        "unsized-formats",
        "min",
    );
    expect_rule_naming(
        g.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            glow::RGBA,
            8192,
            4,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            None,
        ),
        "texImage2D",
        "max-texture-size",
        "min",
        "MAX_TEXTURE_SIZE 4096",
    );
    expect_rule(
        g.tex_image_2d(
            glow::TEXTURE_2D,
            1,
            glow::RGBA,
            3,
            3,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            None,
        ),
        "texImage2D",
        "npot-no-mipmaps",
        "min",
    );
    expect_rule_naming(
        g.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            glow::DEPTH_COMPONENT,
            4,
            4,
            glow::DEPTH_COMPONENT,
            glow::UNSIGNED_INT,
            None,
        ),
        "texImage2D",
        "extension-not-granted",
        "min",
        "WEBGL_depth_texture",
    );
    expect_rule(
        g.bind_texture(glow::TEXTURE_2D_ARRAY, Some(t)),
        "bindTexture",
        "no-texture-arrays",
        "min",
    );
    expect_rule_naming(
        g.active_texture(8),
        "activeTexture",
        "texture-unit-range",
        "min",
        "MAX_COMBINED_TEXTURE_IMAGE_UNITS 8",
    );
}

#[test]
fn depth_textures_take_no_data_even_when_granted() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::desktop());
    assert!(g.get_extension(Extension::WEBGL_depth_texture));
    let t = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    let data = [0u8; 64];
    expect_rule(
        g.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            glow::DEPTH_COMPONENT,
            4,
            4,
            glow::DEPTH_COMPONENT,
            glow::UNSIGNED_INT,
            Some(&data),
        ),
        "texImage2D",
        "depth-texture-upload",
        "desktop",
    );
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::DEPTH_COMPONENT,
        4,
        4,
        glow::DEPTH_COMPONENT,
        glow::UNSIGNED_INT,
        None,
    )
    .unwrap();
}

#[test]
fn buffer_and_attribute_rules() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    let b = g.create_buffer().unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, Some(b)).unwrap();
    expect_rule_naming(
        g.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(b)),
        "bindBuffer",
        "buffer-target-fixed",
        "min",
        "ARRAY_BUFFER",
    );
    expect_rule(
        g.bind_buffer(glow::UNIFORM_BUFFER, Some(b)),
        "bindBuffer",
        "buffer-targets",
        "min",
    );
    g.buffer_data(glow::ARRAY_BUFFER, &[0u8; 1024], glow::STATIC_DRAW)
        .unwrap();
    expect_rule_naming(
        g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 256, 0),
        "vertexAttribPointer",
        "max-stride",
        "min",
        "256",
    );
    expect_rule_naming(
        g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 12, 2),
        "vertexAttribPointer",
        "offset-alignment",
        "min",
        "type size 4",
    );
    expect_rule_naming(
        g.vertex_attrib_pointer(8, 3, glow::FLOAT, false, 12, 0),
        "vertexAttribPointer",
        "max-vertex-attribs",
        "min",
        "MAX_VERTEX_ATTRIBS 8",
    );
    g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 12, 0)
        .unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, None).unwrap();
    expect_rule(
        g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 12, 0),
        "vertexAttribPointer",
        "no-client-arrays",
        "min",
    );
}

const VS: &str =
    "attribute vec2 aCorner;\nvoid main() { gl_Position = vec4(aCorner, 0.0, 1.0); }\n";
const FS_TEX: &str = "precision mediump float;\nuniform sampler2D uTex;\nvoid main() { gl_FragColor = texture2D(uTex, vec2(0.5)); }\n";

#[test]
fn uint_indices_need_oes_element_index_uint() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    let fs = "precision mediump float;\nvoid main() { gl_FragColor = vec4(1.0); }\n";
    let p = g
        .create_program(
            ShaderFile {
                label: "t.vert",
                source: VS,
            },
            ShaderFile {
                label: "t.frag",
                source: fs,
            },
            &["aCorner"],
        )
        .unwrap();
    g.use_program(Some(p));
    let v = g.create_buffer().unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, Some(v)).unwrap();
    g.buffer_data(glow::ARRAY_BUFFER, &[0u8; 24], glow::STATIC_DRAW)
        .unwrap();
    g.enable_vertex_attrib_array(0).unwrap();
    g.vertex_attrib_pointer(0, 2, glow::FLOAT, false, 8, 0)
        .unwrap();
    let i = g.create_buffer().unwrap();
    g.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(i)).unwrap();
    g.buffer_data(glow::ELEMENT_ARRAY_BUFFER, &[0u8; 12], glow::STATIC_DRAW)
        .unwrap();
    expect_rule_naming(
        g.draw_elements(glow::TRIANGLES, 3, glow::UNSIGNED_INT, 0),
        "drawElements",
        "extension-not-granted",
        "min",
        "OES_element_index_uint",
    );
    expect_rule_naming(
        g.draw_elements(glow::TRIANGLES, 12, glow::UNSIGNED_SHORT, 0),
        "drawElements",
        "index-buffer-bounds",
        "min",
        "12-byte",
    );
    expect_rule(
        g.draw_arrays(glow::PATCHES, 0, 3),
        "drawArrays",
        "primitive-modes",
        "min",
    );
    g.draw_elements(glow::TRIANGLES, 3, glow::UNSIGNED_SHORT, 0)
        .unwrap();
}

#[test]
fn npot_texture_with_repeat_is_refused_at_draw_not_sampled_black() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    let p = g
        .create_program(
            ShaderFile {
                label: "t.vert",
                source: VS,
            },
            ShaderFile {
                label: "t.frag",
                source: FS_TEX,
            },
            &["aCorner"],
        )
        .unwrap();
    g.use_program(Some(p));
    let loc = g.get_uniform_location(p, "uTex");
    assert!(loc.is_some(), "the page's uniform name maps to ANGLE's");
    g.uniform_1_i(loc.as_ref(), 0).unwrap();
    let t = g.create_texture().unwrap();
    g.active_texture(0).unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        3,
        5,
        glow::RGBA,
        glow::UNSIGNED_BYTE,
        None,
    )
    .unwrap();
    g.tex_parameter_i(glow::TEXTURE_2D, glow::TEXTURE_MIN_FILTER, glow::NEAREST)
        .unwrap();
    let v = g.create_buffer().unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, Some(v)).unwrap();
    g.buffer_data(glow::ARRAY_BUFFER, &[0u8; 24], glow::STATIC_DRAW)
        .unwrap();
    g.enable_vertex_attrib_array(0).unwrap();
    g.vertex_attrib_pointer(0, 2, glow::FLOAT, false, 8, 0)
        .unwrap();
    expect_rule_naming(
        g.draw_arrays(glow::TRIANGLES, 0, 3),
        "drawArrays",
        "npot-needs-clamp",
        "min",
        "3x5",
    );
    g.tex_parameter_i(glow::TEXTURE_2D, glow::TEXTURE_WRAP_S, glow::CLAMP_TO_EDGE)
        .unwrap();
    g.tex_parameter_i(glow::TEXTURE_2D, glow::TEXTURE_WRAP_T, glow::CLAMP_TO_EDGE)
        .unwrap();
    g.draw_arrays(glow::TRIANGLES, 0, 3).unwrap();
}

#[test]
fn draw_buffers_and_extra_attachments_need_webgl_draw_buffers() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    let fb = g.create_framebuffer().unwrap();
    g.bind_framebuffer(Some(fb));
    let t = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        4,
        4,
        glow::RGBA,
        glow::UNSIGNED_BYTE,
        None,
    )
    .unwrap();
    expect_rule_naming(
        g.framebuffer_texture_2d(glow::COLOR_ATTACHMENT1, Some(t)),
        "framebufferTexture2D",
        "extension-not-granted",
        "min",
        "WEBGL_draw_buffers",
    );
    expect_rule_naming(
        g.draw_buffers_webgl(&[glow::COLOR_ATTACHMENT0]),
        "drawBuffersWEBGL",
        "extension-not-granted",
        "min",
        "WEBGL_draw_buffers",
    );

    let mut d = gate(&ctx, Tier::desktop());
    assert!(d.get_extension(Extension::WEBGL_draw_buffers));
    let fb = d.create_framebuffer().unwrap();
    d.bind_framebuffer(Some(fb));
    expect_rule_naming(
        d.draw_buffers_webgl(&[glow::COLOR_ATTACHMENT0; 9]),
        "drawBuffersWEBGL",
        "max-draw-buffers",
        "desktop",
        "MAX_DRAW_BUFFERS_WEBGL 8",
    );
    expect_rule(
        d.draw_buffers_webgl(&[glow::COLOR_ATTACHMENT1]),
        "drawBuffersWEBGL",
        "draw-buffers-order",
        "desktop",
    );
}

#[test]
fn float_colour_attachment_is_not_renderable_without_webgl_color_buffer_float() {
    let ctx = webgl1();
    let mut tier = Tier::min();
    tier.name = "float-textures-only".into();
    tier.extensions.push(Extension::OES_texture_float);
    let mut g = gate(&ctx, tier);
    assert!(g.get_extension(Extension::OES_texture_float));
    let fb = g.create_framebuffer().unwrap();
    g.bind_framebuffer(Some(fb));
    let t = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        4,
        4,
        glow::RGBA,
        glow::FLOAT,
        None,
    )
    .unwrap();
    g.framebuffer_texture_2d(glow::COLOR_ATTACHMENT0, Some(t))
        .unwrap();
    expect_rule_naming(
        g.check_framebuffer_status(),
        "checkFramebufferStatus",
        "color-renderable",
        "float-textures-only",
        "WEBGL_color_buffer_float",
    );
}

#[test]
fn shader_errors_reach_the_caller_with_file_and_rule() {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    let fs = "precision mediump float;\nvoid main() {\n  float x = 0.0;\n  while (x < 1.0) { x += 0.1; }\n  gl_FragColor = vec4(x);\n}\n";
    let err = g
        .create_program(
            ShaderFile {
                label: "glsl_es2/t.vert",
                source: VS,
            },
            ShaderFile {
                label: "glsl_es2/loop.frag",
                source: fs,
            },
            &["aCorner"],
        )
        .map(|_| ())
        .unwrap_err();
    let shader = err
        .downcast_ref::<ShaderError>()
        .unwrap_or_else(|| panic!("a shader error: {err}"));
    assert_eq!(shader.rule.map(|r| r.id), Some("loops-for-only"), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("glsl_es2/loop.frag:4"),
        "file and line: {text}"
    );
    assert!(text.contains("loops-for-only"), "the rule: {text}");
}

#[test]
fn shader_precision_formats_come_from_the_tier() {
    let ctx = webgl1();
    let formats = |tier: Tier| {
        let g = gate(&ctx, tier);
        let mut all = Vec::new();
        for stage in [glow::VERTEX_SHADER, glow::FRAGMENT_SHADER] {
            for ty in [
                glow::HIGH_FLOAT,
                glow::MEDIUM_FLOAT,
                glow::LOW_FLOAT,
                glow::HIGH_INT,
                glow::MEDIUM_INT,
                glow::LOW_INT,
            ] {
                let f = g.get_shader_precision_format(stage, ty).unwrap();
                all.push([f.range_min, f.range_max, f.precision]);
            }
        }
        all
    };
    let desktop = formats(Tier::desktop());
    for (i, f) in desktop.iter().enumerate() {
        let want = if i % 6 < 3 {
            [127, 127, 23]
        } else {
            [31, 30, 0]
        };
        assert_eq!(*f, want, "desktop format {i}");
    }
    let mobile = formats(Tier::mobile());
    assert_eq!(mobile[0], [127, 127, 23], "vertex highp float");
    assert_eq!(mobile[1], [15, 15, 10], "vertex mediump float");
    assert_eq!(mobile[6], [0, 0, 0], "fragment highp float: not supported");
    assert_eq!(mobile[7], [15, 15, 10], "fragment mediump float");
    assert_eq!(mobile[9], [0, 0, 0], "fragment highp int: not supported");
    // min: the GLSL ES 1.00 §4.5.2 minimums.
    let min = formats(Tier::min());
    assert_eq!(
        &min[..6],
        &[
            [62, 62, 16],
            [14, 14, 10],
            [1, 1, 8],
            [16, 16, 0],
            [10, 10, 0],
            [8, 8, 0]
        ]
    );
    assert_eq!(min[6], [0, 0, 0]);

    let g = gate(&ctx, Tier::min());
    let refuse = |stage, ty| g.get_shader_precision_format(stage, ty).map(|_| ());
    expect_rule_naming(
        refuse(glow::GEOMETRY_SHADER, glow::HIGH_FLOAT),
        "getShaderPrecisionFormat",
        "precision-format-enums",
        "min",
        "shadertype 0x8DD9",
    );
    expect_rule_naming(
        refuse(glow::FRAGMENT_SHADER, glow::FLOAT),
        "getShaderPrecisionFormat(FRAGMENT_SHADER, FLOAT)",
        "precision-format-enums",
        "min",
        "precisiontype FLOAT",
    );
}

/// WebGL 1.0 §6.44 allows `__` in shader names (the ANGLE in mozangle does not, portloss hides
/// them from it): a program whose attribute, uniform and varying have `__` links on the driver,
/// its uniform is found by the page's name, and it draws what it says, as the same program with
/// plain names does.
#[test]
fn double_underscore_names_link_and_draw_by_the_pages_names() {
    assert_eq!(
        draw_named("a__corner", "u__color", "v__k"),
        vec![0, 255, 0, 255]
    );
    assert_eq!(draw_named("aCorner", "uColor", "vK"), vec![0, 255, 0, 255]);
}

/// One pixel drawn green by a program with these attribute, uniform and varying names.
fn draw_named(attribute: &str, uniform: &str, varying: &str) -> Vec<u8> {
    let ctx = webgl1();
    let mut g = gate(&ctx, Tier::min());
    let vs = format!("attribute vec2 {attribute};\nvarying float {varying};\nvoid main() {{ {varying} = 0.5; gl_Position = vec4({attribute}, 0.0, 1.0); }}\n");
    let fs = format!("precision mediump float;\nuniform vec4 {uniform};\nvarying float {varying};\nvoid main() {{ gl_FragColor = {uniform} * ({varying} * 2.0); }}\n");
    let fb = g.create_framebuffer().unwrap();
    g.bind_framebuffer(Some(fb));
    let t = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(t)).unwrap();
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        1,
        1,
        glow::RGBA,
        glow::UNSIGNED_BYTE,
        None,
    )
    .unwrap();
    g.framebuffer_texture_2d(glow::COLOR_ATTACHMENT0, Some(t))
        .unwrap();
    let p = g
        .create_program(
            ShaderFile {
                label: "u.vert",
                source: &vs,
            },
            ShaderFile {
                label: "u.frag",
                source: &fs,
            },
            &[attribute],
        )
        .unwrap();
    g.use_program(Some(p));
    let loc = g.get_uniform_location(p, uniform);
    assert!(loc.is_some(), "the page's uniform name {uniform} is found");
    g.uniform_4_f(loc.as_ref(), [0.0, 1.0, 0.0, 1.0]);
    let v = g.create_buffer().unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, Some(v)).unwrap();
    let big: [f32; 6] = [-1.0, -1.0, 3.0, -1.0, -1.0, 3.0];
    let bytes: Vec<u8> = big.iter().flat_map(|f| f.to_le_bytes()).collect();
    g.buffer_data(glow::ARRAY_BUFFER, &bytes, glow::STATIC_DRAW)
        .unwrap();
    g.enable_vertex_attrib_array(0).unwrap();
    g.vertex_attrib_pointer(0, 2, glow::FLOAT, false, 8, 0)
        .unwrap();
    g.viewport(0, 0, 1, 1).unwrap();
    g.draw_arrays(glow::TRIANGLES, 0, 3).unwrap();
    g.read_pixels_rgba8(0, 0, 1, 1).unwrap()
}
