//! A small driver for instruction counts of the biped's hot paths (callgrind is repeatable
//! on a noisy machine where timings are not):
//!
//! ```text
//! cargo build --release -p biped --example count_loop
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/count_loop step 2000
//! ```
//!
//! Modes: `dyn N` (N constrained-dynamics evaluations), `ctrl N` (N evaluations of the
//! swapped HLC + 6 LLC controller), `pd N` (N RK4 steps under a saturated PD law: the
//! dynamics-only floor), `step N` (N closed-loop RK4 steps with the controller in every
//! stage and projection after each step, as `scenarios/paper-swapped.toml`) and `sim N`
//! (the whole `paper-swapped.toml` run shortened to N ms); `hlc N` and `llc N` evaluate one
//! shipped engine alone, and `llc6 N` runs N batches of six LLC rows (one per joint, as the
//! controller does) through `Evaluator::evaluate_many`. Run a mode twice with different counts and divide the difference
//! of the totals by the difference of the counts. The last line printed ends with
//! `loop_s S`, the wall time of the loop alone (setup excluded).

use std::hint::black_box;
use std::path::Path;

use biped::controller::Controller;
use biped::scenario::Scenario;
use biped::sim::{Prepared, RunOptions};
use biped::{
    constrained_dynamics, kinematics, project_state, rk4_step, Data, Model, Stabilisation, State,
    Workspace,
};

fn start(model: &Model) -> Result<State, biped::Error> {
    let mut s = State {
        q: [-20.0f64, 65.0, -90.0, 40.0, -45.0, 50.0].map(f64::to_radians),
        qd: [0.0; 6],
    };
    project_state(model, &mut s)?;
    Ok(s)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "step".into());
    let n: usize = args.next().map_or(Ok(1000), |s| s.parse())?;
    let model = Model::paper();
    let s0 = start(&model)?;
    let mut check = 0.0;
    // Wall time of the measured loop alone (model and engine setup excluded), for the
    // comparison harness's "where the time goes" rows.
    let started = std::time::Instant::now();
    match mode.as_str() {
        "dyn" => {
            let mut data = Data::new(&model);
            let tau = [0.1, -0.2, 0.3, -0.1, 0.2, 0.05];
            let qd = [0.1, -0.2, 0.3, -0.1, 0.2, 0.05];
            for _ in 0..n {
                constrained_dynamics(
                    &model,
                    &mut data,
                    black_box(&s0.q),
                    black_box(&qd),
                    black_box(&tau),
                    Stabilisation::Baumgarte,
                )?;
                check += black_box(data.qdd[0]);
            }
        }
        "ctrl" => {
            let mut ctrl = Controller::paper_swapped(&model)?;
            let qd = [0.1, -0.2, 0.3, -0.1, 0.2, 0.05];
            let mut tau = [0.0; 6];
            // Alternate two inputs: the controller returns a repeated evaluation from memory.
            for k in 0..n {
                let y = if k % 2 == 0 { -0.02 } else { -0.021 };
                ctrl.evaluate(black_box(y), black_box(&s0.q), black_box(&qd), &mut tau)?;
                check += black_box(tau[0]);
            }
        }
        "pd" | "step" => {
            let mut ctrl = Controller::paper_swapped(&model)?;
            let target = model.desired_posture();
            let tmax = model.params.tmax;
            let mut ws = Workspace::new(&model);
            let mut s = s0;
            let mut failed = false;
            for k in 0..n {
                let mut law = |_t: f64, q: &[f64; 6], qd: &[f64; 6], tau: &mut [f64; 6]| {
                    if mode == "pd" {
                        for i in 0..6 {
                            tau[i] = (2.0 * (target[i] - q[i]) - 0.3 * qd[i]).clamp(-tmax, tmax);
                        }
                    } else {
                        let y = kinematics::g_horizontal(&model, q);
                        failed |= ctrl.evaluate(y, q, qd, tau).is_err();
                    }
                };
                rk4_step(&model, &mut ws, k as f64 * 5e-4, &mut s, 5e-4, &mut law)?;
                project_state(&model, &mut s)?;
            }
            if failed {
                return Err("controller evaluation failed".into());
            }
            check = s.q[0];
        }
        "faer" => {
            // The faer in-place path alone on M(q): one Cholesky and one solve of 3 columns.
            use faer::dyn_stack::{MemBuffer, MemStack};
            use faer::linalg::cholesky::llt;
            use faer::{Mat, Par};
            let mut d = Data::new(&model);
            biped::compute_terms(&model, &mut d, &s0.q, &[0.0; 6]);
            let m = d.M_array();
            let req =
                llt::factor::cholesky_in_place_scratch::<f64>(6, Par::Seq, Default::default())
                    .or(llt::solve::solve_in_place_scratch::<f64>(6, 3, Par::Seq));
            let mut buf = MemBuffer::new(req);
            let mut l = Mat::<f64>::zeros(6, 6);
            let mut rhs = Mat::<f64>::zeros(6, 3);
            for _ in 0..n {
                for j in 0..6 {
                    for i in 0..6 {
                        l[(i, j)] = black_box(m[i][j]);
                    }
                    for c in 0..3 {
                        rhs[(j, c)] = black_box(1.0);
                    }
                }
                llt::factor::cholesky_in_place(
                    l.as_mut(),
                    Default::default(),
                    Par::Seq,
                    MemStack::new(&mut buf),
                    Default::default(),
                )
                .map_err(|_| "not SPD")?;
                llt::solve::solve_in_place(
                    l.as_ref(),
                    rhs.as_mut(),
                    Par::Seq,
                    MemStack::new(&mut buf),
                );
                check += black_box(rhs[(0, 0)]);
            }
        }
        "hlc" | "llc" => {
            // One engine alone: the HLC at a G position, or one joint's LLC.
            use biped::controller::{FclSource, BUILTIN_HLC, BUILTIN_LLC_SWAPPED};
            let text = if mode == "hlc" {
                BUILTIN_HLC
            } else {
                BUILTIN_LLC_SWAPPED
            };
            let engine = fuzzy::Engine::new(FclSource::builtin(&mode, text).parse()?)?;
            let mut ev = engine.evaluator();
            let mut out = vec![0.0; engine.num_outputs()];
            for k in 0..n {
                let x = (k % 97) as f64 / 97.0;
                if mode == "hlc" {
                    ev.evaluate(black_box(&[0.2 + 0.2 * x]), &mut out)?;
                } else {
                    ev.evaluate(black_box(&[0.4 * x - 0.2, 0.3 - 0.6 * x]), &mut out)?;
                }
                check += black_box(out[0]);
            }
        }
        "llc6" => {
            // Six joints' rows per batch, the same rows as `llc` (row j of batch k is
            // evaluation 6k + j there).
            use biped::controller::{FclSource, BUILTIN_LLC_SWAPPED};
            let engine =
                fuzzy::Engine::new(FclSource::builtin("llc", BUILTIN_LLC_SWAPPED).parse()?)?;
            let mut ev = engine.evaluator();
            let mut rows = [0.0; 12];
            let mut out = [0.0; 6];
            for k in 0..n {
                for (j, r) in rows.chunks_exact_mut(2).enumerate() {
                    let x = ((6 * k + j) % 97) as f64 / 97.0;
                    r.copy_from_slice(&[0.4 * x - 0.2, 0.3 - 0.6 * x]);
                }
                ev.evaluate_many(black_box(&rows), &mut out)?;
                check += black_box(out.iter().sum::<f64>());
            }
        }
        "sim" => {
            let root = Path::new(env!("CARGO_MANIFEST_DIR"));
            let scenario = Scenario::load(&root.join("scenarios/paper-swapped.toml"))?;
            let opts = RunOptions {
                duration: Some(n as f64 * 1e-3),
                ..RunOptions::default()
            };
            let run = Prepared::new(&scenario, "swapped", &opts)?.run(&opts)?;
            check = run.trajectory.samples.len() as f64;
        }
        other => {
            return Err(
                format!("unknown mode {other}: dyn, ctrl, pd, step, sim, hlc, llc or llc6").into(),
            )
        }
    }
    let loop_s = started.elapsed().as_secs_f64();
    println!("{mode}: {n}, checksum {check:.12}, loop_s {loop_s:.6}");
    Ok(())
}
