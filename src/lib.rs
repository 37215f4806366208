//! Umbrella package: re-exports the workspace crates for the top-level examples and benchmarks.

pub use biped;
pub use fcl_parser;
pub use fuzzy;
