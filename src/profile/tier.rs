//! WebGL 1 capability tiers. A tier is data: limits a page would read from `getParameter`,
//! whether fragment `highp` exists, and which extensions `getExtension` may grant.
//! Figures: WebGL 1.0 spec / ES 2.0 minimums (`min`), typical desktop and phone browsers
//! (DESIGN.md §1).

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The WebGL 1 extensions portloss knows. Names are the ones a page passes to `getExtension`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[allow(non_camel_case_types)]
pub enum Extension {
    OES_texture_float,
    OES_texture_float_linear,
    OES_texture_half_float,
    OES_texture_half_float_linear,
    WEBGL_color_buffer_float,
    EXT_color_buffer_half_float,
    WEBGL_depth_texture,
    WEBGL_draw_buffers,
    OES_standard_derivatives,
    OES_element_index_uint,
    EXT_frag_depth,
    EXT_shader_texture_lod,
    ANGLE_instanced_arrays,
    OES_vertex_array_object,
}

impl Extension {
    pub const ALL: [Extension; 14] = [
        Extension::OES_texture_float,
        Extension::OES_texture_float_linear,
        Extension::OES_texture_half_float,
        Extension::OES_texture_half_float_linear,
        Extension::WEBGL_color_buffer_float,
        Extension::EXT_color_buffer_half_float,
        Extension::WEBGL_depth_texture,
        Extension::WEBGL_draw_buffers,
        Extension::OES_standard_derivatives,
        Extension::OES_element_index_uint,
        Extension::EXT_frag_depth,
        Extension::EXT_shader_texture_lod,
        Extension::ANGLE_instanced_arrays,
        Extension::OES_vertex_array_object,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Extension::OES_texture_float => "OES_texture_float",
            Extension::OES_texture_float_linear => "OES_texture_float_linear",
            Extension::OES_texture_half_float => "OES_texture_half_float",
            Extension::OES_texture_half_float_linear => "OES_texture_half_float_linear",
            Extension::WEBGL_color_buffer_float => "WEBGL_color_buffer_float",
            Extension::EXT_color_buffer_half_float => "EXT_color_buffer_half_float",
            Extension::WEBGL_depth_texture => "WEBGL_depth_texture",
            Extension::WEBGL_draw_buffers => "WEBGL_draw_buffers",
            Extension::OES_standard_derivatives => "OES_standard_derivatives",
            Extension::OES_element_index_uint => "OES_element_index_uint",
            Extension::EXT_frag_depth => "EXT_frag_depth",
            Extension::EXT_shader_texture_lod => "EXT_shader_texture_lod",
            Extension::ANGLE_instanced_arrays => "ANGLE_instanced_arrays",
            Extension::OES_vertex_array_object => "OES_vertex_array_object",
        }
    }

    pub fn from_name(name: &str) -> Option<Extension> {
        Extension::ALL.into_iter().find(|e| e.name() == name)
    }
}

/// Limits and features of one WebGL 1 tier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tier {
    pub name: String,
    pub max_texture_image_units: u32,
    pub max_combined_texture_image_units: u32,
    pub max_vertex_texture_image_units: u32,
    pub max_fragment_uniform_vectors: u32,
    pub max_vertex_uniform_vectors: u32,
    pub max_varying_vectors: u32,
    pub max_vertex_attribs: u32,
    pub max_texture_size: u32,
    pub max_renderbuffer_size: u32,
    /// MAX_DRAW_BUFFERS_WEBGL when WEBGL_draw_buffers is granted; 1 otherwise.
    pub max_draw_buffers: u32,
    /// Whether fragment shaders get `highp` (GL_FRAGMENT_PRECISION_HIGH).
    pub fragment_precision_high: bool,
    pub extensions: Vec<Extension>,
}

impl Tier {
    /// The spec's minimum features (ES 2.0 / WebGL 1.0), with a 4096 texture size: see DESIGN.md §1
    /// for why the spec's 64-texel minimum is not used.
    pub fn min() -> Tier {
        Tier {
            name: "min".into(),
            max_texture_image_units: 8,
            max_combined_texture_image_units: 8,
            max_vertex_texture_image_units: 0,
            max_fragment_uniform_vectors: 16,
            max_vertex_uniform_vectors: 128,
            max_varying_vectors: 8,
            max_vertex_attribs: 8,
            max_texture_size: 4096,
            max_renderbuffer_size: 4096,
            max_draw_buffers: 1,
            fragment_precision_high: false,
            extensions: vec![],
        }
    }

    /// A typical desktop browser.
    pub fn desktop() -> Tier {
        use Extension::*;
        Tier {
            name: "desktop".into(),
            max_texture_image_units: 16,
            max_combined_texture_image_units: 32,
            max_vertex_texture_image_units: 16,
            max_fragment_uniform_vectors: 1024,
            max_vertex_uniform_vectors: 4096,
            max_varying_vectors: 15,
            max_vertex_attribs: 16,
            max_texture_size: 16384,
            max_renderbuffer_size: 16384,
            max_draw_buffers: 8,
            fragment_precision_high: true,
            extensions: vec![
                OES_texture_float,
                OES_texture_float_linear,
                OES_texture_half_float,
                OES_texture_half_float_linear,
                WEBGL_color_buffer_float,
                EXT_color_buffer_half_float,
                WEBGL_depth_texture,
                WEBGL_draw_buffers,
                OES_standard_derivatives,
                OES_element_index_uint,
                EXT_frag_depth,
                EXT_shader_texture_lod,
                ANGLE_instanced_arrays,
                OES_vertex_array_object,
            ],
        }
    }

    /// A typical phone: mediump-only fragments, no float colour buffers, no draw buffers.
    pub fn mobile() -> Tier {
        use Extension::*;
        Tier {
            name: "mobile".into(),
            max_texture_image_units: 16,
            max_combined_texture_image_units: 32,
            max_vertex_texture_image_units: 16,
            max_fragment_uniform_vectors: 256,
            max_vertex_uniform_vectors: 256,
            max_varying_vectors: 8,
            max_vertex_attribs: 16,
            max_texture_size: 4096,
            max_renderbuffer_size: 4096,
            max_draw_buffers: 1,
            fragment_precision_high: false,
            extensions: vec![
                OES_texture_half_float,
                OES_standard_derivatives,
                OES_element_index_uint,
                WEBGL_depth_texture,
                ANGLE_instanced_arrays,
            ],
        }
    }

    pub const BUILT_IN: [&'static str; 3] = ["min", "desktop", "mobile"];

    /// A built-in tier by name, or a TOML tier file (same fields as [`Tier`]).
    pub fn resolve(name_or_file: &str) -> anyhow::Result<Tier> {
        match name_or_file {
            "min" => Ok(Tier::min()),
            "desktop" => Ok(Tier::desktop()),
            "mobile" => Ok(Tier::mobile()),
            other => {
                let path = Path::new(other);
                if !path.exists() {
                    anyhow::bail!(
                        "unknown tier '{other}': use one of {} or the path of a tier TOML file",
                        Tier::BUILT_IN.join(", ")
                    );
                }
                let text = std::fs::read_to_string(path).map_err(|e| {
                    anyhow::anyhow!("{}: cannot read tier file: {e}", path.display())
                })?;
                let tier: Tier = toml::from_str(&text)
                    .map_err(|e| anyhow::anyhow!("{}: bad tier file: {e}", path.display()))?;
                if tier.max_draw_buffers > 1 && !tier.has(Extension::WEBGL_draw_buffers) {
                    anyhow::bail!(
                        "{}: max_draw_buffers is {} but WEBGL_draw_buffers is not granted",
                        path.display(),
                        tier.max_draw_buffers
                    );
                }
                Ok(tier)
            }
        }
    }

    pub fn has(&self, ext: Extension) -> bool {
        self.extensions.contains(&ext)
    }

    /// This tier with extra extensions granted (`portloss check --ext NAME`).
    pub fn with_extensions(mut self, extra: &[Extension]) -> Tier {
        for e in extra {
            if !self.extensions.contains(e) {
                self.extensions.push(*e);
                if *e == Extension::WEBGL_draw_buffers && self.max_draw_buffers < 4 {
                    // 4 is all WEBGL_draw_buffers guarantees.
                    self.max_draw_buffers = 4;
                }
            }
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_tiers_resolve_and_unknown_names_explain_themselves() {
        for name in Tier::BUILT_IN {
            assert_eq!(Tier::resolve(name).unwrap().name, name);
        }
        let err = Tier::resolve("ultra").unwrap_err().to_string();
        assert!(err.contains("unknown tier 'ultra'"), "{err}");
    }

    #[test]
    fn tier_file_round_trips_and_is_checked() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("tiny.toml");
        let mut tiny = Tier::min();
        tiny.name = "tiny".into();
        tiny.max_texture_size = 1024;
        std::fs::write(&path, toml::to_string(&tiny).unwrap()).unwrap();
        assert_eq!(Tier::resolve(path.to_str().unwrap()).unwrap(), tiny);

        tiny.max_draw_buffers = 8;
        std::fs::write(&path, toml::to_string(&tiny).unwrap()).unwrap();
        let err = Tier::resolve(path.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert!(err.contains("WEBGL_draw_buffers is not granted"), "{err}");
    }
}
