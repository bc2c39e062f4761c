//! The WebGL 1 emulation: the gate, the rules, and the conformance cases.

mod builtins;
mod cts;
mod gate;
mod gate_sequences;
mod precision;
mod rules;
