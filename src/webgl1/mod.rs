//! The WebGL 1 emulation: ANGLE validation and translation of GLSL ES 1.00, link-time checks
//! (sampler counts, varying and uniform packing), the tier's precision model enforced on ANGLE's
//! translation ([`precision`], over the reader of that translation, [`essl`]), and the API gate
//! that is the webgl1 profile's one door to GL. Every refusal cites a rule of [`rules`].
//! [`check`] validates shader files as a page would (`portloss check`). [`trace`] records what
//! the gate forwards, for replay in a real browser.

pub mod angle;
pub mod check;
pub mod essl;
pub mod gate;
pub mod interface;
pub mod link;
pub mod packing;
pub mod precision;
pub mod rules;
pub mod trace;
mod underscores;
pub mod uniforms;
