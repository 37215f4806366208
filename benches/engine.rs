//! Engine evaluation speed on the reference engines of `fuzzy::samples`.
//!
//! Run: `cargo bench --bench engine -- --warm-up-time 1 --measurement-time 3`.
//! Each iteration evaluates one input row of a fixed, deterministic sweep over the input
//! space, so the count of fired rules varies as in real use.

use criterion::{criterion_main, BatchSize, Criterion};
use fuzzy::samples::{grid3, llc, pd, tipper};
use fuzzy::EngineDef;
use std::hint::black_box;

/// `n` pseudo-random rows inside the box `[lo, hi]^dims` (a fixed LCG: reproducible).
fn rows(n: usize, dims: usize, lo: f64, hi: f64) -> Vec<f64> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n * dims)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

fn bench(c: &mut Criterion, name: &str, def: EngineDef, lo: f64, hi: f64) {
    let engine = def.build().expect("sample engines are valid");
    let dims = engine.num_inputs();
    let data = rows(1024, dims, lo, hi);
    let mut ev = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    let mut i = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            let row = &data[i * dims..(i + 1) * dims];
            i = (i + 1) % 1024;
            ev.evaluate(black_box(row), &mut out)
                .expect("finite inputs");
            black_box(out[0])
        })
    });
    // Batch form, to show evaluate_many's per-row cost.
    let mut many = vec![0.0; 1024 * engine.num_outputs()];
    c.bench_function(&format!("{name}/evaluate_many_1024"), |b| {
        b.iter_batched_ref(
            || (),
            |_| {
                ev.evaluate_many(black_box(&data), &mut many)
                    .expect("finite inputs")
            },
            BatchSize::SmallInput,
        )
    });
}

fn engines(c: &mut Criterion) {
    bench(c, "a_pd_2x5_25_rules", pd(), -1.0, 1.0);
    bench(c, "b_tipper_3_inputs", tipper(), 0.0, 10.0);
    bench(c, "c_grid_3x5_125_rules", grid3(), -1.0, 1.0);
    bench(c, "d_biped_llc_point_lists", llc(), -1.0, 1.0);
}

// criterion_group! generates an undocumented public function.
#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::engines);
}
use group::benches;
criterion_main!(benches);
