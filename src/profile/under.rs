//! A profile at one of its tiers: what a rig renders under and what a result row names.

use super::webgl2_tier::Webgl2Tier;
use super::webgpu_tier::WebgpuTier;
use super::{ProfileKind, Tier};

/// What a rig renders under: gl4, webgl1 at a tier, webgl2 at a WebGL 2 tier, or webgpu at a
/// WebGPU tier.
#[derive(Debug, Clone)]
pub enum Under {
    Gl4,
    Webgl1(Tier),
    Webgl2(Webgl2Tier),
    Webgpu(WebgpuTier),
}

impl Under {
    pub fn profile(&self) -> ProfileKind {
        match self {
            Under::Gl4 => ProfileKind::Gl4,
            Under::Webgl1(_) => ProfileKind::Webgl1,
            Under::Webgl2(_) => ProfileKind::Webgl2,
            Under::Webgpu(_) => ProfileKind::Webgpu,
        }
    }

    /// The webgl1 tier; None for gl4 and webgl2.
    pub fn tier(&self) -> Option<&Tier> {
        match self {
            Under::Webgl1(t) => Some(t),
            Under::Gl4 | Under::Webgl2(_) | Under::Webgpu(_) => None,
        }
    }

    /// The tier's name (webgl1's or webgl2's), as result rows give it (None for gl4).
    pub fn tier_name(&self) -> Option<String> {
        match self {
            Under::Gl4 => None,
            Under::Webgl1(t) => Some(t.name.clone()),
            Under::Webgl2(t) => Some(t.name.clone()),
            Under::Webgpu(t) => Some(t.name.clone()),
        }
    }

    /// `gl4`, `webgl1 (desktop)` or `webgl2 (desktop)`.
    pub fn label(&self) -> String {
        match self.tier_name() {
            None => self.profile().name().into(),
            Some(tier) => format!("{} ({tier})", self.profile()),
        }
    }

    /// gl4, then webgl1 at each of `tiers`, then webgl2 at each of `webgl2`, then webgpu at
    /// each of `webgpu`; `profiles` picks which.
    pub fn each(
        profiles: &[ProfileKind],
        tiers: &[Tier],
        webgl2: &[Webgl2Tier],
        webgpu: &[WebgpuTier],
    ) -> Vec<Under> {
        let mut out = Vec::new();
        if profiles.contains(&ProfileKind::Gl4) {
            out.push(Under::Gl4);
        }
        if profiles.contains(&ProfileKind::Webgl1) {
            out.extend(tiers.iter().cloned().map(Under::Webgl1));
        }
        if profiles.contains(&ProfileKind::Webgl2) {
            out.extend(webgl2.iter().cloned().map(Under::Webgl2));
        }
        if profiles.contains(&ProfileKind::Webgpu) {
            out.extend(webgpu.iter().cloned().map(Under::Webgpu));
        }
        out
    }
}
