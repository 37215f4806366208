//! Umbrella package of the workspace: re-exports the three crates for the top-level examples
//! and benchmarks, and compiles the README's examples as doctests.
#![doc = include_str!("../README.md")]

pub use biped;
pub use fcl_parser;
pub use fuzzy;
