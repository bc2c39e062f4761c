//! The ray-traced AO ground truth: adaptive sampling, the tracers' benchmark, its cache, its
//! cost, and analytic scenes.

mod adaptive;
mod bench;
mod cache;
mod cost;
pub(crate) mod scenes;
