//! WebGL 2 capability tiers, as data: the limits a page reads from `getParameter` and the
//! extensions `getExtension` may grant. The built-in tiers are `tiers/webgl2/*.toml` (`min`: the
//! WebGL 2.0 / OpenGL ES 3.0 minimums; `desktop`: a typical browser), read and checked by the
//! same code as a user's file ([`Webgl2Tier::parse`]). No precision table: GLSL ES 3.00 requires
//! fragment highp and makes it fp32 (§4.5.4), so portloss computes every qualifier at fp32 and
//! says where a driver does not (docs/profiles-and-tiers.md, "WebGL 2").

use super::tier::tier_text;
use serde::{Deserialize, Serialize};

/// The WebGL 2 extensions the pipeline can use. Names as a page passes them to `getExtension`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[allow(non_camel_case_types)]
pub enum Webgl2Extension {
    /// R32F, RG32F, RGBA32F, R16F, ... colour-renderable (WebGL 2.0 §5.x; ES 3.0 has none).
    EXT_color_buffer_float,
    /// LINEAR filtering of 32-bit float textures.
    OES_texture_float_linear,
}

impl Webgl2Extension {
    pub fn name(self) -> &'static str {
        match self {
            Webgl2Extension::EXT_color_buffer_float => "EXT_color_buffer_float",
            Webgl2Extension::OES_texture_float_linear => "OES_texture_float_linear",
        }
    }
}

/// A WebGL 2 device: its limits and extensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Webgl2Tier {
    pub name: String,
    pub max_texture_size: u32,
    pub max_renderbuffer_size: u32,
    pub max_array_texture_layers: u32,
    pub max_draw_buffers: u32,
    pub max_color_attachments: u32,
    pub max_texture_image_units: u32,
    pub max_vertex_texture_image_units: u32,
    pub max_combined_texture_image_units: u32,
    pub max_vertex_uniform_vectors: u32,
    pub max_fragment_uniform_vectors: u32,
    pub max_varying_vectors: u32,
    pub max_vertex_attribs: u32,
    pub max_vertex_output_components: u32,
    pub max_fragment_input_components: u32,
    pub extensions: Vec<Webgl2Extension>,
}

/// The built-in tiers: name and the text of `tiers/webgl2/NAME.toml`.
const BUILT_IN_FILES: [(&str, &str); 2] = [
    ("min", include_str!("../../tiers/webgl2/min.toml")),
    ("desktop", include_str!("../../tiers/webgl2/desktop.toml")),
];

/// Each limit's field, its GL name, its value and the least a WebGL 2 implementation reports
/// (OpenGL ES 3.0.6 Tables 6.31-6.35).
type Limit = (&'static str, &'static str, fn(&Webgl2Tier) -> u32, u32);

const SPEC_MINIMUMS: [Limit; 14] = [
    (
        "max_texture_size",
        "MAX_TEXTURE_SIZE",
        |t| t.max_texture_size,
        2048,
    ),
    (
        "max_renderbuffer_size",
        "MAX_RENDERBUFFER_SIZE",
        |t| t.max_renderbuffer_size,
        2048,
    ),
    (
        "max_array_texture_layers",
        "MAX_ARRAY_TEXTURE_LAYERS",
        |t| t.max_array_texture_layers,
        256,
    ),
    (
        "max_draw_buffers",
        "MAX_DRAW_BUFFERS",
        |t| t.max_draw_buffers,
        4,
    ),
    (
        "max_color_attachments",
        "MAX_COLOR_ATTACHMENTS",
        |t| t.max_color_attachments,
        4,
    ),
    (
        "max_texture_image_units",
        "MAX_TEXTURE_IMAGE_UNITS",
        |t| t.max_texture_image_units,
        16,
    ),
    (
        "max_vertex_texture_image_units",
        "MAX_VERTEX_TEXTURE_IMAGE_UNITS",
        |t| t.max_vertex_texture_image_units,
        16,
    ),
    (
        "max_combined_texture_image_units",
        "MAX_COMBINED_TEXTURE_IMAGE_UNITS",
        |t| t.max_combined_texture_image_units,
        32,
    ),
    (
        "max_vertex_uniform_vectors",
        "MAX_VERTEX_UNIFORM_VECTORS",
        |t| t.max_vertex_uniform_vectors,
        256,
    ),
    (
        "max_fragment_uniform_vectors",
        "MAX_FRAGMENT_UNIFORM_VECTORS",
        |t| t.max_fragment_uniform_vectors,
        224,
    ),
    (
        "max_varying_vectors",
        "MAX_VARYING_VECTORS",
        |t| t.max_varying_vectors,
        15,
    ),
    (
        "max_vertex_attribs",
        "MAX_VERTEX_ATTRIBS",
        |t| t.max_vertex_attribs,
        16,
    ),
    (
        "max_vertex_output_components",
        "MAX_VERTEX_OUTPUT_COMPONENTS",
        |t| t.max_vertex_output_components,
        64,
    ),
    (
        "max_fragment_input_components",
        "MAX_FRAGMENT_INPUT_COMPONENTS",
        |t| t.max_fragment_input_components,
        60,
    ),
];

impl Webgl2Tier {
    /// The WebGL 2.0 minimums: `tiers/webgl2/min.toml`.
    pub fn min() -> Webgl2Tier {
        Webgl2Tier::built_in("min")
    }

    /// A typical desktop browser: `tiers/webgl2/desktop.toml`.
    pub fn desktop() -> Webgl2Tier {
        Webgl2Tier::built_in("desktop")
    }

    /// The embedded files are checked by the tests like any tier file, so one that does not read
    /// is a defect of the build, not of anyone's input.
    fn built_in(name: &str) -> Webgl2Tier {
        Webgl2Tier::resolve(name).unwrap_or_else(|e| panic!("built-in webgl2 tier {name}: {e:#}"))
    }

    /// A built-in tier by name, or a TOML tier file with the same fields.
    pub fn resolve(name_or_file: &str) -> anyhow::Result<Webgl2Tier> {
        let (text, origin) =
            tier_text(name_or_file, &BUILT_IN_FILES, "tiers/webgl2", "webgl2 tier")?;
        Webgl2Tier::parse(&text, &origin)
    }

    /// Read and check a tier file's text; `origin` starts every error.
    pub fn parse(text: &str, origin: &str) -> anyhow::Result<Webgl2Tier> {
        let tier: Webgl2Tier = toml::from_str(text)
            .map_err(|e| anyhow::anyhow!("{origin}: bad webgl2 tier file: {e}"))?;
        tier.check()
            .map_err(|e| anyhow::anyhow!("{origin}: bad webgl2 tier file: {e}"))?;
        Ok(tier)
    }

    /// A name, each extension once, no stage with more texture units than the combined total,
    /// no more draw buffers than colour attachments, and every limit at least the spec's minimum.
    pub fn check(&self) -> Result<(), String> {
        if self.name.trim().is_empty() {
            return Err("name is empty".into());
        }
        for (i, e) in self.extensions.iter().enumerate() {
            if self.extensions[..i].contains(e) {
                return Err(format!("extensions: {} is listed twice", e.name()));
            }
        }
        for (field, gl, value, min) in SPEC_MINIMUMS {
            if value(self) < min {
                return Err(format!(
                    "{field} is {}, below the minimum {min} of {gl} (OpenGL ES 3.0.6 Tables \
                     6.31-6.35): no WebGL 2 device reports less",
                    value(self)
                ));
            }
        }
        if self.max_draw_buffers > self.max_color_attachments {
            return Err(format!(
                "max_draw_buffers {} is more than max_color_attachments {}",
                self.max_draw_buffers, self.max_color_attachments
            ));
        }
        let combined = self.max_combined_texture_image_units;
        for (field, units) in [
            ("max_texture_image_units", self.max_texture_image_units),
            (
                "max_vertex_texture_image_units",
                self.max_vertex_texture_image_units,
            ),
        ] {
            if units > combined {
                return Err(format!(
                    "{field} is {units}, more than max_combined_texture_image_units {combined}"
                ));
            }
        }
        Ok(())
    }

    pub fn has(&self, ext: Webgl2Extension) -> bool {
        self.extensions.contains(&ext)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_tiers_read_and_hold_the_minimums() {
        let min = Webgl2Tier::min();
        for (field, _, value, least) in SPEC_MINIMUMS {
            assert_eq!(
                value(&min),
                least,
                "min tier's {field} is not the spec minimum"
            );
        }
        assert!(min.extensions.is_empty());
        let desktop = Webgl2Tier::desktop();
        assert!(desktop.has(Webgl2Extension::EXT_color_buffer_float));
        assert_eq!(desktop.max_draw_buffers, 8);
    }

    #[test]
    fn the_desktop_tier_is_what_chromium_reported() {
        let caps: serde_json::Value = serde_json::from_str(include_str!(
            "../../tests/data/caps/chromium-swiftshader-webgl2.json"
        ))
        .unwrap();
        let desktop = Webgl2Tier::desktop();
        for (field, gl, value, _) in SPEC_MINIMUMS {
            assert_eq!(
                Some(value(&desktop) as u64),
                caps[gl].as_u64(),
                "{field} ({gl})"
            );
        }
        let granted: Vec<&str> = caps["ext"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|e| e.as_str())
            .collect();
        for e in &desktop.extensions {
            assert!(
                granted.contains(&e.name()),
                "{} is not among Chromium's",
                e.name()
            );
        }
    }

    #[test]
    fn a_tier_below_the_minimum_is_refused_with_the_field_and_the_gl_name() {
        let text = include_str!("../../tiers/webgl2/min.toml")
            .replace("max_draw_buffers = 4", "max_draw_buffers = 2");
        let e = Webgl2Tier::parse(&text, "t.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("t.toml: bad webgl2 tier file: max_draw_buffers is 2"),
            "{e}"
        );
        assert!(e.contains("MAX_DRAW_BUFFERS"), "{e}");
        let e = Webgl2Tier::parse("name = \"x\"\nbogus = 1\n", "u.toml").unwrap_err();
        assert!(format!("{e:#}").contains("bogus"), "{e:#}");
        let e = Webgl2Tier::resolve("nope").unwrap_err().to_string();
        assert!(e.contains("min, desktop"), "{e}");
    }
}
