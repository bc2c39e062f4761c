//! portloss: render one pipeline under desktop GL 4.5 (`gl4`) and an emulated WebGL 1 profile
//! (`webgl1`), and report pass by pass what the port costs in image quality and in time.
//!
//! Layout:
//! - [`context`]: headless EGL contexts for both profiles.
//! - [`profile`]: the two profiles and the WebGL 1 capability tiers.
//! - [`webgl1`]: the WebGL 1 emulation: ANGLE validation/translation, link-time checks, the API gate.
//! - [`scene`]: scene descriptions, built-in procedural scenes, OBJ loading, mesh welding.
//! - [`render`]: the GPU interface both profiles implement, and GPU resources.
//! - [`passes`]: the pass list built from what a scene needs, and the passes themselves.
//! - [`measure`]: timing and image comparison.
//! - [`output`]: atomic output directories, PNGs, the run record.
//! - [`run`]: `portloss run`, the side-by-side profile run; [`sweep`]: `portloss sweep`, AO parameter sweeps.
//! - [`check`]: `portloss check`, GLSL ES 1.00 validation as a WebGL 1 page sees it.
//! - [`pn`], [`tess`]: the PN-triangle surface and the CPU tessellator; [`tess_table`]: `portloss tess`.

pub mod ao_bench;
pub mod check;
pub mod context;
pub mod measure;
pub mod output;
pub mod passes;
pub mod pn;
pub mod profile;
pub mod render;
pub mod run;
pub mod scene;
pub mod sweep;
pub mod tess;
pub mod tess_table;
pub mod truth;
pub mod webgl1;
