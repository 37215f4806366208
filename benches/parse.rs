//! Parser throughput on generated 1 MB and 4 MB FCL files (MB/s via criterion's
//! `Throughput::Bytes`), and text → ready engine (`parse_engine`) on 1, 4 and 8 MB files
//! shaped like the comparison harness's (`benches/compare/gen.py`, `big_fcl`).
//!
//! `cargo bench --bench parse -- --warm-up-time 1 --measurement-time 3`

// criterion's macros generate undocumented functions
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fcl_parser::{Dialect, Options};

/// A controller with 8 inputs and a rule block filling the file up to `bytes`.
fn generate(bytes: usize) -> String {
    let mut s = String::from("FUNCTION_BLOCK big\nVAR_INPUT\n");
    for i in 0..8 {
        s.push_str(&format!("    in{i} : REAL;\n"));
    }
    s.push_str("END_VAR\nVAR_OUTPUT\n    out : REAL;\nEND_VAR\n");
    for i in 0..8 {
        s.push_str(&format!(
            "FUZZIFY in{i}\n    RANGE := (0 .. 10);\n    TERM low := (0, 1) (5, 0);\n    TERM mid := TRIAN 2.5 5 7.5;\n    TERM high := (5, 0) (10, 1);\nEND_FUZZIFY\n"
        ));
    }
    s.push_str("DEFUZZIFY out\n    TERM a := 0;\n    TERM b := 5;\n    TERM c := 10;\n    METHOD : COGS;\n    DEFAULT := 0;\nEND_DEFUZZIFY\n");
    s.push_str("RULEBLOCK rules\n    AND : MIN;\n    ACCU : MAX;\n");
    let terms = ["low", "mid", "high"];
    let mut n = 0usize;
    while s.len() + 200 < bytes {
        n += 1;
        let t = |k: usize| terms[(n / 3usize.pow(k as u32)) % 3];
        s.push_str(&format!(
            "    RULE {n} : IF in0 IS {} AND in1 IS {} AND (in2 IS {} OR in3 IS NOT {}) THEN out IS {} WITH 0.{};\n",
            t(0),
            t(1),
            t(2),
            t(3),
            ["a", "b", "c"][n % 3],
            n % 10
        ));
    }
    s.push_str("END_RULEBLOCK\nEND_FUNCTION_BLOCK\n");
    s
}

/// The shape of `benches/compare/gen.py`'s `big_fcl` (16 inputs of 9 point-list terms, one
/// output, rules of three random literals, one statement per line), with a fixed LCG in
/// place of Python's generator.
fn big_fcl(bytes: usize) -> String {
    let (n_in, n_terms) = (16usize, 9usize);
    let mut s = String::from("FUNCTION_BLOCK big\nVAR_INPUT\n");
    for i in 0..n_in {
        s.push_str(&format!("x{i} : REAL;\n"));
    }
    s.push_str("END_VAR\nVAR_OUTPUT\ny : REAL;\nEND_VAR\n");
    let tri = |t: usize| {
        let a = t as f64 / n_terms as f64;
        format!(
            "({a:.4}, 0) ({:.4}, 1) ({:.4}, 0)",
            a + 0.5 / n_terms as f64,
            a + 1.0 / n_terms as f64
        )
    };
    for i in 0..n_in {
        s.push_str(&format!("FUZZIFY x{i}\n"));
        for t in 0..n_terms {
            s.push_str(&format!("TERM t{t} := {};\n", tri(t)));
        }
        s.push_str("END_FUZZIFY\n");
    }
    s.push_str("DEFUZZIFY y\n");
    for t in 0..n_terms {
        s.push_str(&format!("TERM o{t} := {};\n", tri(t)));
    }
    s.push_str("ACCU : MAX;\nMETHOD : COG;\nDEFAULT := 0;\nRANGE := (0 .. 1);\nEND_DEFUZZIFY\n");
    s.push_str("RULEBLOCK rules\nAND : MIN;\nOR : MAX;\nACT : MIN;\n");
    let mut seed = 7u64;
    let mut next = |n: usize| {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((seed >> 33) % n as u64) as usize
    };
    let tail = "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
    let mut k = 0;
    while s.len() + tail.len() < bytes {
        k += 1;
        let mut vs = [0usize; 3];
        for j in 0..3 {
            vs[j] = loop {
                let v = next(n_in);
                if !vs[..j].contains(&v) {
                    break v;
                }
            };
        }
        let cond: Vec<String> = vs
            .iter()
            .map(|v| format!("x{v} is t{}", next(n_terms)))
            .collect();
        s.push_str(&format!(
            "RULE {k} : if {} then y is o{};\n",
            cond.join(" and "),
            next(n_terms)
        ));
    }
    s.push_str(tail);
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("engine");
    g.sample_size(10);
    for mb in [1usize, 4, 8] {
        let text = big_fcl(mb << 20);
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.bench_with_input(
            BenchmarkId::new("load", format!("{mb}MB")),
            &text,
            |b, t| b.iter(|| fcl_parser::parse_engine(t).map(|e| e.num_rules())),
        );
    }
    g.finish();

    let mut g = c.benchmark_group("parse");
    g.sample_size(10);
    for mb in [1usize, 4] {
        let text = generate(mb << 20);
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.bench_with_input(
            BenchmarkId::new("syntax", format!("{mb}MB")),
            &text,
            |b, t| b.iter(|| fcl_parser::parse_ast(t, Dialect::Tolerant).map(|f| f.blocks.len())),
        );
        let opts = Options {
            dialect: Dialect::Tolerant,
            lints: false,
            ..Options::default()
        };
        g.bench_with_input(
            BenchmarkId::new("load", format!("{mb}MB")),
            &text,
            |b, t| b.iter(|| fcl_parser::load_str(t, &opts).map(|d| d.blocks.len())),
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
