//! The direct load path (rules read straight into the rule base) against the syntax-tree
//! path, on arbitrary text: whenever `load_direct` returns an engine, `load_str` must
//! accept the text too and give the same definition, and `load_engine` (direct first,
//! syntax tree as fallback) must fail exactly when `load_str` fails, with the same error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    for dialect in [
        fcl_parser::Dialect::Tolerant,
        fcl_parser::Dialect::Strict,
        fcl_parser::Dialect::JFuzzyLogic,
    ] {
        let opts = fcl_parser::Options {
            dialect,
            lints: false,
            ..fcl_parser::Options::default()
        };
        let tree = fcl_parser::load_str(src, &opts);
        let first = tree.as_ref().map(|doc| doc.block(None));
        if let Some(direct) = fcl_parser::load_direct(src, &opts) {
            match &first {
                Ok(Ok(def)) => assert_eq!(direct.def(), *def, "direct and tree engines differ"),
                other => panic!("direct path read a text the tree path rejects: {other:?}"),
            }
        }
        match (fcl_parser::load_engine(src, &opts), &first) {
            (Ok(e), Ok(Ok(def))) => assert_eq!(e.def(), *def),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            (Err(a), Ok(Err(b))) => assert_eq!(a.to_string(), b.to_string()),
            (a, b) => panic!("load_engine and load_str disagree: {:?} vs {:?}", a.is_ok(), b),
        }
    }
});
