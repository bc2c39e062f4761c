//! The WebGPU side of portloss (issue 13, begun): WGSL validated as a WebGPU page's
//! `createShaderModule` would take it ([`wgsl`], `portloss check FILE.wgsl`).

pub mod wgsl;
