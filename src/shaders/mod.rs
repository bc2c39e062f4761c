//! Shader sources, embedded at build time so the binary runs from anywhere: each profile's entry
//! files (`glsl_gl4/`, `glsl_es2/`) and the shared library they `#include` (`glsl_shared/`);
//! webgpu's WGSL entry files and their library, both in `wgsl/` (an entry `NAME.vert` or
//! `NAME.frag` is `wgsl/NAME.vert.wgsl`, `wgsl/NAME.frag.wgsl`). Labels are the repository
//! paths, for error messages.
//!
//! webgl2 has no folder of its own: it compiles gl4's entry files (all but the tessellation
//! stages) as GLSL ES 3.00, their `#version 450 core` line replaced by `#version 300 es` and the
//! precision statements of [`WEBGL2_HEADER`] inserted after it ([`ShaderSource::as_dialect`]). So
//! gl4's entry files are written in the common subset of GLSL 4.50 core and GLSL ES 3.00, which
//! ANGLE's WebGL 2 validator enforces whenever a webgl2 program is built.
//!
//! An entry file holds only what the port changes (fetch or UV sampling, array layer or
//! separate textures, outputs, precision) and defines the functions the library files it
//! includes ask for; the algorithms are in `glsl_shared/`, written once in the common subset
//! of GLSL 4.50 core and GLSL ES 1.00.

pub mod include;

use crate::profile::{Dialect, ProfileKind};
use anyhow::{anyhow, Result};
pub use include::ShaderSource;

macro_rules! shader_table {
    ($dir:literal: $($file:literal),* $(,)?) => {
        &[$(($file, concat!($dir, "/", $file), include_str!(concat!("../../", $dir, "/", $file)))),*]
    };
}

/// Uniform values the passes set (a backend uploads them; WGSL packs them into a uniform buffer).
#[derive(Debug, Clone, Copy)]
pub enum Uniform {
    Int(i32),
    Float(f32),
    Vec2([f32; 2]),
    Vec3([f32; 3]),
    Vec4([f32; 4]),
    Mat3([f32; 9]),
    Mat4([f32; 16]),
}

/// (file name, label, source).
type Table = &'static [(&'static str, &'static str, &'static str)];

const GL4: Table = shader_table!("glsl_gl4":
    "geometry.vert", "geometry.frag", "fullscreen.vert", "shade.frag",
    "pn.vert", "pn.tesc", "pn.tese",
    // webgl2's PN in the vertex shader (src/passes/tess_instanced.rs).
    "pn_lattice.vert",
    // AO passes (src/passes/ao/).
    "linearize.frag", "ssao.frag", "hbao.frag", "hbao_deinterleave.frag", "hbao_layer.frag",
    "hbao_reinterleave.frag", "blur.frag", "composite.frag", "slice_ids.frag", "slice_check.frag",
);

const ES2: Table = shader_table!("glsl_es2":
    "geometry.vert", "geometry.frag", "fullscreen.vert", "shade.frag",
    // AO passes (src/passes/ao/).
    "linearize.frag", "ssao.frag", "hbao.frag", "hbao_deinterleave.frag", "hbao_layer.frag",
    "hbao_reinterleave.frag", "blur.frag", "composite.frag", "slice_ids.frag", "slice_check.frag",
    // PN tessellation in the vertex shader (src/passes/tess_vs.rs).
    "pn_lattice.vert", "pn_capture.frag",
);

/// The library both dialects include.
const SHARED: Table = shader_table!("glsl_shared":
    "packing.glsl", "gbuffer.glsl", "depth.glsl", "view.glsl", "lighting.glsl", "interleave.glsl",
    "ssao.glsl", "horizon.glsl", "blur.glsl", "pn.glsl",
);

/// webgpu's entry files (name as the passes ask for it, label, WGSL).
const WGSL_ENTRIES: Table = &[
    (
        "geometry.vert",
        "wgsl/geometry.vert.wgsl",
        include_str!("../../wgsl/geometry.vert.wgsl"),
    ),
    (
        "geometry.frag",
        "wgsl/geometry.frag.wgsl",
        include_str!("../../wgsl/geometry.frag.wgsl"),
    ),
    (
        "fullscreen.vert",
        "wgsl/fullscreen.vert.wgsl",
        include_str!("../../wgsl/fullscreen.vert.wgsl"),
    ),
    (
        "shade.frag",
        "wgsl/shade.frag.wgsl",
        include_str!("../../wgsl/shade.frag.wgsl"),
    ),
    (
        "linearize.frag",
        "wgsl/linearize.frag.wgsl",
        include_str!("../../wgsl/linearize.frag.wgsl"),
    ),
    (
        "ssao.frag",
        "wgsl/ssao.frag.wgsl",
        include_str!("../../wgsl/ssao.frag.wgsl"),
    ),
    (
        "hbao.frag",
        "wgsl/hbao.frag.wgsl",
        include_str!("../../wgsl/hbao.frag.wgsl"),
    ),
    (
        "hbao_deinterleave.frag",
        "wgsl/hbao_deinterleave.frag.wgsl",
        include_str!("../../wgsl/hbao_deinterleave.frag.wgsl"),
    ),
    (
        "hbao_layer.frag",
        "wgsl/hbao_layer.frag.wgsl",
        include_str!("../../wgsl/hbao_layer.frag.wgsl"),
    ),
    (
        "hbao_reinterleave.frag",
        "wgsl/hbao_reinterleave.frag.wgsl",
        include_str!("../../wgsl/hbao_reinterleave.frag.wgsl"),
    ),
    (
        "blur.frag",
        "wgsl/blur.frag.wgsl",
        include_str!("../../wgsl/blur.frag.wgsl"),
    ),
    (
        "composite.frag",
        "wgsl/composite.frag.wgsl",
        include_str!("../../wgsl/composite.frag.wgsl"),
    ),
    (
        "slice_ids.frag",
        "wgsl/slice_ids.frag.wgsl",
        include_str!("../../wgsl/slice_ids.frag.wgsl"),
    ),
    (
        "slice_check.frag",
        "wgsl/slice_check.frag.wgsl",
        include_str!("../../wgsl/slice_check.frag.wgsl"),
    ),
];

/// The WGSL library webgpu's entry files `#include`.
const WGSL_LIBRARY: Table = shader_table!("wgsl":
    "texel.wgsl", "gbuffer.wgsl", "view.wgsl", "lighting.wgsl", "interleave.wgsl", "ssao.wgsl", "horizon.wgsl", "blur.wgsl",
);

/// gl4's tessellation stages, which webgl2 does not have.
pub const TESSELLATION_FILES: [&str; 3] = ["pn.vert", "pn.tesc", "pn.tese"];

/// The lines webgl2 inserts after `#version 300 es`: GLSL ES 3.00 has no default float
/// precision in fragment shaders and defaults samplers to lowp there (§4.5.4), where GLSL 4.50
/// computes everything at full precision.
pub const WEBGL2_HEADER: [&str; 4] = [
    "precision highp float;",
    "precision highp int;",
    "precision highp sampler2D;",
    "precision highp sampler2DArray;",
];
/// The pseudo-file those lines are reported under.
pub const WEBGL2_HEADER_LABEL: &str = "<webgl2 header>";

/// A profile's entry files: (file name, label, source).
fn table(
    profile: ProfileKind,
) -> impl Iterator<Item = &'static (&'static str, &'static str, &'static str)> {
    let (files, skip): (Table, &[&str]) = match profile.dialect() {
        Dialect::Glsl450 => (GL4, &[]),
        Dialect::Essl100 => (ES2, &[]),
        Dialect::Essl300 => (GL4, &TESSELLATION_FILES),
        Dialect::Wgsl => (WGSL_ENTRIES, &[]),
    };
    files
        .iter()
        .filter(move |(name, _, _)| !skip.contains(name))
}

/// The label and text of entry file `file` (e.g. `geometry.frag`) of a profile, unexpanded.
pub fn source(profile: ProfileKind, file: &str) -> Option<(&'static str, &'static str)> {
    table(profile)
        .find(|(name, _, _)| *name == file)
        .map(|(_, label, src)| (*label, *src))
}

/// The label and text of library file `name` (e.g. `horizon.glsl`).
pub fn library(name: &str) -> Option<(&'static str, &'static str)> {
    SHARED
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, label, src)| (*label, *src))
}

/// Every library file: (name, label, text).
pub fn library_files() -> impl Iterator<Item = (&'static str, &'static str, &'static str)> {
    SHARED.iter().copied()
}

/// Resolves `#include "name"` against the embedded library.
pub fn resolve_library(_including: &str, name: &str) -> Option<(String, String)> {
    library(name).map(|(label, text)| (label.to_string(), text.to_string()))
}

/// Resolves `#include "name.wgsl"` against the embedded WGSL library.
pub fn resolve_wgsl_library(_including: &str, name: &str) -> Option<(String, String)> {
    WGSL_LIBRARY
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, label, text)| (label.to_string(), text.to_string()))
}

/// Every WGSL library file: (name, label, text).
pub fn wgsl_library_files() -> impl Iterator<Item = (&'static str, &'static str, &'static str)> {
    WGSL_LIBRARY.iter().copied()
}

/// Entry file `file` of a profile with its includes expanded and `defines` inserted after the
/// `#version` line: what the compiler gets, with its line map.
pub fn load(profile: ProfileKind, file: &str, defines: &[(&str, String)]) -> Result<ShaderSource> {
    let dialect = profile.dialect();
    let (label, text) = source(profile, file).ok_or_else(|| match dialect {
        // The backend refuses a tessellation program under its profile's rule before it asks.
        Dialect::Essl300 if TESSELLATION_FILES.contains(&file) => {
            anyhow!("{file}: GLSL ES 3.00 has no tessellation stages")
        }
        _ => anyhow!("{}/{file}: no such shader", profile.shader_dir()),
    })?;
    if dialect == Dialect::Wgsl {
        // WGSL has no preprocessor: a pass's constants are pipeline constants, which the
        // backend sets when it builds the stage (crate::webgpu::program::translate).
        if !defines.is_empty() {
            anyhow::bail!(
                "{label}: WGSL takes the pass's constants as pipeline constants, not as #define lines"
            );
        }
        return ShaderSource::expand(label, text, &resolve_wgsl_library);
    }
    let expanded = ShaderSource::expand(label, text, &resolve_library)?;
    let expanded = match dialect {
        Dialect::Essl300 => expanded.as_dialect(
            "#version 300 es",
            WEBGL2_HEADER_LABEL,
            &WEBGL2_HEADER.map(|l| format!("{l}\n")),
        ),
        _ => expanded,
    };
    Ok(expanded.with_defines(defines))
}

/// Every embedded entry file of a profile: (file name, label).
pub fn entries(profile: ProfileKind) -> impl Iterator<Item = (&'static str, &'static str)> {
    table(profile).map(|(name, label, _)| (*name, *label))
}

/// The line of a library file's header after which it lists what the entry file must define
/// before including it, one item a line: `//   #define A, B   why` or
/// `//   TYPE NAME(ARGS);   what`. A file that needs nothing says `Needs nothing from the entry
/// file.` instead.
pub const NEEDS_HEADER: &str = "// Before the #include, the entry file defines:";

/// The `#define`d names and function prototypes library file `text` needs ([`NEEDS_HEADER`]).
pub fn library_needs(text: &str) -> (Vec<String>, Vec<String>) {
    let mut defines = Vec::new();
    let mut functions = Vec::new();
    let items = text
        .lines()
        .skip_while(|l| !l.starts_with(NEEDS_HEADER))
        .skip(1)
        .take_while(|l| l.starts_with("//   "));
    for line in items {
        let item = line.trim_start_matches('/').trim();
        if let Some(names) = item.strip_prefix("#define ") {
            let names = names.split("  ").next().unwrap_or("");
            defines.extend(names.split(',').map(|n| n.trim().to_string()));
        } else if let Some(end) = item.find(");") {
            functions.push(item[..end + 2].to_string());
        }
    }
    (defines, functions)
}

/// Library file `name` on its own in a fragment shader of `profile`'s dialect, with stand-ins
/// (value 2 for each define, functions returning 0) for what its header says it needs: every
/// library file must compile like this in both dialects.
pub fn standalone(profile: ProfileKind, name: &str) -> Result<ShaderSource> {
    let (label, text) = library(name).ok_or_else(|| anyhow!("glsl_shared/{name}: no such file"))?;
    let (defines, functions) = library_needs(text);
    let mut src = match profile.dialect() {
        Dialect::Wgsl => anyhow::bail!("{label}: a GLSL library file; {profile}'s is wgsl/"),
        Dialect::Glsl450 => "#version 450 core\n".to_string(),
        Dialect::Essl300 => format!("#version 300 es\n{}\n", WEBGL2_HEADER.join("\n")),
        Dialect::Essl100 => {
            "#version 100\n#ifdef GL_FRAGMENT_PRECISION_HIGH\nprecision highp float;\n\
                                #else\nprecision mediump float;\n#endif\n"
                .to_string()
        }
    };
    for d in defines {
        src.push_str(&format!("#define {d} 2\n"));
    }
    for f in functions {
        let ret = f.split_whitespace().next().unwrap_or("void");
        let body = if ret == "void" {
            String::new()
        } else {
            format!("return {ret}(0.0);")
        };
        src.push_str(&format!("{} {{ {body} }}\n", f.trim_end_matches(';')));
    }
    src.push_str(&format!("#include \"{name}\"\nvoid main() {{}}\n"));
    let harness = format!("{label} (alone)");
    ShaderSource::expand(&harness, &src, &resolve_library)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_library_file_says_what_it_needs() {
        for (_, label, text) in library_files() {
            let says_nothing = text.contains("// Needs nothing from the entry file.");
            let lists = text.lines().any(|l| l.starts_with(NEEDS_HEADER));
            assert!(
                says_nothing != lists,
                "{label}: one of the two header forms"
            );
            if lists {
                let (defines, functions) = library_needs(text);
                assert!(!defines.is_empty() || !functions.is_empty(), "{label}");
            }
        }
    }

    #[test]
    fn a_library_file_names_what_it_needs() {
        let (_, _, text) = SHARED
            .iter()
            .find(|(n, _, _)| *n == "horizon.glsl")
            .unwrap();
        let (defines, functions) = library_needs(text);
        assert_eq!(
            defines,
            [
                "DIRECTIONS",
                "STEPS",
                "FULL_RES_FIRST_STEP",
                "FIRST_GRID_STEP"
            ]
        );
        assert_eq!(
            functions,
            ["float depthAt(vec2 pix);", "float cellDepthAt(vec2 cell);"]
        );
    }
}
