//! WebGPU limit tiers, as data: `tiers/webgpu/*.toml`, read and checked by the same code as a
//! user's file. Built in: `default`, the limits every WebGPU device has and a page gets unless
//! it asks for more (the specification's defaults). The webgpu backend refuses what goes past
//! them, naming the limit ([`LIMIT`]).

use super::tier::tier_text;
use serde::{Deserialize, Serialize};

/// The rule a refusal past a limit cites.
pub const LIMIT: &str = "webgpu-limit (WebGPU § 3.6.2 Limits: a device has only the limits it \
                         was created with)";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WebgpuTier {
    pub name: String,
    pub max_texture_dimension_2d: u32,
    pub max_texture_array_layers: u32,
    pub max_bind_groups: u32,
    pub max_sampled_textures_per_shader_stage: u32,
    pub max_uniform_buffers_per_shader_stage: u32,
    pub max_uniform_buffer_binding_size: u32,
    pub max_storage_buffers_per_shader_stage: u32,
    pub max_storage_buffer_binding_size: u32,
    pub max_color_attachments: u32,
    pub max_color_attachment_bytes_per_sample: u32,
    pub max_compute_invocations_per_workgroup: u32,
    pub max_compute_workgroup_size_x: u32,
    pub max_compute_workgroups_per_dimension: u32,
}

const BUILT_IN_FILES: [(&str, &str); 1] =
    [("default", include_str!("../../tiers/webgpu/default.toml"))];

impl WebgpuTier {
    /// A built-in tier by name, or a tier TOML file.
    pub fn resolve(name_or_file: &str) -> anyhow::Result<WebgpuTier> {
        let (text, origin) =
            tier_text(name_or_file, &BUILT_IN_FILES, "tiers/webgpu", "WebGPU tier")?;
        WebgpuTier::parse(&text).map_err(|e| anyhow::anyhow!("{origin}: {e}"))
    }

    /// The tier of a TOML text; every limit must be at least 1.
    pub fn parse(text: &str) -> anyhow::Result<WebgpuTier> {
        let tier: WebgpuTier = toml::from_str(text)?;
        if tier.max_color_attachments == 0 || tier.max_texture_dimension_2d == 0 {
            anyhow::bail!("max_color_attachments and max_texture_dimension_2d must be at least 1");
        }
        Ok(tier)
    }

    pub fn default_tier() -> WebgpuTier {
        WebgpuTier::resolve("default").expect("the built-in WebGPU tier parses")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_tier_has_the_specifications_defaults() {
        let t = WebgpuTier::default_tier();
        assert_eq!(
            (t.max_texture_dimension_2d, t.max_color_attachments),
            (8192, 8)
        );
        assert_eq!(t.max_color_attachment_bytes_per_sample, 32);
        assert_eq!(t.max_bind_groups, 4);
        let e = WebgpuTier::resolve("nope").unwrap_err();
        assert!(format!("{e}").contains("default"), "{e}");
    }
}
