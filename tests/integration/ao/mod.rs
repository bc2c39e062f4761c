//! The AO passes (linearize depth, SSAO, HBAO, HBAO+, blur, composite) and their ground truth.

mod analytic;
mod estimators;
mod interleave;
mod pipeline;
mod run;
mod truth;
