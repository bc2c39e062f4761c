//! portloss: render one pipeline under desktop GL 4.5 (`gl4`) and three web profiles —
//! `webgl1` (emulated through the WebGL 1 gate), `webgl2` and `webgpu` — and report pass by pass
//! what the port costs in image quality and in time.
//!
//! The modules form layers, stated in [`LAYERS`] (bottom first): a module uses only modules of
//! lower layers, never one of its own layer or above, so the module graph has no cycle.
//! `tests/integration/layers.rs` reads every `crate::` reference in `src/` and fails on an
//! upward one.
//!
//! - foundation: [`scene`] (descriptions, built-in scenes, OBJ loading), [`pn`] (the PN-triangle
//!   surface), [`profile`] (the four profiles as one table, their tiers, [`profile::Under`]),
//!   [`output`] (atomic output folders, PNG).
//! - [`tess`] (the CPU tessellator), [`context`] (headless EGL), [`shaders`] (every profile's
//!   shader sources, embedded, and `#include` expansion with its line map), [`faults`] (the
//!   thesis' faults as switches the backends and passes read).
//! - the web APIs' rules: [`webgl1`] (ANGLE validation and translation, link-time checks, the
//!   WebGL 1 gate, the trace format of webgl1's and webgl2's calls), then [`webgl2`] and
//!   [`webgpu`] (WGSL through naga).
//! - [`render`]: the GPU interface every profile implements, and its backends.
//! - [`measure`]: timing, image differences, metrics.
//! - [`passes`]: the pass list a scene needs, and the passes.
//! - [`truth`]: the ray-traced AO ground truth.
//! - [`report`]: the HTML port-loss report from run records.
//! - [`rig`]: a profile's context and backend, scene set-up, frame loops, a whole run and its
//!   folder, `tess`'s table.
//! - [`stiff`] (the stiff-case catalogue), [`browser`] (replay in a real browser).
//! - [`thesis`]: the 2017 thesis reproduced (its runs, the browser's FLIP bar); [`exec`]: a
//!   native GLES 2 program run with its calls through the WebGL 1 gate (the `portloss-gles`
//!   interposer in `interpose/`).
//! - [`cli`]: the commands; the only module that uses clap. Commands turn their flags into the
//!   plain option structs the layers below take.

/// The layers of the module graph, bottom first: a module may use modules of lower layers only.
pub const LAYERS: &[&[&str]] = &[
    &["scene", "pn", "profile", "output"],
    &["tess", "context", "shaders", "faults"],
    &["webgl1"],
    &["webgl2", "webgpu"],
    &["render"],
    &["measure"],
    &["passes"],
    &["truth"],
    &["report"],
    &["rig"],
    &["stiff", "browser"],
    &["thesis", "exec"],
    &["cli"],
];

pub mod browser;
pub mod cli;
pub mod context;
pub mod exec;
pub mod faults;
pub mod measure;
pub mod output;
pub mod passes;
pub mod pn;
pub mod profile;
pub mod render;
pub mod report;
pub mod rig;
pub mod scene;
pub mod shaders;
pub mod stiff;
pub mod tess;
pub mod thesis;
pub mod truth;
pub mod webgl1;
pub mod webgl2;
pub mod webgpu;
