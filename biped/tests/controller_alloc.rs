//! The closed-loop controller (HLC + six LLC evaluations, eqs. 8–10) allocates nothing per
//! evaluation, inside RK4 steps too, counted by an instrumented global allocator. Runs
//! without the libtest harness (`harness = false`): libtest's threads allocate.

use biped::controller::Controller;
use biped::{kinematics, project_state, rk4_step, Model, State, Workspace};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn main() {
    controller_evaluation_does_not_allocate();
    println!("test controller_evaluation_does_not_allocate ... ok");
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
