//! The WebGPU side of portloss: WGSL validated as a WebGPU page's `createShaderModule` would
//! take it ([`wgsl`], `portloss check FILE.wgsl`), a stage made ready for the OpenGL 4.5 context
//! by naga's GLSL back end with its bindings ([`program`]), WebGPU's limits as tier data
//! ([`tier`]) and PN tessellation as a compute pass ([`crate::passes::tess_compute`]). The `webgpu` profile runs every pass
//! from `wgsl/` through them ([`crate::render::webgpu_native`]).

pub mod program;
pub use crate::profile::webgpu_tier as tier;
pub mod uniformity;
pub mod wgsl;
