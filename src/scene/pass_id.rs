//! The pipeline's passes by name: what the plan, the records, the timers and the traces of
//! every layer call a pass.

use super::AoMethod;
use serde::{Deserialize, Serialize};

/// A pass of the pipeline: the one name the plan, the records and the timers use. Serialized as
/// the pass's name ("linearize-depth", "hbao+", ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum PassId {
    #[serde(rename = "tessellate")]
    Tessellate,
    #[serde(rename = "geometry")]
    Geometry,
    #[serde(rename = "linearize-depth")]
    LinearizeDepth,
    #[serde(rename = "ssao")]
    Ssao,
    #[serde(rename = "hbao")]
    Hbao,
    #[serde(rename = "hbao+")]
    HbaoPlus,
    #[serde(rename = "blur")]
    Blur,
    #[serde(rename = "composite")]
    Composite,
    #[serde(rename = "shade")]
    Shade,
}

impl PassId {
    /// Every pass portloss knows, in pipeline order.
    pub const ALL: [PassId; 9] = [
        PassId::Tessellate,
        PassId::Geometry,
        PassId::LinearizeDepth,
        PassId::Ssao,
        PassId::Hbao,
        PassId::HbaoPlus,
        PassId::Blur,
        PassId::Composite,
        PassId::Shade,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PassId::Tessellate => "tessellate",
            PassId::Geometry => "geometry",
            PassId::LinearizeDepth => "linearize-depth",
            PassId::Ssao => "ssao",
            PassId::Hbao => "hbao",
            PassId::HbaoPlus => "hbao+",
            PassId::Blur => "blur",
            PassId::Composite => "composite",
            PassId::Shade => "shade",
        }
    }
}

impl From<AoMethod> for PassId {
    fn from(m: AoMethod) -> PassId {
        match m {
            AoMethod::Ssao => PassId::Ssao,
            AoMethod::Hbao => PassId::Hbao,
            AoMethod::HbaoPlus => PassId::HbaoPlus,
        }
    }
}

impl std::fmt::Display for PassId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}
