//! fcl-parser crate (work in progress).
