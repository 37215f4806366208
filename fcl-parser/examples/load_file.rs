//! Loads an FCL file into a ready engine `N` times (for profiling the loader):
//! `cargo run --release -p fcl-parser --example load_file -- FILE.fcl [N]`, or under
//! `valgrind --tool=callgrind`. Prints the rule count, the mean wall time and the number of
//! heap allocations of one load.
#![allow(clippy::unwrap_used)]

use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: load_file FILE.fcl [N]")?;
    let n: usize = args.next().map_or(Ok(1), |s| s.parse())?;
    let text = std::fs::read_to_string(path)?;
    let mut rules = 0;
    let mut err = None;
    let info = allocation_counter::measure(|| match fcl_parser::parse_engine(&text) {
        Ok(e) => rules = e.num_rules(),
        Err(e) => err = Some(e),
    });
    if let Some(e) = err {
        return Err(e.into());
    }
    let t0 = Instant::now();
    for _ in 1..n {
        let e = fcl_parser::parse_engine(std::hint::black_box(&text))?;
        std::hint::black_box(e);
    }
    let dt = t0.elapsed().as_secs_f64() / (n.max(2) - 1) as f64;
    println!(
        "{rules} rules; {:.2} ms per load; {} allocations ({} bytes total, peak {} bytes) in one load",
        dt * 1e3,
        info.count_total,
        info.bytes_total,
        info.bytes_max
    );
    Ok(())
}
