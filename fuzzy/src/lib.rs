//! fuzzy crate (work in progress).
