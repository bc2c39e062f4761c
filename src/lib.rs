//! portloss: render one pipeline under desktop GL 4.5 (`gl4`) and an emulated WebGL 1 profile
//! (`webgl1`), and report pass by pass what the port costs in image quality and in time.
//!
//! Layers, top down (commands → rig → passes → profiles/gate → GL):
//! - [`cli`]: the commands (`run`, `sweep`, `tess`, `bench`, `check`, `browser-check`), one file
//!   each.
//! - [`rig`]: the set-up layer: a profile's context and backend ([`rig::Rig`]), scene set-up
//!   and geometry, frame loops and timing, the AO ground truth for a command.
//! - [`passes`]: the pass list built from what a scene needs, and the passes themselves.
//! - [`render`]: the GPU interface both profiles implement; gl4 (glow) and webgl1 (the gate).
//! - [`webgl1`]: the WebGL 1 emulation: ANGLE validation/translation, link-time checks, the API
//!   gate, and GLSL ES 1.00 validation as a page sees it (`portloss check`).
//! - [`profile`]: the two profiles and the WebGL 1 capability tiers; [`context`]: headless EGL.
//!
//! Beside them: [`scene`] (descriptions, built-in scenes, OBJ loading, welding), [`measure`]
//! (timing, image differences, the AO and profile comparisons), [`output`] (atomic output
//! folders, PNG, the run folder), [`report`] (the HTML port-loss report), [`browser`] (replaying a trace in headless Chromium, the
//! capability page), [`truth`] (the ray-traced AO ground truth), [`pn`] and
//! [`tess`] (the PN-triangle surface and the CPU tessellator), [`stiff`] (the stiff-case
//! catalogue and its runner, `portloss stiff`, which it serves beside [`cli`]: it runs `run`'s
//! frame through [`rig`] and `tess`'s table).

pub mod browser;
pub mod cli;
pub mod context;
pub mod measure;
pub mod output;
pub mod passes;
pub mod pn;
pub mod profile;
pub mod render;
pub mod report;
pub mod rig;
pub mod scene;
pub mod stiff;
pub mod tess;
pub mod thesis;
pub mod truth;
pub mod webgl1;
pub mod webgl2;
pub mod webgpu;
