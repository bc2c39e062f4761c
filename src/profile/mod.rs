//! The profiles portloss renders under: gl4 (the desktop original), webgl1 (emulated through the
//! WebGL 1 gate), webgl2 (the driver's OpenGL ES 3.2 behind the WebGL 2 gate) and webgpu (the
//! passes written in WGSL, validated by naga with WebGPU's rules and run through naga's GLSL on
//! the OpenGL 4.5 context: [`crate::webgpu`]).

pub mod import;
pub mod tier;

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

impl ProfileKind {
    /// Every profile, gl4 first (the reference), in the order runs and tables list them.
    pub const ALL: [ProfileKind; 4] = [
        ProfileKind::Gl4,
        ProfileKind::Webgl1,
        ProfileKind::Webgl2,
        ProfileKind::Webgpu,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ProfileKind::Gl4 => "gl4",
            ProfileKind::Webgl1 => "webgl1",
            ProfileKind::Webgl2 => "webgl2",
            ProfileKind::Webgpu => "webgpu",
        }
    }

    /// The folder holding this profile's shader sources (webgl2 compiles gl4's as GLSL ES 3.00:
    /// [`crate::render::shaders`]).
    pub fn shader_dir(self) -> &'static str {
        match self {
            ProfileKind::Gl4 | ProfileKind::Webgl2 => "glsl_gl4",
            ProfileKind::Webgl1 => "glsl_es2",
            ProfileKind::Webgpu => "wgsl",
        }
    }
}

impl std::fmt::Display for ProfileKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// `--profile`: which profiles a command renders under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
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

/// `--tier`'s value parser: [`Tier::resolve`], its whole error chain in clap's message.
pub fn parse_tier_arg(name_or_file: &str) -> Result<Tier, String> {
    Tier::resolve(name_or_file).map_err(|e| format!("{e:#}"))
}
