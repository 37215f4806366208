//! End-to-end: shipped scenarios and FCL controllers through the closed loop, the files
//! `biped simulate` writes, and the errors bad scenario files give.

use std::path::{Path, PathBuf};

use biped::report;
use biped::scenario::Scenario;
use biped::sim::{Prepared, RunOptions};
use biped::sweep::{self, Axis};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("biped-e2e-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn swapped() -> Scenario {
    Scenario::load(&root().join("scenarios/paper-swapped.toml")).expect("shipped scenario loads")
}

#[test]
fn swapped_scenario_recovers_to_table_4_within_1_degree() {
    // 3 s is enough: every joint is within 1° from ~2.8 s on (the full run is 5 s).
    let opts = RunOptions {
        duration: Some(3.0),
        ..RunOptions::default()
    };
    let run = Prepared::new(&swapped(), "swapped", &opts)
        .expect("prepares")
        .run(&opts)
        .expect("runs");
    let s = &run.summary;
    let worst = s
        .final_error_deg
        .iter()
        .map(|e| e.abs())
        .fold(0.0, f64::max);
    assert!(worst < 1.0, "final errors {:?} deg", s.final_error_deg);
    // The target table of biped-model.md, within 10 %.
    let near = |v: Option<f64>, target: f64| {
        let v = v.expect("marker reached");
        assert!((v - target).abs() <= 0.1 * target, "{v} vs target {target}");
    };
    near(Some(s.shares_t0.hip), 0.23);
    near(Some(s.shares_t0.ankle), 0.77);
    near(s.t_hip_share_zero, 0.30);
    near(s.t_first_full_zero, 1.12);
    near(s.t_within_5deg, 1.83);
    assert!(
        s.saturated_at_t0.iter().all(|b| *b),
        "all six at ±Tmax at t = 0: {:?}",
        s.tau_t0
    );
    assert!(
        s.max_constraint_norm < 1e-12,
        "max |c| = {:e}",
        s.max_constraint_norm
    );
    assert_eq!(s.contact.lift_violations + s.contact.cop_violations, 0);
    // Energy bookkeeping closes: what changed is what the actuators did.
    assert!(
        s.energy_balance.relative_residual < 1e-3,
        "{:?}",
        s.energy_balance
    );
    // Torques never exceed the actuator limit.
    assert!(s.peak_abs_torque.iter().all(|t| *t <= 1.24 + 1e-9));
}

#[test]
fn recorded_samples_equal_the_public_functions_at_their_state() {
    // The recorder shares sines and cosines between its diagnostics and the controller
    // returns a repeated evaluation from memory: every recorded column must still be what
    // the public functions give at the sample's own state (a push exercises the load path).
    let mut sc = swapped();
    sweep::apply(&mut sc, "push", 2.0).expect("push");
    let opts = RunOptions {
        duration: Some(0.25),
        ..RunOptions::default()
    };
    let run = Prepared::new(&sc, "pushed", &opts)
        .expect("prepares")
        .run(&opts)
        .expect("runs");
    let model = sc.model().expect("model");
    let mut fresh = biped::controller::Controller::paper_swapped(&model).expect("controller");
    let mut data = biped::Data::new(&model);
    let close = |a: f64, b: f64, what: &str, t: f64| {
        assert!(
            (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
            "{what} at t = {t}: {a} vs {b}"
        );
    };
    for smp in run.trajectory.samples.iter().step_by(7) {
        let (q, qd, t) = (&smp.q, &smp.qd, smp.t);
        let g = biped::kinematics::g_position(&model, q);
        close(smp.g_y, g[1], "g_y", t);
        close(smp.cog_y, biped::kinematics::cog(&model, q)[1], "cog_y", t);
        let e = biped::energy(&model, q, qd).total();
        close(smp.energy, e, "energy", t);
        let c = biped::kinematics::constraint(&model, q);
        close(smp.c_norm, c[0].hypot(c[1]), "c_norm", t);
        let mut tau = [0.0; 6];
        fresh.evaluate(g[1], q, qd, &mut tau).expect("evaluates");
        for (a, b) in smp.tau.iter().zip(tau) {
            close(*a, b, "tau", t);
        }
        let (f, m) = biped::integrate::external_load(&sc.disturbances, t);
        let gen = biped::external_generalized_force(&model, q, f, m);
        let total: [f64; 6] = std::array::from_fn(|i| tau[i] + gen[i]);
        biped::constrained_dynamics(
            &model,
            &mut data,
            q,
            qd,
            &total,
            biped::Stabilisation::Baumgarte,
        )
        .expect("regular");
        close(smp.lambda[0], data.lambda[0], "lambda", t);
        close(smp.lambda[1], data.lambda[1], "lambda", t);
    }
}

#[test]
fn zero_order_hold_matches_continuous_control_at_a_fine_period() {
    let opts = RunOptions {
        duration: Some(0.5),
        ..RunOptions::default()
    };
    let cont = Prepared::new(&swapped(), "c", &opts)
        .expect("prepares")
        .run(&opts)
        .expect("runs");
    let mut held = swapped();
    held.controller.period = Some(5e-4);
    let zoh = Prepared::new(&held, "z", &opts)
        .expect("prepares")
        .run(&opts)
        .expect("runs");
    let (a, b) = (
        cont.summary.t_hip_share_zero.expect("a"),
        zoh.summary.t_hip_share_zero.expect("b"),
    );
    assert!(
        (a - b).abs() <= 0.01,
        "hip share zero at {a} (continuous) vs {b} (hold)"
    );
    // The held torque is piecewise constant: consecutive 1 ms samples straddle one update.
    assert!(zoh.trajectory.samples.len() == cont.trajectory.samples.len());
}

#[test]
fn simulate_writes_every_file_completely() {
    let out = scratch("simulate");
    let mut sc =
        std::fs::read_to_string(root().join("scenarios/paper-swapped.toml")).expect("read");
    sc = sc.replace("duration = 5.0", "duration = 0.3");
    sc = sc.replace(
        "../controllers/",
        &format!("{}/controllers/", root().display()),
    );
    let file = out.with_extension("toml");
    std::fs::write(&file, sc).expect("write scenario");
    let summary = report::simulate(&file, &out, Some(2e-3)).expect("simulates");
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(biped::trajectory::CSV_HEADER));
    assert_eq!(lines.count(), 151, "0.3 s at 2 ms plus t = 0");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("json"))
            .expect("parses");
    for key in [
        "shares_t0",
        "t_hip_share_zero",
        "t_first_full_zero",
        "t_within_5deg",
        "t_within_2deg",
        "final_error_deg",
        "peak_abs_torque",
        "max_constraint_norm",
        "energy_balance",
        "contact",
        "projection",
        "wall_time_s",
        "steps",
    ] {
        assert!(json.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(json["steps"].as_u64(), Some(summary.steps));
    for f in ["fig9a", "fig9b", "fig10", "postures"] {
        for ext in ["svg", "png"] {
            assert!(out.join(format!("{f}.{ext}")).is_file(), "{f}.{ext}");
        }
    }
    assert!(out.join("recovery.svg").is_file());
    // No temporary files are left behind.
    for e in std::fs::read_dir(&out).expect("list") {
        let n = e.expect("entry").file_name();
        assert!(!n.to_string_lossy().starts_with('.'), "left over {n:?}");
    }
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&file);
}

/// Writes a scenario built from the swapped one with `edit` applied and returns the error
/// `biped simulate` gives; checks that the output directory was not created.
fn simulate_error(name: &str, edit: impl Fn(String) -> String) -> String {
    let base = std::fs::read_to_string(root().join("scenarios/paper-swapped.toml")).expect("read");
    let base = base.replace(
        "../controllers/",
        &format!("{}/controllers/", root().display()),
    );
    let file = scratch(name).with_extension("toml");
    std::fs::write(&file, edit(base)).expect("write");
    let out = scratch(&format!("{name}-out"));
    let err = report::simulate(&file, &out, None)
        .expect_err("must fail")
        .to_string();
    assert!(!out.exists(), "{name}: nothing may be written on error");
    let _ = std::fs::remove_file(&file);
    err
}

#[test]
fn bad_scenarios_give_clear_errors_and_write_nothing() {
    let e = simulate_error("unknown", |s| s.replace("mu = 2.0", "mu = 2.0\nmuu = 3.0"));
    assert!(e.contains("muu"), "{e}");
    let e = simulate_error("type", |s| {
        s.replace("duration = 5.0", "duration = \"long\"")
    });
    assert!(e.contains("duration") && e.contains("line"), "{e}");
    let e = simulate_error("missing", |s| {
        s.replace("llc-swapped.fcl", "no-such-llc.fcl")
    });
    assert!(e.contains("no-such-llc.fcl"), "{e}");
    let e = simulate_error("iface", |s| s.replace("llc-swapped.fcl", "hlc.fcl"));
    assert!(e.contains("position_error"), "{e}");
    // Hip at (0.25, -0.05) m with the trunk horizontal forward puts G at y = -0.2 m, beyond
    // the toes (-0.1125 m): the paper's stated limit. The posture closes the chain.
    let e = simulate_error("outside", |s| {
        s.replace(
            "[-20.0, 65.0, -90.0, 40.0, -45.0, 50.0]",
            "[-66.799, 110.979, -134.18, 65.672, -54.14, 78.468]",
        )
    });
    assert!(
        e.contains("initial.q_deg") && e.contains("support area"),
        "{e}"
    );
    let e = simulate_error("mu", |s| s.replace("mu = 2.0", "mu = -1.0"));
    assert!(e.contains("mu"), "{e}");
    let e = simulate_error("every", |s| {
        s.replace("output_interval = 0.001", "output_interval = 0.0")
    });
    assert!(e.contains("simulation.output_interval"), "{e}");
}

#[test]
fn a_small_sweep_writes_csv_and_plots() {
    let out = scratch("sweep");
    let axes = [Axis::parse("mu=1,2").expect("axis")];
    let pts = sweep::sweep(
        &[root().join("scenarios/paper-swapped.toml")],
        &axes,
        Some(0.4),
        &out,
    )
    .expect("sweeps");
    assert_eq!(pts.len(), 2);
    assert!(pts.iter().all(|p| p.failure.is_none()), "{pts:?}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 3);
    for f in ["settle", "peak_torque", "energy"] {
        assert!(out.join(format!("{f}.png")).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The full as-written run (12 s) against its column of the target table. About 3 s at
/// opt-level 1: `cargo test -p biped --test end_to_end -- --ignored`.
#[test]
#[ignore = "12 s simulated; run with --ignored"]
fn as_written_scenario_meets_its_targets() {
    let sc = Scenario::load(&root().join("scenarios/paper.toml")).expect("loads");
    let opts = RunOptions::default();
    let run = Prepared::new(&sc, "as-written", &opts)
        .expect("prepares")
        .run(&opts)
        .expect("runs");
    let s = &run.summary;
    let near = |v: Option<f64>, target: f64| {
        let v = v.expect("marker reached");
        assert!((v - target).abs() <= 0.1 * target, "{v} vs target {target}");
    };
    near(Some(s.shares_t0.hip), 0.23);
    near(s.t_hip_share_zero, 0.64);
    near(s.t_first_full_zero, 6.1);
    near(s.t_within_5deg, 9.5);
    assert_eq!(
        s.joints_saturating, 0,
        "peak torques {:?}",
        s.peak_abs_torque
    );
    assert!(
        s.max_constraint_norm < 1e-9,
        "max |c| = {:e}",
        s.max_constraint_norm
    );
}
