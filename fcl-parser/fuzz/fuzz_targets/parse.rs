//! Arbitrary bytes through the whole reader (lex, parse, lower, engine checks, lints), then
//! the writer: nothing may panic, and whatever loads must round-trip through the writer.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for dialect in [
        fcl_parser::Dialect::Tolerant,
        fcl_parser::Dialect::Strict,
        fcl_parser::Dialect::JFuzzyLogic,
    ] {
        let opts = fcl_parser::Options {
            dialect,
            lints: true,
            ..fcl_parser::Options::default()
        };
        match fcl_parser::load_bytes(data, &opts) {
            Ok(doc) => {
                for b in &doc.blocks {
                    let text = fcl_parser::write(b.def());
                    let back = fcl_parser::parse(&text).expect("written FCL reads back");
                    assert_eq!(&back, b.def(), "round trip");
                }
            }
            Err(e) => {
                let _ = e.render(data, "fuzz.fcl", fcl_parser::Style::plain());
            }
        }
    }
});
