//! Fixture lookup shared by the test binaries.
#![allow(dead_code)] // each test binary uses its own part

use std::path::{Path, PathBuf};

use fcl_parser::Dialect;

/// `tests/fixtures/<kind>`.
pub fn dir(kind: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(kind)
}

/// The `.fcl` files of `tests/fixtures/<kind>`, sorted.
pub fn fcl_files(kind: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir(kind))
        .expect("fixture dir")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "fcl"))
        .collect();
    v.sort();
    v
}

/// The dialect a fixture is read in: file-name prefix `strict_`, `jfl_`, else tolerant.
pub fn dialect_of(p: &Path) -> Dialect {
    let n = p
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    if n.starts_with("strict_") {
        Dialect::Strict
    } else if n.starts_with("jfl_") {
        Dialect::JFuzzyLogic
    } else {
        Dialect::Tolerant
    }
}
