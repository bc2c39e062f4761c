//! Measuring: pass timing and image comparison.

pub mod image_diff;
pub mod metrics;
pub mod timing;
