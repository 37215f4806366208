//! A small driver for instruction counts of `Evaluator::evaluate` (callgrind is
//! repeatable on a noisy machine where timings are not):
//!
//! ```text
//! cargo build --release -p fuzzy --example count_eval
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/count_eval pd 10000
//! ```
//!
//! Run it twice with different counts and divide the difference of the totals by the
//! difference of the counts to get instructions per evaluation. The input rows are the
//! same fixed pseudo-random sweep as `benches/engine.rs`.

use fuzzy::samples::{grid3, llc, pd, tipper};
use std::hint::black_box;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "pd".into());
    let n: usize = args.next().map_or(Ok(10_000), |s| s.parse())?;
    let (def, lo, hi) = match name.as_str() {
        "pd" => (pd(), -1.0, 1.0),
        "tipper" => (tipper(), 0.0, 10.0),
        "grid3" => (grid3(), -1.0, 1.0),
        // Beyond the position universe (±π/4) on purpose: errors do leave it.
        "llc" => (llc(), -1.0, 1.0),
        other => return Err(format!("unknown engine {other}: pd, tipper, grid3 or llc").into()),
    };
    let engine = def.build()?;
    let dims = engine.num_inputs();
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let data: Vec<f64> = (0..1024 * dims)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect();
    let mut ev = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    let mut sum = 0.0;
    for k in 0..n {
        let i = k % 1024;
        ev.evaluate(black_box(&data[i * dims..(i + 1) * dims]), &mut out)?;
        sum += black_box(out[0]);
    }
    println!("{name}: {n} evaluations, checksum {sum:.12}");
    Ok(())
}
