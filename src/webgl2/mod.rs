//! The WebGL 2 profile's gate (issue 13, begun): what a WebGL 2.0 page may use, checked where
//! the webgl2 backend ([`crate::render::native`]) creates what the passes ask for.
//!
//! WebGL 2.0 is OpenGL ES 3.0 with WebGL's rules, so the passes use what ES 3.0 has and WebGL 1
//! lacks: `texelFetch`, texture arrays written a layer per colour attachment
//! (`framebufferTextureLayer`; ES 3.0 has no layered rendering), MRT, 32-bit indices; float
//! targets only through EXT_color_buffer_float. Each shader is validated by ANGLE with the
//! WebGL 2 spec and the tier's limits before the driver sees it ([`validate`]); each target,
//! array and attachment count against the tier ([`Webgl2Tier`]). Unlike the webgl1 gate this is
//! not an emulator of every call: the driver is an OpenGL ES 3.2 context, which runs what WebGL 2
//! allows as WebGL 2 would.

pub mod check;
pub use crate::profile::webgl2_tier as tier;

pub use tier::{Webgl2Extension, Webgl2Tier};

use crate::shaders::ShaderSource;
use crate::webgl1::angle::{self, ShaderError, Stage};
use crate::webgl1::rules::Rule;
use mozangle::shaders::BuiltInResources;

pub const SHADER: Rule = Rule {
    id: "webgl2-shader",
    section: "WebGL 2.0 §4.3 Supported GLSL Constructs; GLSL ES 3.00",
    text: "a WebGL 2 shader is GLSL ES 3.00 (or 1.00) as ANGLE validates it with the WebGL 2 \
          spec and the implementation's limits",
};
pub const NO_TESSELLATION: Rule = Rule {
    id: "webgl2-no-tessellation",
    section: "OpenGL ES 3.0.6 §2.11; WebGL 2.0 §4.3",
    text: "WebGL 2 has vertex and fragment shaders only: no tessellation (nor geometry, nor \
          compute) stages, no PATCHES primitive",
};
pub const FLOAT_RENDER_TARGET: Rule = Rule {
    id: "webgl2-float-render-target",
    section: "OpenGL ES 3.0.6 Table 3.13; EXT_color_buffer_float",
    text: "float formats (R32F, RGBA32F, ...) are colour-renderable only with \
          EXT_color_buffer_float",
};
pub const LIMIT: Rule = Rule {
    id: "webgl2-limit",
    section: "OpenGL ES 3.0.6 Tables 6.31-6.35; tier",
    text: "sizes, layers, colour attachments and draw buffers at most the implementation's \
          (the tier's) MAX_TEXTURE_SIZE, MAX_ARRAY_TEXTURE_LAYERS, MAX_COLOR_ATTACHMENTS, \
          MAX_DRAW_BUFFERS",
};

/// The text of a rule broken: `message [rule: ...]`.
pub fn refusal(message: impl std::fmt::Display, rule: &Rule) -> anyhow::Error {
    anyhow::anyhow!("webgl2: {message} [rule: {rule}]")
}

/// `ShBuiltInResources` for a WebGL 2 tier.
pub fn resources(tier: &Webgl2Tier) -> BuiltInResources {
    let mut r = BuiltInResources::default();
    let int = |v: u32| v.min(i32::MAX as u32) as i32;
    r.MaxVertexAttribs = int(tier.max_vertex_attribs);
    r.MaxVertexUniformVectors = int(tier.max_vertex_uniform_vectors);
    r.MaxVaryingVectors = int(tier.max_varying_vectors);
    r.MaxVertexTextureImageUnits = int(tier.max_vertex_texture_image_units);
    r.MaxCombinedTextureImageUnits = int(tier.max_combined_texture_image_units);
    r.MaxTextureImageUnits = int(tier.max_texture_image_units);
    r.MaxFragmentUniformVectors = int(tier.max_fragment_uniform_vectors);
    r.MaxDrawBuffers = int(tier.max_draw_buffers);
    r.MaxVertexOutputVectors = int(tier.max_vertex_output_components / 4);
    r.MaxFragmentInputVectors = int(tier.max_fragment_input_components / 4);
    // GLSL ES 3.00 makes fragment highp mandatory.
    r.FragmentPrecisionHigh = 1;
    r
}

/// Validate one expanded source as a WebGL 2 page's `compileShader` would: ANGLE with the WebGL 2
/// spec and `tier`'s limits. The error names the original file and line ([`ShaderError`]).
pub fn validate(stage: Stage, source: &ShaderSource, tier: &Webgl2Tier) -> Result<(), ShaderError> {
    angle::translate_webgl2(
        stage,
        &source.label,
        &source.text,
        &resources(tier),
        &SHADER,
    )
    .map(|_| ())
    .map_err(|e| e.in_sources(&source.lines))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fragment(text: &str) -> ShaderSource {
        ShaderSource::expand("t.frag", text, &|_, _| None).unwrap()
    }

    #[test]
    fn glsl_es_300_with_texel_fetch_and_arrays_passes() {
        let ok = "#version 300 es\nprecision highp float;\nprecision highp sampler2DArray;\n\
                  uniform sampler2DArray a;\nout vec4 o;\n\
                  void main() { o = texelFetch(a, ivec3(0), 0); }\n";
        validate(Stage::Fragment, &fragment(ok), &Webgl2Tier::min()).unwrap();
    }

    #[test]
    fn a_glsl_450_construct_is_refused_with_its_line_and_the_rule() {
        // Implicit int-to-float conversion: GLSL 4.50 has it, GLSL ES 3.00 does not.
        let bad = "#version 300 es\nprecision highp float;\nout vec4 o;\n\
                   void main() {\n float x = 1;\n o = vec4(x);\n}\n";
        let e = validate(Stage::Fragment, &fragment(bad), &Webgl2Tier::min()).unwrap_err();
        assert_eq!(e.line, Some(5), "{e}");
        assert_eq!(e.rule.map(|r| r.id), Some("webgl2-shader"), "{e}");
        assert!(e.to_string().starts_with("t.frag:5:"), "{e}");
    }

    #[test]
    fn the_tiers_draw_buffers_bound_the_outputs() {
        let outputs: String = (0..8)
            .map(|i| format!("layout(location = {i}) out vec4 o{i};\n"))
            .collect();
        let body: String = (0..8).map(|i| format!("o{i} = vec4(0.0);")).collect();
        let src =
            format!("#version 300 es\nprecision highp float;\n{outputs}void main() {{ {body} }}\n");
        assert!(validate(Stage::Fragment, &fragment(&src), &Webgl2Tier::desktop()).is_ok());
        let e = validate(Stage::Fragment, &fragment(&src), &Webgl2Tier::min()).unwrap_err();
        assert_eq!(e.rule.map(|r| r.id), Some("webgl2-shader"), "{e}");
    }
}
