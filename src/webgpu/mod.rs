//! The WebGPU side of portloss (issue 13, begun): WGSL validated as a WebGPU page's
//! `createShaderModule` would take it ([`wgsl`], `portloss check FILE.wgsl`), and the first
//! WGSL pass, PN tessellation as a compute pass ([`pn`]), run through naga's GLSL output. There
//! is no `webgpu` profile yet: the other passes are not written in WGSL.

pub mod pn;
pub mod program;
pub mod tier;
pub mod wgsl;
