//! What several areas' tests share: AO set-up on a rig, ground-truth requests, and image
//! tolerances that print every statistic and write PNGs when they fail.
#![allow(dead_code)]

pub mod ao;
pub mod browser_page;
pub mod tolerance;
pub mod truth;
