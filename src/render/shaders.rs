//! Shader sources, embedded at build time from `glsl_gl4/` and `glsl_es2/` so the binary runs
//! from anywhere. Labels are the repository paths, for error messages.

use crate::profile::ProfileKind;

macro_rules! shader_table {
    ($dir:literal: $($file:literal),* $(,)?) => {
        &[$(($file, concat!($dir, "/", $file), include_str!(concat!("../../", $dir, "/", $file)))),*]
    };
}

/// (file name, label, source).
type Table = &'static [(&'static str, &'static str, &'static str)];

const GL4: Table = shader_table!("glsl_gl4":
    "geometry.vert", "geometry.frag", "fullscreen.vert", "shade.frag",
    "pn.vert", "pn.tesc", "pn.tese",
    // AO passes (src/passes/ao/).
    "linearize.frag", "ssao.frag", "hbao.frag", "hbao_deinterleave.frag", "hbao_layer.frag",
    "hbao_reinterleave.frag", "blur.frag", "composite.frag", "slice_ids.frag", "slice_check.frag",
);

const ES2: Table = shader_table!("glsl_es2":
    "geometry.vert", "geometry.frag", "fullscreen.vert", "shade.frag",
    // AO passes (src/passes/ao/).
    "linearize.frag", "ssao.frag", "hbao.frag", "hbao_deinterleave.frag", "hbao_layer.frag",
    "hbao_reinterleave.frag", "blur.frag", "composite.frag", "slice_ids.frag", "slice_check.frag",
    "hbao_reinterleave_half.frag",
    // PN tessellation in the vertex shader (src/passes/tess_vs.rs).
    "pn_lattice.vert", "pn_capture.frag",
);

/// The label and source of `file` (e.g. `geometry.frag`) for a profile.
pub fn source(profile: ProfileKind, file: &str) -> Option<(&'static str, &'static str)> {
    let table = match profile {
        ProfileKind::Gl4 => GL4,
        ProfileKind::Webgl1 => ES2,
    };
    table
        .iter()
        .find(|(name, _, _)| *name == file)
        .map(|(_, label, src)| (*label, *src))
}

/// Every embedded source, for tests that check them all.
pub fn all(profile: ProfileKind) -> impl Iterator<Item = (&'static str, &'static str)> {
    let table = match profile {
        ProfileKind::Gl4 => GL4,
        ProfileKind::Webgl1 => ES2,
    };
    table.iter().map(|(_, label, src)| (*label, *src))
}
