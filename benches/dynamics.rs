//! Benchmarks of the biped dynamics: one constrained-dynamics evaluation (q̈ and λ), one RK4
//! step, and 5 s of simulated time under a saturated PD law at dt = 0.5 ms.
//!
//! Run: `cargo bench --bench dynamics -- --warm-up-time 1 --measurement-time 3`.
//! Simulated/wall ratio = 5 s / median of `simulate_5s_pd_rk4_0.5ms`.

use biped::{
    constrained_dynamics, project_state, rk4_step, Data, Integrator, Method, Model, Stabilisation,
    State, Workspace,
};
use criterion::{black_box, criterion_main, Criterion};

/// Table 3 projected onto the constraint, at rest.
fn start(model: &Model) -> State {
    let mut s = State {
        q: [-20.0f64, 65.0, -90.0, 40.0, -45.0, 50.0].map(f64::to_radians),
        qd: [0.0; 6],
    };
    project_state(model, &mut s).expect("Table 3 projects");
    s
}

/// Saturated joint PD toward Table 4 (a stand-in for the fuzzy controller's cost profile).
fn pd(model: &Model) -> impl FnMut(f64, &[f64; 6], &[f64; 6], &mut [f64; 6]) {
    let target = model.desired_posture();
    let tmax = model.params.tmax;
    move |_t, q, qd, tau| {
        for i in 0..6 {
            tau[i] = (2.0 * (target[i] - q[i]) - 0.3 * qd[i]).clamp(-tmax, tmax);
        }
    }
}

fn benches(c: &mut Criterion) {
    let model = Model::paper();
    let s0 = start(&model);

    let mut data = Data::new(&model);
    let tau = [0.1, -0.2, 0.3, -0.1, 0.2, 0.05];
    c.bench_function("constrained_dynamics", |b| {
        b.iter(|| {
            constrained_dynamics(
                &model,
                &mut data,
                black_box(&s0.q),
                black_box(&s0.qd),
                black_box(&tau),
                Stabilisation::Baumgarte,
            )
            .expect("regular");
            black_box(data.qdd[0])
        })
    });

    c.bench_function("compute_terms", |b| {
        b.iter(|| {
            biped::compute_terms(&model, &mut data, black_box(&s0.q), black_box(&s0.qd));
            black_box(data.N[0])
        })
    });
    let mut ws = Workspace::new(&model);
    let mut law = pd(&model);
    c.bench_function("rk4_step", |b| {
        b.iter(|| {
            let mut s = s0;
            rk4_step(&model, &mut ws, 0.0, &mut s, 5e-4, &mut law).expect("regular");
            black_box(s.q[0])
        })
    });

    let mut group = c.benchmark_group("simulate");
    group.sample_size(20);
    group.bench_function("simulate_5s_pd_rk4_0.5ms", |b| {
        b.iter(|| {
            let mut integ = Integrator::new(&model, Method::Rk4 { dt: 5e-4 });
            let mut law = pd(&model);
            let mut s = s0;
            let mut t = 0.0;
            integ
                .advance(&model, &mut t, &mut s, 5.0, &mut law)
                .expect("PD run stays regular");
            black_box(s.q[0])
        })
    });
    group.finish();
}

// criterion_group! expands to an undocumented pub fn.
#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(dynamics, super::benches);
}
use group::dynamics;
criterion_main!(dynamics);
