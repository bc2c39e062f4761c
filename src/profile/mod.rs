//! The profiles portloss renders under: gl4 (the desktop original), webgl1 (emulated through the
//! WebGL 1 gate), webgl2 (the driver's OpenGL ES 3.2 behind the WebGL 2 gate) and webgpu (the
//! passes written in WGSL, validated by naga with WebGPU's rules and run through naga's GLSL on
//! the OpenGL 4.5 context: [`crate::webgpu`]).

pub mod import;
pub mod tier;
mod under;
pub mod webgl2_tier;
pub mod webgpu_tier;

pub use under::Under;

pub use tier::{
    ComputedPrecision, Extension, FloatModel, Precision, PrecisionFormat, StageComputed,
    StagePrecision, Tier, TierPrecision,
};

use serde::{Deserialize, Serialize};

/// Ordered as declared: gl4, then the web profiles (tables list them in this order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProfileKind {
    /// Desktop OpenGL 4.5 core.
    Gl4,
    /// OpenGL ES 2.0 restricted to what a WebGL 1.0 page may use.
    Webgl1,
    /// OpenGL ES 3.0 restricted to what a WebGL 2.0 page may use ([`crate::webgl2`]).
    Webgl2,
    /// The passes in WGSL under WebGPU's limits ([`crate::webgpu`]).
    Webgpu,
}

/// The shading language a profile's shaders reach the driver in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dialect {
    /// GLSL 4.50 core (`glsl_gl4/`).
    Glsl450,
    /// GLSL ES 1.00, through ANGLE's WebGL 1 validator (`glsl_es2/`).
    Essl100,
    /// GLSL ES 3.00: gl4's entry files but the tessellation stages, `#version 300 es`.
    Essl300,
    /// WGSL (`wgsl/`), validated by naga and run as naga's GLSL.
    Wgsl,
}

/// The native EGL context a profile renders on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NativeContext {
    /// OpenGL core profile of at least this version.
    DesktopCore { major: u32, minor: u32 },
    /// OpenGL ES of at least this version.
    Es { major: u32, minor: u32 },
}

impl std::fmt::Display for NativeContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NativeContext::DesktopCore { major, minor } => write!(f, "OpenGL {major}.{minor} core"),
            NativeContext::Es { major, minor } => write!(f, "OpenGL ES {major}.{minor}"),
        }
    }
}

/// One profile: what says what it is, in one entry of [`PROFILES`] (how it tessellates is its
/// backend's: `rig::Backend`, matched exhaustively).
#[derive(Debug)]
pub struct ProfileSpec {
    pub kind: ProfileKind,
    pub name: &'static str,
    /// The folder of its entry files.
    pub shader_dir: &'static str,
    pub dialect: Dialect,
    pub context: NativeContext,
}

/// The profile every other is compared against: gl4, the desktop original the port starts from.
pub const REFERENCE: ProfileKind = ProfileKind::Gl4;

/// The profiles, in [`ProfileKind`]'s order: a new profile is a variant and a line here.
pub const PROFILES: [ProfileSpec; 4] = [
    ProfileSpec {
        kind: ProfileKind::Gl4,
        name: "gl4",
        shader_dir: "glsl_gl4",
        dialect: Dialect::Glsl450,
        context: NativeContext::DesktopCore { major: 4, minor: 5 },
    },
    ProfileSpec {
        kind: ProfileKind::Webgl1,
        name: "webgl1",
        shader_dir: "glsl_es2",
        dialect: Dialect::Essl100,
        context: NativeContext::Es { major: 2, minor: 0 },
    },
    // WebGL 2.0 is OpenGL ES 3.0 (Mesa gives 3.2, which runs 3.00 shaders as 3.0 does); its
    // shaders are gl4's entry files compiled as GLSL ES 3.00 (crate::render::shaders).
    ProfileSpec {
        kind: ProfileKind::Webgl2,
        name: "webgl2",
        shader_dir: "glsl_gl4",
        dialect: Dialect::Essl300,
        context: NativeContext::Es { major: 3, minor: 0 },
    },
    // webgpu runs naga's GLSL 4.30 translation of its WGSL on the desktop context.
    ProfileSpec {
        kind: ProfileKind::Webgpu,
        name: "webgpu",
        shader_dir: "wgsl",
        dialect: Dialect::Wgsl,
        context: NativeContext::DesktopCore { major: 4, minor: 5 },
    },
];

impl ProfileKind {
    /// Every profile, gl4 first (the reference), in the order runs and tables list them.
    pub const ALL: [ProfileKind; 4] = [
        ProfileKind::Gl4,
        ProfileKind::Webgl1,
        ProfileKind::Webgl2,
        ProfileKind::Webgpu,
    ];

    /// This profile's entry in [`PROFILES`].
    pub fn spec(self) -> &'static ProfileSpec {
        let spec = &PROFILES[self as usize];
        debug_assert_eq!(spec.kind, self, "PROFILES is in ProfileKind's order");
        spec
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The folder holding this profile's shader sources.
    pub fn shader_dir(self) -> &'static str {
        self.spec().shader_dir
    }

    pub fn dialect(self) -> Dialect {
        self.spec().dialect
    }

    /// The profile every other is compared against: gl4, the desktop original.
    pub fn is_reference(self) -> bool {
        self == REFERENCE
    }
}

impl std::fmt::Display for ProfileKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// `--profile`: which profiles a command renders under.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileChoice {
    Gl4,
    Webgl1,
    Webgl2,
    Webgpu,
    /// gl4 and webgl1: the thesis' pair.
    Both,
    /// Every profile: gl4, webgl1, webgl2, webgpu.
    All,
}

impl ProfileChoice {
    pub const ALL: [ProfileChoice; 6] = [
        ProfileChoice::Gl4,
        ProfileChoice::Webgl1,
        ProfileChoice::Webgl2,
        ProfileChoice::Webgpu,
        ProfileChoice::Both,
        ProfileChoice::All,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ProfileChoice::Gl4 => "gl4",
            ProfileChoice::Webgl1 => "webgl1",
            ProfileChoice::Webgl2 => "webgl2",
            ProfileChoice::Webgpu => "webgpu",
            ProfileChoice::Both => "both",
            ProfileChoice::All => "all",
        }
    }

    /// The profiles chosen, gl4 first.
    pub fn profiles(self) -> Vec<ProfileKind> {
        match self {
            ProfileChoice::Gl4 => vec![ProfileKind::Gl4],
            ProfileChoice::Webgl1 => vec![ProfileKind::Webgl1],
            ProfileChoice::Webgl2 => vec![ProfileKind::Webgl2],
            ProfileChoice::Webgpu => vec![ProfileKind::Webgpu],
            ProfileChoice::Both => vec![ProfileKind::Gl4, ProfileKind::Webgl1],
            ProfileChoice::All => ProfileKind::ALL.to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_table_is_in_profile_order_and_names_each_once() {
        for (i, kind) in ProfileKind::ALL.into_iter().enumerate() {
            assert_eq!(PROFILES[i].kind, kind);
            assert_eq!(kind.spec().name, kind.to_string());
        }
        assert_eq!(PROFILES.len(), ProfileKind::ALL.len());
    }
}
