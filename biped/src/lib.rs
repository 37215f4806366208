//! biped crate (work in progress).

pub mod plot;
pub mod summary;
pub mod trajectory;
