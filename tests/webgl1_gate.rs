//! The WebGL 1 gate on a real headless GLES context (llvmpipe): what a page may not do is refused
//! with the call, the rule and the tier named; what it may do reaches the driver.

use portloss::context::{GlContext, Headless};
use portloss::profile::{Extension, ProfileKind, Tier};
use portloss::webgl1::gate::{Gate, GateError, ShaderFile};

fn webgl1() -> GlContext {
    let headless = Headless::open().expect("EGL device display");
    headless.create(ProfileKind::Webgl1).expect("GLES context")
}

fn gate(ctx: &GlContext, tier: Tier) -> Gate {
    ctx.make_current().unwrap();
    Gate::new(ctx.gl.clone(), tier)
}

fn expect_rule(result: Result<(), GateError>, call: &str, rule: &str, tier: &str) {
    let e = result.expect_err("the gate should refuse this");
    assert!(
        e.call.contains(call),
        "call `{}` should name {call}",
        e.call
    );
    assert!(e.rule.contains(rule), "rule `{}` should say {rule}", e.rule);
    assert_eq!(e.tier, tier);
    let text = e.to_string();
    assert!(text.contains(tier) && text.contains(call), "{text}");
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
    expect_rule(
        r,
        "texImage2D",
        "OES_texture_float, which this tier does not grant",
        "min",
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
    expect_rule(
        r,
        "texImage2D",
        "getExtension('OES_texture_float')",
        "desktop",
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
        "internalformat must equal format",
        "min",
    );
    expect_rule(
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
        "MAX_TEXTURE_SIZE 4096",
        "min",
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
        "power-of-two",
        "min",
    );
    expect_rule(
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
        "WEBGL_depth_texture",
        "min",
    );
    expect_rule(
        g.bind_texture(glow::TEXTURE_2D_ARRAY, Some(t)),
        "bindTexture",
        "texture arrays",
        "min",
    );
    expect_rule(
        g.active_texture(8),
        "activeTexture",
        "MAX_COMBINED_TEXTURE_IMAGE_UNITS 8",
        "min",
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
        "no data",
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
    expect_rule(
        g.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(b)),
        "bindBuffer",
        "first bound",
        "min",
    );
    expect_rule(
        g.bind_buffer(glow::UNIFORM_BUFFER, Some(b)),
        "bindBuffer",
        "ARRAY_BUFFER and ELEMENT_ARRAY_BUFFER",
        "min",
    );
    g.buffer_data(glow::ARRAY_BUFFER, &[0u8; 1024], glow::STATIC_DRAW)
        .unwrap();
    expect_rule(
        g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 256, 0),
        "vertexAttribPointer",
        "stride must be 0 to 255",
        "min",
    );
    expect_rule(
        g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 12, 2),
        "vertexAttribPointer",
        "multiples of the type size 4",
        "min",
    );
    expect_rule(
        g.vertex_attrib_pointer(8, 3, glow::FLOAT, false, 12, 0),
        "vertexAttribPointer",
        "MAX_VERTEX_ATTRIBS 8",
        "min",
    );
    g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 12, 0)
        .unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, None).unwrap();
    expect_rule(
        g.vertex_attrib_pointer(0, 3, glow::FLOAT, false, 12, 0),
        "vertexAttribPointer",
        "no client-side arrays",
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
    expect_rule(
        g.draw_elements(glow::TRIANGLES, 3, glow::UNSIGNED_INT, 0),
        "drawElements",
        "OES_element_index_uint",
        "min",
    );
    expect_rule(
        g.draw_elements(glow::TRIANGLES, 12, glow::UNSIGNED_SHORT, 0),
        "drawElements",
        "past the end",
        "min",
    );
    expect_rule(
        g.draw_arrays(glow::PATCHES, 0, 3),
        "drawArrays",
        "primitive mode",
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
    expect_rule(
        g.draw_arrays(glow::TRIANGLES, 0, 3),
        "drawArrays",
        "NPOT textures need CLAMP_TO_EDGE",
        "min",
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
    expect_rule(
        g.framebuffer_texture_2d(glow::COLOR_ATTACHMENT1, Some(t)),
        "framebufferTexture2D",
        "WEBGL_draw_buffers",
        "min",
    );
    expect_rule(
        g.draw_buffers_webgl(&[glow::COLOR_ATTACHMENT0]),
        "drawBuffersWEBGL",
        "WEBGL_draw_buffers",
        "min",
    );

    let mut d = gate(&ctx, Tier::desktop());
    assert!(d.get_extension(Extension::WEBGL_draw_buffers));
    let fb = d.create_framebuffer().unwrap();
    d.bind_framebuffer(Some(fb));
    expect_rule(
        d.draw_buffers_webgl(&[glow::COLOR_ATTACHMENT0; 9]),
        "drawBuffersWEBGL",
        "MAX_DRAW_BUFFERS_WEBGL 8",
        "desktop",
    );
    expect_rule(
        d.draw_buffers_webgl(&[glow::COLOR_ATTACHMENT1]),
        "drawBuffersWEBGL",
        "NONE or COLOR_ATTACHMENT0",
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
    expect_rule(
        g.check_framebuffer_status(),
        "checkFramebufferStatus",
        "WEBGL_color_buffer_float",
        "float-textures-only",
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
        .unwrap_err()
        .to_string();
    assert!(err.contains("glsl_es2/loop.frag:4"), "file and line: {err}");
    assert!(err.contains("Appendix A"), "the rule: {err}");
}
