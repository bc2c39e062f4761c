//! Measuring: pass timing, image differences and error metrics, and the comparisons the commands
//! report ([`ao::AoComparison`], [`crate::rig::profile_diff::ProfileDiff`]).

pub mod ao;
pub mod coverage;
pub mod image_diff;
pub mod metrics;
pub mod pareto;
pub mod rng;
pub mod timing;

pub use ao::{AoComparison, AoOutputs, AoReferences, TruthReferences};
