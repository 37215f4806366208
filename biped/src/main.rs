//! The `biped` command-line tool.
//!
//! Subcommands live in [`Command`]; each has an `Args` struct and a `run_*` function
//! returning `biped::Result<()>`, so new ones (`simulate`, `reproduce`, `sweep`) slot in
//! beside `dynamics`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use serde::{Deserialize, Serialize};

use biped::{
    constrained_dynamics, energy, kinematics, Data, Error, Model, Scenario, Stabilisation, NQ,
};

/// Dual-support biped model and simulation.
#[derive(Debug, Parser)]
#[command(name = "biped", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate the dynamics (M, N, P, c, C, Ċq̇, λ, q̈, energy, CoG) at given states and print JSON.
    Dynamics(DynamicsArgs),
    /// Run a scenario under the fuzzy controller; write trajectory.csv, summary.json and figures.
    Simulate(biped::cli::SimulateArgs),
    /// Run both paper scenarios and write report.md comparing them with the paper and the targets.
    Reproduce(biped::cli::ReproduceArgs),
    /// Run a parameter grid in parallel; write sweep.csv and plots.
    Sweep(biped::cli::SweepArgs),
}

/// Arguments of `biped dynamics`.
#[derive(Debug, clap::Args)]
struct DynamicsArgs {
    /// Scenario file (TOML); only its [robot] section is used.
    scenario: PathBuf,
    /// JSON array of states: [{"q": [6 rad], "qd": [6 rad/s], "tau": [6 N·m]}, …]
    /// (qd and tau default to zero).
    #[arg(long)]
    states: PathBuf,
}

/// One input state of `biped dynamics`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateIn {
    q: [f64; NQ],
    #[serde(default)]
    qd: [f64; NQ],
    #[serde(default)]
    tau: [f64; NQ],
}

/// One output object of `biped dynamics`.
#[allow(non_snake_case)]
#[derive(Debug, Serialize)]
struct DynamicsOut {
    M: [[f64; NQ]; NQ],
    N: [f64; NQ],
    P: [f64; NQ],
    c: [f64; 2],
    C: [[f64; NQ]; 2],
    Cdot_qd: [f64; 2],
    lambda: [f64; 2],
    qdd: [f64; NQ],
    qdd_baumgarte: [f64; NQ],
    energy: biped::Energy,
    cog: [f64; 2],
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> biped::Result<T> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| Error::Json {
        path: path.to_owned(),
        source,
    })
}

fn run_dynamics(args: &DynamicsArgs) -> Result<(), String> {
    let scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let model = Model::new(&scenario.robot).map_err(|e| e.to_string())?;
    let states: Vec<StateIn> = read_json(&args.states).map_err(|e| e.to_string())?;
    let mut data = Data::new(&model);
    let mut out = Vec::with_capacity(states.len());
    for (i, s) in states.iter().enumerate() {
        let at = |e: Error| format!("state {i}: {e}");
        constrained_dynamics(
            &model,
            &mut data,
            &s.q,
            &s.qd,
            &s.tau,
            Stabilisation::Baumgarte,
        )
        .map_err(at)?;
        let qdd_baumgarte = data.qdd;
        constrained_dynamics(&model, &mut data, &s.q, &s.qd, &s.tau, Stabilisation::None)
            .map_err(at)?;
        out.push(DynamicsOut {
            M: data.M_array(),
            N: data.N,
            P: data.P,
            c: data.c,
            C: data.C_array(),
            Cdot_qd: data.cdot_qd,
            lambda: data.lambda,
            qdd: data.qdd,
            qdd_baumgarte,
            energy: energy(&model, &s.q, &s.qd),
            cog: kinematics::cog(&model, &s.q),
        });
    }
    let text = serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?;
    let mut stdout = std::io::stdout().lock();
    match writeln!(stdout, "{text}") {
        // A closed pipe (`| head`) is the reader's choice, not a failure.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(format!("stdout: {e}")),
        _ => Ok(()),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Dynamics(a) => run_dynamics(a),
        Command::Simulate(a) => biped::cli::simulate(a).map_err(|e| e.to_string()),
        Command::Reproduce(a) => biped::cli::reproduce(a).map_err(|e| e.to_string()),
        Command::Sweep(a) => biped::cli::sweep(a).map_err(|e| e.to_string()),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}
