//! What `biped simulate` and `biped reproduce` write: a run's files (trajectory, summary,
//! figures) and the side-by-side report of the two paper scenarios against the paper's
//! narrative and the target table of `biped-model.md`.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::plot;
use crate::sim::{self, Run, RunOptions};
use crate::summary::Summary;
use crate::trajectory::write_atomic;

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_owned(),
        source,
    }
}

/// Writes a run into `dir` (created if missing): `trajectory.csv`, `summary.json`,
/// `fig9a`, `fig9b`, `fig10`, `postures` (SVG + PNG) and `recovery.svg`. Every file is
/// written completely or not at all. Returns the paths.
///
/// # Errors
/// [`Error::Io`] or [`Error::Plot`].
pub fn write_run(dir: &Path, run: &Run) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut out = Vec::new();
    let csv = dir.join("trajectory.csv");
    write_atomic(&csv, run.trajectory.to_csv().as_bytes()).map_err(io_err(&csv))?;
    out.push(csv);
    let json = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&run.summary).map_err(|e| Error::Json {
        path: json.clone(),
        source: e,
    })?;
    write_atomic(&json, format!("{text}\n").as_bytes()).map_err(io_err(&json))?;
    out.push(json);
    out.extend(plot::run_figures(&run.trajectory, dir)?);
    Ok(out)
}

/// A progress bar on stderr when it is a terminal, nothing otherwise.
pub fn progress_bar(len: u64, what: &str) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg:>14} [{bar:40}] {percent:>3}% {elapsed}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    Some(pb)
}

/// `biped simulate`: runs `scenario` and writes the run into `out`; returns the summary.
/// Nothing is written if the scenario or the run fails.
///
/// # Errors
/// Scenario, controller, simulation and output errors.
pub fn simulate(scenario: &Path, out: &Path, every: Option<f64>) -> Result<Summary> {
    let pb = progress_bar(1000, "simulating");
    let tick = |f: f64| {
        if let Some(pb) = &pb {
            pb.set_position((f * 1000.0) as u64);
        }
    };
    let opts = RunOptions {
        every,
        duration: None,
        progress: Some(&tick),
    };
    let run = sim::run_file(scenario, &opts);
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    let run = run?;
    write_run(out, &run)?;
    Ok(run.summary)
}

/// The directory of the shipped scenarios (`biped/scenarios`).
pub fn shipped_scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// One row of the target table: how a marker is judged.
struct Row {
    marker: &'static str,
    paper: &'static str,
    /// (as written, swapped) targets as shown.
    target: [&'static str; 2],
    /// (as written, swapped) check: value shown and pass.
    check: fn(&Summary, usize) -> (String, bool),
}

fn within(v: Option<f64>, target: f64, rel: f64) -> (String, bool) {
    match v {
        Some(x) => (format!("{x:.3} s"), (x - target).abs() <= rel * target),
        None => ("never".into(), false),
    }
}

const T_HIP: [f64; 2] = [0.64, 0.30];
const T_ZERO: [f64; 2] = [6.1, 1.12];
const T_5DEG: [f64; 2] = [9.5, 1.83];

fn rows() -> Vec<Row> {
    vec![
        Row {
            marker: "shares at t = 0 (hip / ankle)",
            paper: "20 % / 80 %",
            target: ["≈ 23 % / 77 %", "≈ 23 % / 77 %"],
            check: |s, _| {
                let h = s.shares_t0.hip;
                (
                    format!("{:.1} % / {:.1} %", 100.0 * h, 100.0 * s.shares_t0.ankle),
                    (h - 0.23).abs() <= 0.1 * 0.23
                        && (s.shares_t0.ankle - 0.77).abs() <= 0.1 * 0.77,
                )
            },
        },
        Row {
            marker: "hip share reaches 0",
            paper: "≈ 0.25 s",
            target: ["≈ 0.64 s", "≈ 0.30 s"],
            check: |s, v| within(s.t_hip_share_zero, T_HIP[v], 0.1),
        },
        Row {
            marker: "100 % zero strategy",
            paper: "≈ 1.2 s",
            target: ["≈ 6.1 s", "≈ 1.12 s"],
            check: |s, v| within(s.t_first_full_zero, T_ZERO[v], 0.1),
        },
        Row {
            marker: "every joint within 5° of Table 4",
            paper: "–",
            target: ["≈ 9.5 s", "≈ 1.83 s"],
            check: |s, v| within(s.t_within_5deg, T_5DEG[v], 0.1),
        },
        Row {
            marker: "steady split zero / ankle (end of run)",
            paper: "oscillating",
            target: ["≈ 74 % / 26 % (late)", "≈ 74 % / 26 %"],
            check: |s, v| {
                let z = s.shares_final.zero;
                // The as-written run is still approaching at its end: its split is "late".
                let tol = if v == 0 { 0.06 } else { 0.02 };
                (
                    format!("{:.1} % / {:.1} %", 100.0 * z, 100.0 * s.shares_final.ankle),
                    (z - 0.74).abs() <= tol,
                )
            },
        },
        Row {
            marker: "torques at ±Tmax (≥ 99 %)",
            paper: "early",
            target: ["none saturate", "all six at t = 0"],
            check: |s, v| {
                let at0 = s.saturated_at_t0.iter().filter(|b| **b).count();
                if v == 0 {
                    (
                        format!("{} of 6 ever", s.joints_saturating),
                        s.joints_saturating == 0,
                    )
                } else {
                    (format!("{at0} of 6 at t = 0"), at0 == 6)
                }
            },
        },
        Row {
            marker: "max ‖c(q)‖ over the run",
            paper: "–",
            target: ["< 1e-9 m", "< 1e-12 m"],
            check: |s, v| {
                let lim = if v == 0 { 1e-9 } else { 1e-12 };
                (
                    format!("{:.1e} m", s.max_constraint_norm),
                    s.max_constraint_norm < lim,
                )
            },
        },
    ]
}

/// The report comparing the as-written (`runs[0]`) and swapped (`runs[1]`) runs; figures
/// are linked from the sub-directories `dirs`.
pub fn report_markdown(runs: [&Summary; 2], dirs: [&str; 2]) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Recovery from a loss of balance: the paper's scenario, reproduced\n"
    );
    let _ = writeln!(
        md,
        "Cocaud & Jnifene's 6-DOF biped in dual support, Table 3 start (projected onto the \
         constraint, correction {:.2}°) to Table 4, 1 kg, μ = 2, Tmax = 1.24 N·m, under the \
         two-level fuzzy controller loaded from `biped/controllers/*.fcl`. Two LLC variants \
         (`biped-model.md`): **as written** (position error ±π/2, velocity error ±π/4 rad/s) and \
         **swapped** (±π/4, ±π/2 rad/s), which reproduces the paper's timing.\n",
        runs[1].projection.correction_deg
    );
    let _ = writeln!(md, "## Markers against the targets\n");
    let _ = writeln!(
        md,
        "Targets are those of the independent model in `biped-model.md`; a time or share \
         passes within 10 % of its target.\n"
    );
    let _ = writeln!(
        md,
        "| marker (paper's narrative) | paper | target as written | ours as written | | target swapped | ours swapped | |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    let mut fails = Vec::new();
    for r in rows() {
        let (a, pa) = (r.check)(runs[0], 0);
        let (b, pb) = (r.check)(runs[1], 1);
        let mark = |p: bool| if p { "pass" } else { "**fail**" };
        if !pa {
            fails.push(format!("as written: {}", r.marker));
        }
        if !pb {
            fails.push(format!("swapped: {}", r.marker));
        }
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.marker,
            r.paper,
            r.target[0],
            a,
            mark(pa),
            r.target[1],
            b,
            mark(pb)
        );
    }
    let _ = writeln!(md);
    if fails.is_empty() {
        let _ = writeln!(md, "Every marker passes.\n");
    } else {
        let _ = writeln!(md, "Markers off target: {}.\n", fails.join("; "));
    }
    let _ = writeln!(md, "## More numbers\n");
    let _ = writeln!(md, "| | as written | swapped |\n|---|---|---|");
    let opt = |v: Option<f64>| v.map_or_else(|| "never".into(), |x| format!("{x:.3} s"));
    let pair = |f: &dyn Fn(&Summary) -> String| format!("{} | {}", f(runs[0]), f(runs[1]));
    let lines: Vec<(&str, String)> = vec![
        ("simulated time", pair(&|s| format!("{:.1} s", s.duration))),
        ("every joint within 2°", pair(&|s| opt(s.t_within_2deg))),
        ("every joint within 1°", pair(&|s| opt(s.t_within_1deg))),
        (
            "settled within 5° (stays)",
            pair(&|s| opt(s.t_settled_5deg)),
        ),
        (
            "final error (°)",
            pair(&|s| {
                s.final_error_deg
                    .iter()
                    .map(|e| format!("{e:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }),
        ),
        (
            "τ at t = 0 (N·m)",
            pair(&|s| {
                s.tau_t0
                    .iter()
                    .map(|e| format!("{e:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }),
        ),
        (
            "peak |τ| (N·m)",
            pair(&|s| {
                s.peak_abs_torque
                    .iter()
                    .map(|e| format!("{e:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }),
        ),
        (
            "energy: ΔE vs actuator work (J)",
            pair(&|s| {
                format!(
                    "{:.4} vs {:.4} (residual {:.1e})",
                    s.energy_balance.r#final - s.energy_balance.initial,
                    s.energy_balance.actuator_work + s.energy_balance.external_work,
                    s.energy_balance.residual
                )
            }),
        ),
        (
            "min free-foot normal force",
            pair(&|s| format!("{:.3} N", s.contact.min_free_normal_force)),
        ),
        (
            "support CoP range (m)",
            pair(&|s| format!("[{:.4}, {:.4}]", s.contact.cop_min, s.contact.cop_max)),
        ),
        (
            "contact violations (lift / CoP)",
            pair(&|s| {
                format!(
                    "{} / {}",
                    s.contact.lift_violations, s.contact.cop_violations
                )
            }),
        ),
        ("integrator steps", pair(&|s| s.steps.to_string())),
        ("wall time", pair(&|s| format!("{:.2} s", s.wall_time_s))),
    ];
    for (k, v) in lines {
        let _ = writeln!(md, "| {k} | {v} |");
    }
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "The approach is overdamped in both variants: the paper's oscillating zero/ankle split \
         after t = 1.2 s is not reproduced (neither did the independent model). The as-written \
         LLC is slow (zero-torque line ė = −e/2, a 2 s time constant), so its run is longer than \
         the paper's 5 s.\n"
    );
    let _ = writeln!(md, "## Figures\n");
    let figs = [
        ("Figure 9a: joint angles (desired dashed)", "fig9a.png"),
        ("Figure 9b: torques with ±Tmax", "fig9b.png"),
        ("Figure 10: strategy shares", "fig10.png"),
        ("Postures over time", "postures.png"),
    ];
    let _ = writeln!(md, "| as written | swapped |\n|---|---|");
    for (title, file) in figs {
        let _ = writeln!(
            md,
            "| ![{title}, as written]({}/{file}) | ![{title}, swapped]({}/{file}) |",
            dirs[0], dirs[1]
        );
    }
    let _ = writeln!(
        md,
        "\nAnimations: [as written]({}/recovery.svg), [swapped]({}/recovery.svg). Each run's \
         `trajectory.csv` and `summary.json` are beside its figures.",
        dirs[0], dirs[1]
    );
    md
}

/// `biped reproduce`: runs `paper.toml` and `paper-swapped.toml` from `scenarios` (in
/// parallel), writes each into `out/as-written` and `out/swapped`, and `out/report.md`.
/// Returns the two summaries.
///
/// # Errors
/// Scenario, simulation and output errors.
pub fn reproduce(scenarios: &Path, out: &Path) -> Result<[Summary; 2]> {
    let files = [
        scenarios.join("paper.toml"),
        scenarios.join("paper-swapped.toml"),
    ];
    let pb = progress_bar(2000, "reproducing");
    let progress = [
        std::sync::atomic::AtomicU64::new(0),
        std::sync::atomic::AtomicU64::new(0),
    ];
    let tick = |k: usize, f: f64| {
        progress[k].store((f * 1000.0) as u64, std::sync::atomic::Ordering::Relaxed);
        if let Some(pb) = &pb {
            let total: u64 = progress
                .iter()
                .map(|p| p.load(std::sync::atomic::Ordering::Relaxed))
                .sum();
            pb.set_position(total);
        }
    };
    let t0 = |f: f64| tick(0, f);
    let t1 = |f: f64| tick(1, f);
    let run = |path: &Path, p: &(dyn Fn(f64) + Sync)| {
        sim::run_file(
            path,
            &RunOptions {
                progress: Some(p),
                ..RunOptions::default()
            },
        )
    };
    let (a, b) = rayon::join(|| run(&files[0], &t0), || run(&files[1], &t1));
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    let (a, b) = (a?, b?);
    let dirs = ["as-written", "swapped"];
    write_run(&out.join(dirs[0]), &a)?;
    write_run(&out.join(dirs[1]), &b)?;
    let md = report_markdown([&a.summary, &b.summary], dirs);
    let p = out.join("report.md");
    write_atomic(&p, md.as_bytes()).map_err(io_err(&p))?;
    Ok([a.summary, b.summary])
}
