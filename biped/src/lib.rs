//! biped crate (work in progress).
