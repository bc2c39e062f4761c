//! The thesis' faults as switches (`--thesis-fault NAME`, repeatable, or `all`): each a
//! reproduction of one fault its code has (docs/DESIGN.md §5), so that a report can show how much
//! of the thesis' measured GL-vs-WebGL difference each one accounts for. portloss's passes are
//! correct without them; a switch changes only what its fault names, on the profile the thesis
//! had it on, and never the references (the truth and the converged estimates are of the correct
//! algorithms).
//!
//! This module is data only (names, profiles, what each changes); the code each switch turns on
//! lives where the fault is: the gl4 backend's full-screen draw and the composite (doubled
//! passes), [`crate::passes::ao`] (radius, view ray, rounding, reinterleave, depth filter),
//! the webgl1 backend's index upload (16-bit wrap), [`crate::rig::scene`] (v/vt/vn splitting)
//! and [`crate::tess`] (the edge search).

use crate::profile::ProfileKind;
use serde::{Serialize, Serializer};
use std::fmt;

/// One fault of the thesis' code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ThesisFault {
    /// GL: every full-screen pass drawn twice, and the multiply-blended composite shows AO².
    DoubledPasses,
    /// WebGL: the AO radius 4× the GL value (an operator-precedence slip).
    RadiusX4,
    /// WebGL: the view ray flipped, so the radius the AO passes get is negative.
    FlippedViewRay,
    /// WebGL: `floor` where `round` was meant (the horizon march's sample offsets).
    FloorForRound,
    /// WebGL: HBAO+'s reinterleave reads slice 4·oy + ox + 2.
    ReinterleaveOffByTwo,
    /// WebGL: RGBA8-packed depth sampled with LINEAR filtering at the samples' own positions.
    LinearPackedDepth,
    /// WebGL: 16-bit indices that wrap past 65535 vertices.
    IndexWrap,
    /// WebGL: vertices split by their `v/vt/vn` string, so PN sees the file's flat normals.
    VvtvnSplit,
    /// WebGL: the CPU tessellator finds each edge by a linear scan (quadratic time).
    QuadraticEdgeSearch,
}

impl ThesisFault {
    pub const ALL: [ThesisFault; 9] = [
        ThesisFault::DoubledPasses,
        ThesisFault::RadiusX4,
        ThesisFault::FlippedViewRay,
        ThesisFault::FloorForRound,
        ThesisFault::ReinterleaveOffByTwo,
        ThesisFault::LinearPackedDepth,
        ThesisFault::IndexWrap,
        ThesisFault::VvtvnSplit,
        ThesisFault::QuadraticEdgeSearch,
    ];

    /// The switch's name on the command line and in records.
    pub fn name(self) -> &'static str {
        match self {
            ThesisFault::DoubledPasses => "doubled-passes",
            ThesisFault::RadiusX4 => "radius-x4",
            ThesisFault::FlippedViewRay => "flipped-view-ray",
            ThesisFault::FloorForRound => "floor-for-round",
            ThesisFault::ReinterleaveOffByTwo => "reinterleave-off-by-two",
            ThesisFault::LinearPackedDepth => "linear-packed-depth",
            ThesisFault::IndexWrap => "index-wrap",
            ThesisFault::VvtvnSplit => "vvtvn-split",
            ThesisFault::QuadraticEdgeSearch => "quadratic-edge-search",
        }
    }

    /// The profile the thesis' code had the fault on (the switch does nothing on the other).
    pub fn profile(self) -> ProfileKind {
        match self {
            ThesisFault::DoubledPasses => ProfileKind::Gl4,
            _ => ProfileKind::Webgl1,
        }
    }

    /// What the switch reproduces and what it changes, for `--help`, records and the report.
    pub fn what(self) -> &'static str {
        match self {
            ThesisFault::DoubledPasses => {
                "gl4: every full-screen pass drawn twice (a 4-vertex strip sent to a gl_VertexID \
                 triangle), so the AO passes' times double; the composite multiply-blends the AO \
                 over a frame that already has it, so the final image shows AO squared (the AO \
                 images themselves are unchanged)"
            }
            ThesisFault::RadiusX4 => {
                "webgl1: the AO passes get 4 times the radius (operator precedence): every \
                 webgl1 AO image changes"
            }
            ThesisFault::FlippedViewRay => {
                "webgl1: the view ray points away from the scene, so the radius the AO passes \
                 get is negative (SSAO's kernel is mirrored into the surface, HBAO's and HBAO+'s \
                 march collapses to its least step): every webgl1 AO image changes"
            }
            ThesisFault::FloorForRound => {
                "webgl1: the horizon march snaps each sample to floor(offset) instead of \
                 round(offset) (GLSL ES 1.00 has no round): HBAO's and HBAO+'s AO change, SSAO's \
                 does not"
            }
            ThesisFault::ReinterleaveOffByTwo => {
                "webgl1: HBAO+'s reinterleave reads slice 4 oy + ox + 2 (past the last slice an \
                 if-else chain takes its last branch): HBAO+'s AO changes, nothing else"
            }
            ThesisFault::LinearPackedDepth => {
                "webgl1, tiers without float textures (depth packed into RGBA8): the packed \
                 depth textures are LINEAR-filtered and the horizon march reads them at its \
                 samples' unsnapped positions, so neighbouring texels' bytes blend into a wrong \
                 depth (SSAO's reads, at texel centres up to rounding, change too): every \
                 webgl1 AO image changes; on tiers with float depth nothing does"
            }
            ThesisFault::IndexWrap => {
                "webgl1: indices uploaded as 16 bits whatever the vertex count, so past 65535 \
                 vertices they wrap and triangles join the wrong vertices: the G-buffer and \
                 everything after it change on meshes that large, nothing on smaller ones"
            }
            ThesisFault::VvtvnSplit => {
                "webgl1, OBJ scenes: vertices keyed by their v/vt/vn reference as in the file \
                 (portloss reads no vt, so here v//vn), with the file's normals: no weld, no \
                 rebuilt normals, so PN tessellation sees flat normals where the file has them \
                 and leaves the faces flat; the G-buffer and everything after it change"
            }
            ThesisFault::QuadraticEdgeSearch => {
                "webgl1: the CPU tessellator looks each edge up by a linear scan of the edges \
                 found so far (quadratic in the mesh size): only the CPU tessellation time \
                 changes, the mesh it makes is the same"
            }
        }
    }

    /// Parse one switch name.
    pub fn from_name(name: &str) -> Option<ThesisFault> {
        ThesisFault::ALL.into_iter().find(|f| f.name() == name)
    }
}

impl fmt::Display for ThesisFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for ThesisFault {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// A set of faults (none: portloss's correct pipeline, what every user gets by default).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ThesisFaults(u16);

impl ThesisFaults {
    pub const NONE: ThesisFaults = ThesisFaults(0);

    pub fn all() -> ThesisFaults {
        ThesisFault::ALL.into_iter().collect()
    }

    pub fn one(fault: ThesisFault) -> ThesisFaults {
        std::iter::once(fault).collect()
    }

    fn bit(fault: ThesisFault) -> u16 {
        1 << (fault as u16)
    }

    pub fn contains(self, fault: ThesisFault) -> bool {
        self.0 & ThesisFaults::bit(fault) != 0
    }

    pub fn insert(&mut self, fault: ThesisFault) {
        self.0 |= ThesisFaults::bit(fault);
    }

    pub fn union(self, other: ThesisFaults) -> ThesisFaults {
        ThesisFaults(self.0 | other.0)
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The faults of this set that `profile` has (what its backend and passes apply).
    pub fn on(self, profile: ProfileKind) -> ThesisFaults {
        self.iter().filter(|f| f.profile() == profile).collect()
    }

    pub fn iter(self) -> impl Iterator<Item = ThesisFault> {
        ThesisFault::ALL
            .into_iter()
            .filter(move |&f| self.contains(f))
    }

    pub fn names(self) -> Vec<&'static str> {
        self.iter().map(ThesisFault::name).collect()
    }

    /// `--thesis-fault`'s parser: one name, or `all`; an unknown name lists the known ones.
    pub fn parse_arg(s: &str) -> Result<ThesisFaults, String> {
        if s == "all" {
            return Ok(ThesisFaults::all());
        }
        ThesisFault::from_name(s)
            .map(ThesisFaults::one)
            .ok_or_else(|| {
                format!(
                    "unknown thesis fault `{s}`: one of {} or all (docs/DESIGN.md §5)",
                    ThesisFault::ALL.map(ThesisFault::name).join(", ")
                )
            })
    }

    /// The union of several `--thesis-fault` occurrences.
    pub fn from_args(args: &[ThesisFaults]) -> ThesisFaults {
        args.iter().fold(ThesisFaults::NONE, |a, &b| a.union(b))
    }
}

impl FromIterator<ThesisFault> for ThesisFaults {
    fn from_iter<I: IntoIterator<Item = ThesisFault>>(iter: I) -> Self {
        let mut s = ThesisFaults::NONE;
        for f in iter {
            s.insert(f);
        }
        s
    }
}

impl Serialize for ThesisFaults {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.names())
    }
}

impl fmt::Display for ThesisFaults {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            f.write_str("none")
        } else {
            f.write_str(&self.names().join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_fault_parses_back_from_its_name_and_all_is_every_one() {
        for f in ThesisFault::ALL {
            assert_eq!(ThesisFaults::parse_arg(f.name()), Ok(ThesisFaults::one(f)));
        }
        let all = ThesisFaults::parse_arg("all").unwrap();
        assert_eq!(all.iter().count(), ThesisFault::ALL.len());
        let err = ThesisFaults::parse_arg("radius").unwrap_err();
        assert!(err.contains("radius-x4") && err.contains("all"), "{err}");
    }

    #[test]
    fn a_set_splits_by_profile() {
        let all = ThesisFaults::all();
        use ProfileKind::{Gl4, Webgl1};
        assert_eq!(all.on(Gl4).names(), vec!["doubled-passes"]);
        assert_eq!(all.on(Webgl1).iter().count(), 8);
        assert_eq!(ThesisFaults::NONE.to_string(), "none");
    }
}
