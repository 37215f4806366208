//! A dynamics evaluation, an RK4 step, an adaptive integration and the closed-loop controller
//! (HLC + six LLC evaluations, eqs. 8–10, inside RK4 steps) allocate nothing once the
//! workspaces exist, counted by an instrumented global allocator. The allocator counts every
//! thread, and libtest's own threads allocate now and then, so this test runs without the
//! libtest harness (`harness = false` in Cargo.toml): a plain `main` on a single thread.

use biped::controller::Controller;
use biped::{
    constrained_dynamics, kinematics, project_state, rk4_step, Data, DopriOptions, Integrator,
    Method, Model, Stabilisation, State, Workspace,
};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn main() {
    dynamics_and_integration_do_not_allocate();
    println!("test dynamics_and_integration_do_not_allocate ... ok");
    controller_evaluation_does_not_allocate();
    println!("test controller_evaluation_does_not_allocate ... ok");
}

fn dynamics_and_integration_do_not_allocate() {
    let model = Model::paper();
    let mut s0 = State {
        q: [-20.0f64, 65.0, -90.0, 40.0, -45.0, 50.0].map(f64::to_radians),
        qd: [0.0; 6],
    };
    project_state(&model, &mut s0).expect("projects");
    let mut data = Data::new(&model);
    let mut ws = Workspace::new(&model);
    let mut dopri = Integrator::new(&model, Method::DormandPrince(DopriOptions::default()));
    let target = model.desired_posture();
    let mut law = move |_t: f64, q: &[f64; 6], qd: &[f64; 6], tau: &mut [f64; 6]| {
        for i in 0..6 {
            tau[i] = (2.0 * (target[i] - q[i]) - 0.3 * qd[i]).clamp(-1.24, 1.24);
        }
    };

    let region = Region::new(GLOBAL);
    let mut acc = 0.0;
    for k in 0..100 {
        let tau = [0.01 * k as f64; 6];
        constrained_dynamics(
            &model,
            &mut data,
            &s0.q,
            &s0.qd,
            &tau,
            Stabilisation::Baumgarte,
        )
        .expect("regular");
        acc += data.qdd[0];
    }
    let mut s = s0;
    for k in 0..100 {
        rk4_step(&model, &mut ws, k as f64 * 5e-4, &mut s, 5e-4, &mut law).expect("regular");
    }
    let mut t = 0.0;
    let mut s2 = s0;
    dopri
        .advance(&model, &mut t, &mut s2, 0.05, &mut law)
        .expect("regular");
    let stats = region.change();
    assert!(acc.is_finite() && s.q[0].is_finite() && s2.q[0].is_finite());
    assert!(dopri.stats.steps > 0);
    assert_eq!(
        (stats.allocations, stats.reallocations),
        (0, 0),
        "allocations during evaluation: {stats:?}"
    );
}

fn controller_evaluation_does_not_allocate() {
    let model = Model::paper();
    let mut ctrl = Controller::paper_swapped(&model).expect("controller");
    let mut s = State {
        q: [-20.0f64, 65.0, -90.0, 40.0, -45.0, 50.0].map(f64::to_radians),
        qd: [0.0; 6],
    };
    project_state(&model, &mut s).expect("projects");
    let mut ws = Workspace::new(&model);
    // One evaluation before counting, so buffers sized lazily (if any) do not count.
    let mut tau = [0.0; 6];
    ctrl.evaluate(
        kinematics::g_position(&model, &s.q)[1],
        &s.q,
        &s.qd,
        &mut tau,
    )
    .expect("evaluates");

    let region = Region::new(GLOBAL);
    let mut failed = false;
    for k in 0..200 {
        let mut law = |_t: f64, q: &[f64; 6], qd: &[f64; 6], tau: &mut [f64; 6]| {
            let y = kinematics::g_position(&model, q)[1];
            failed |= ctrl.evaluate(y, q, qd, tau).is_err();
        };
        rk4_step(&model, &mut ws, k as f64 * 5e-4, &mut s, 5e-4, &mut law).expect("regular");
    }
    let stats = region.change();
    assert!(!failed, "controller evaluation failed");
    assert_eq!(
        (stats.allocations, stats.reallocations),
        (0, 0),
        "800 controller evaluations inside 200 RK4 steps allocated: {stats:?}"
    );
    // The loop did move the robot (the controller was really evaluated).
    assert!(s.qd.iter().any(|v| v.abs() > 1e-3), "{:?}", s.qd);
}
