//! The `simulate`, `reproduce` and `sweep` subcommands of the `biped` command (argument
//! structs and their entry points; `main.rs` only dispatches).

use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::report;
use crate::sweep::{self, Axis};

/// Parses a duration such as `1ms`, `0.5 ms`, `2s`, `250us` or a plain number of seconds.
///
/// # Errors
/// A message naming the text.
pub fn parse_duration(text: &str) -> std::result::Result<f64, String> {
    let t = text.trim();
    let (num, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix("us") {
        (n, 1e-6)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    match num.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v * scale),
        _ => Err(format!(
            "`{text}` is not a positive duration (e.g. 1ms, 0.5s)"
        )),
    }
}

/// Arguments of `biped simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML) with \[robot\], \[initial\], \[integrator\], \[controller\], \[simulation\].
    pub scenario: PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Output interval (one trajectory row each), e.g. 1ms; default the scenario's.
    #[arg(long, value_parser = parse_duration)]
    pub every: Option<f64>,
}

/// Arguments of `biped reproduce`.
#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    /// Output directory for report.md and the two runs.
    #[arg(long)]
    pub out: PathBuf,
    /// Directory holding paper.toml and paper-swapped.toml (default: the shipped ones).
    #[arg(long)]
    pub scenarios: Option<PathBuf>,
}

/// Arguments of `biped sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Scenario file(s); each gets its own series (or map).
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
    /// NAME=START:STOP:STEP or NAME=V1,V2,... (NAME: mu, tmax, mass, lean, push, dt); once
    /// for a line plot, twice for a map.
    #[arg(long = "param", required = true)]
    pub params: Vec<String>,
    /// Simulated time per run, e.g. 3s (default: each scenario's).
    #[arg(long, value_parser = parse_duration)]
    pub duration: Option<f64>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `biped simulate` and prints the summary table.
///
/// # Errors
/// Any error of the run; nothing is written then.
pub fn simulate(a: &SimulateArgs) -> Result<()> {
    let s = report::simulate(&a.scenario, &a.out, a.every)?;
    print!("{}", s.table());
    println!("  written to {}", a.out.display());
    Ok(())
}

/// Runs `biped reproduce` and prints both tables.
///
/// # Errors
/// Any error of either run.
pub fn reproduce(a: &ReproduceArgs) -> Result<()> {
    let dir = a
        .scenarios
        .clone()
        .unwrap_or_else(report::shipped_scenarios);
    let [w, s] = report::reproduce(&dir, &a.out)?;
    print!("{}\n{}", w.table(), s.table());
    println!("report: {}", a.out.join("report.md").display());
    Ok(())
}

/// Runs `biped sweep` and prints a one-line summary per scenario.
///
/// # Errors
/// Bad parameters, scenario errors, output errors.
pub fn sweep(a: &SweepArgs) -> Result<()> {
    let axes = a
        .params
        .iter()
        .map(|p| Axis::parse(p))
        .collect::<Result<Vec<_>>>()?;
    if axes.len() > 2 {
        return Err(Error::InvalidParameter {
            key: "--param".into(),
            reason: "at most two parameters (a line plot or a map)".into(),
        });
    }
    let points = sweep::sweep(&a.scenarios, &axes, a.duration, &a.out)?;
    let ok = points.iter().filter(|p| p.recovered()).count();
    println!(
        "{} runs, {} recovered; written to {}",
        points.len(),
        ok,
        a.out.join("sweep.csv").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_duration;

    #[test]
    fn durations_parse_with_units() {
        assert_eq!(parse_duration("1ms"), Ok(1e-3));
        assert_eq!(parse_duration("2s"), Ok(2.0));
        assert_eq!(parse_duration("0.5"), Ok(0.5));
        assert!((parse_duration("250us").expect("us") - 2.5e-4).abs() < 1e-18);
        assert!(parse_duration("-1ms").is_err());
        assert!(parse_duration("fast").is_err());
    }
}
