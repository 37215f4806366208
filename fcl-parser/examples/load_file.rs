//! Loads an FCL file into a ready engine `N` times (for profiling the loader):
//! `cargo run --release -p fcl-parser --example load_file -- FILE.fcl [N]`, or under
//! `valgrind --tool=callgrind`. Prints the rule count, the wall time and minor page faults
//! (Linux) of the first load (with allocation counting), then the median and range of the
//! wall time of the next ones (text in memory to engine, the engine's drop not included) and
//! their page faults, and the heap allocations of one load.
#![allow(clippy::unwrap_used)]

use std::time::Instant;

/// Minor page faults of this process so far (field 10 of `/proc/self/stat`), if readable.
fn minor_faults() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the command name (field 2) is in parentheses and may contain spaces
    let rest = &stat[stat.rfind(')')? + 2..];
    rest.split(' ').nth(7)?.parse().ok()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: load_file FILE.fcl [N]")?;
    let n: usize = args.next().map_or(Ok(1), |s| s.parse())?;
    let text = std::fs::read_to_string(path)?;
    let mut rules = 0;
    let mut err = None;
    let f0 = minor_faults();
    let t0 = Instant::now();
    let info = allocation_counter::measure(|| match fcl_parser::parse_engine(&text) {
        Ok(e) => rules = e.num_rules(),
        Err(e) => err = Some(e),
    });
    let first = t0.elapsed().as_secs_f64() * 1e3;
    let first_faults = match (f0, minor_faults()) {
        (Some(a), Some(b)) => b - a,
        _ => 0,
    };
    if let Some(e) = err {
        return Err(e.into());
    }
    let mut times = Vec::with_capacity(n);
    let mut faults = 0;
    for _ in 1..n {
        let f0 = minor_faults();
        let t0 = Instant::now();
        let e = fcl_parser::parse_engine(std::hint::black_box(&text))?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        if let (Some(a), Some(b)) = (f0, minor_faults()) {
            faults += b - a;
        }
        drop(std::hint::black_box(e));
    }
    times.sort_by(f64::total_cmp);
    let (median, lo, hi) = match times.as_slice() {
        [] => (f64::NAN, f64::NAN, f64::NAN),
        t => (t[t.len() / 2], t[0], t[t.len() - 1]),
    };
    println!(
        "{rules} rules; first load {first:.2} ms, {first_faults} minor faults; then {median:.2} ms per load (median of {}, {lo:.2}..{hi:.2}), {} minor faults per load; {} allocations ({} bytes total, peak {} bytes) in one load",
        times.len(),
        faults / times.len().max(1) as u64,
        info.count_total,
        info.bytes_total,
        info.bytes_max
    );
    Ok(())
}
