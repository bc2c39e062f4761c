//! What a port changes in a pass, as data: each [`Fallback`] a pass ran names the change
//! ([`PortChange`]), what forced it ([`Cause`]: the capability the profile lacks, at every tier
//! or at its tier, with the rule that says so) and a sentence for people (`detail`). The run
//! record (`run.json`) holds them as written here; the report reads the kinds and causes and
//! never the sentences.
//!
//! This module depends on nothing of portloss's, so that every layer can name a change.

use serde::{Deserialize, Serialize};

/// What a pass does differently from its gl4 design. Serialized kebab-case
/// (`"texel-fetch-to-texture2d"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PortChange {
    /// `texelFetch` → `texture2D` at texel centres with NEAREST (UV sampling).
    #[serde(rename = "texel-fetch-to-texture2d")]
    TexelFetchToTexture2D,
    /// A texture array's layers → separate textures, the one to read chosen by an if-else chain.
    ArrayToTexturesAndIfChain,
    /// Too few texture units for every slice at once: the reinterleave split over passes.
    SamplersOverPasses,
    /// Multiple render targets → more draws, fewer targets each.
    TargetsToRepeatedDraws,
    /// The one float G-buffer target → two RGBA8 targets, the geometry drawn twice.
    GeometryDrawnTwice,
    /// Float colour targets → values packed into RGBA8.
    FloatTargetsToRgba8Packing,
    /// Float data textures (kernels, noise, jitter) → two RGBA8 bytes a value.
    FloatTablesToRgba8,
    /// One-channel R32F targets → four-channel RGBA float, the value in `.x`.
    R32fToRgbaFloat,
    /// Loop bounds set by uniforms → constants (`#define`).
    LoopBoundsToDefines,
    /// Tessellation shaders → the PN patch evaluated on the CPU, uploaded as triangles.
    TessellationOnCpu,
    /// Tessellation shaders → the PN patch evaluated in the vertex shader on a lattice.
    TessellationInVertexShader,
    /// Tessellation shaders → the PN patch evaluated by a compute pass.
    TessellationInComputePass,
    /// One instance a patch → the patch data replicated into every vertex.
    InstancingToReplicatedVertices,
}

impl PortChange {
    /// Every change, in the order the report lists them.
    pub const ALL: [PortChange; 13] = [
        PortChange::TexelFetchToTexture2D,
        PortChange::ArrayToTexturesAndIfChain,
        PortChange::SamplersOverPasses,
        PortChange::TargetsToRepeatedDraws,
        PortChange::GeometryDrawnTwice,
        PortChange::FloatTargetsToRgba8Packing,
        PortChange::FloatTablesToRgba8,
        PortChange::R32fToRgbaFloat,
        PortChange::LoopBoundsToDefines,
        PortChange::TessellationOnCpu,
        PortChange::TessellationInVertexShader,
        PortChange::TessellationInComputePass,
        PortChange::InstancingToReplicatedVertices,
    ];
}

/// A feature a pass's gl4 design uses and a profile may lack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Capability {
    TexelFetch,
    /// Loop bounds that are not constant expressions.
    DynamicLoopBounds,
    TextureArrays,
    /// Sampler arrays indexed by a run-time value.
    DynamicSamplerIndexing,
    /// One-channel float colour formats (R32F).
    OneChannelFloatTargets,
    FloatColourTargets,
    FloatTextures,
    /// The 8 draw buffers the gl4 design writes at once.
    DrawBuffers,
    /// The 16 fragment texture units the gl4 design reads at once.
    TextureUnits,
    Instancing,
    TessellationShaders,
}

/// What forced a fallback. Serialized with its kind as `by`:
/// `{"by": "api", "lacks": "texel-fetch", "rule": "no-texel-fetch"}`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "by", rename_all = "kebab-case")]
pub enum Cause {
    /// The profile's API or shading language lacks it, at every tier; `rule` is the id of the
    /// rule that says so where portloss has one (`webgl1::rules`, `webgl2`).
    Api {
        lacks: Capability,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rule: Option<String>,
    },
    /// The profile's tier does not grant it (an extension, a limit).
    Tier { lacks: Capability },
    /// The command asked for this path.
    Asked,
}

impl Cause {
    /// The API lacks `lacks`, as the rule `rule` (its id) says.
    pub fn api(lacks: Capability, rule: &str) -> Cause {
        Cause::Api {
            lacks,
            rule: Some(rule.to_string()),
        }
    }

    /// The API lacks `lacks`, and no rule of portloss's names it.
    pub fn api_without_rule(lacks: Capability) -> Cause {
        Cause::Api { lacks, rule: None }
    }

    pub fn tier(lacks: Capability) -> Cause {
        Cause::Tier { lacks }
    }
}

/// One change a pass made to run under a profile: what, why, and in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fallback {
    pub kind: PortChange,
    pub cause: Cause,
    /// What ran instead, for people; nothing reads it.
    pub detail: String,
}

impl Fallback {
    pub fn new(kind: PortChange, cause: Cause, detail: impl Into<String>) -> Fallback {
        Fallback {
            kind,
            cause,
            detail: detail.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fallback_serializes_its_kind_and_cause_as_fields_and_reads_back() {
        let f = Fallback::new(
            PortChange::TexelFetchToTexture2D,
            Cause::api(Capability::TexelFetch, "no-texel-fetch"),
            "texture2D at texel centres",
        );
        let json = serde_json::to_value(&f).unwrap();
        assert_eq!(
            json,
            serde_json::json!({
                "kind": "texel-fetch-to-texture2d",
                "cause": {"by": "api", "lacks": "texel-fetch", "rule": "no-texel-fetch"},
                "detail": "texture2D at texel centres",
            })
        );
        assert_eq!(serde_json::from_value::<Fallback>(json).unwrap(), f);
        let tier = serde_json::to_value(Cause::tier(Capability::FloatColourTargets)).unwrap();
        assert_eq!(
            tier,
            serde_json::json!({"by": "tier", "lacks": "float-colour-targets"})
        );
    }

    #[test]
    fn all_lists_every_change_once_in_order() {
        let mut sorted = PortChange::ALL.to_vec();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted, PortChange::ALL);
    }
}
