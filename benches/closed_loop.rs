//! Benchmarks of the closed loop of issue 5: one controller evaluation (HLC and the six LLC
//! evaluations of eqs. 8–10) and the whole 5 s swapped-universe paper scenario (RK4 at
//! 0.5 ms with the controller in every stage, 1 ms recording, projection after each step).
//!
//! Run: `cargo bench --bench closed_loop -- --warm-up-time 1 --measurement-time 3`.

use std::path::Path;

use biped::controller::Controller;
use biped::scenario::Scenario;
use biped::sim::{Prepared, RunOptions};
use biped::Model;
use criterion::{black_box, criterion_main, Criterion};

fn benches(c: &mut Criterion) {
    let model = Model::paper();
    let mut ctrl = Controller::paper_swapped(&model).expect("controller");
    let q = [-0.36, 1.13, -1.56, 0.71, -0.78, 0.87];
    let qd = [0.1, -0.2, 0.3, -0.1, 0.2, 0.05];
    let mut tau = [0.0; 6];
    // Alternate two positions of G: an evaluation at the inputs of the previous one is
    // returned from memory and would not measure the engines.
    let mut flip = false;
    c.bench_function("controller_evaluate_hlc_and_6_llc", |b| {
        b.iter(|| {
            flip = !flip;
            let y = if flip { -0.02 } else { -0.021 };
            ctrl.evaluate(black_box(y), black_box(&q), black_box(&qd), &mut tau)
                .expect("evaluates");
            black_box(tau)
        })
    });

    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::load(&root.join("biped/scenarios/paper-swapped.toml")).expect("loads");
    let opts = RunOptions::default();
    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    g.bench_function("paper_swapped_5s", |b| {
        b.iter(|| {
            let run = Prepared::new(&scenario, "swapped", &opts)
                .expect("prepares")
                .run(&opts)
                .expect("runs");
            black_box(run.summary.t_within_5deg)
        })
    });
    g.finish();
}

fn main_benches() {
    let mut c = Criterion::default().configure_from_args();
    benches(&mut c);
}

criterion_main!(main_benches);
