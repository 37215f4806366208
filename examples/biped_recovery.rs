//! Library use of the `biped` crate: load the paper's scenario, swap in your own joint
//! controller (an FCL file), run the recovery and read the summary.
//!
//! ```text
//! cargo run --example biped_recovery [-- path/to/your_llc.fcl]
//! ```

use std::path::{Path, PathBuf};

use biped::scenario::Scenario;
use biped::sim::{Prepared, RunOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The swapped-universe paper scenario; its controller paths are relative to it.
    let mut scenario = Scenario::load(&root.join("biped/scenarios/paper-swapped.toml"))?;
    // Your LLC: any FCL with inputs position_error, velocity_error and one torque output.
    let llc = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("examples/biped_user_llc.fcl"));
    scenario.controller.llc = Some(llc.canonicalize()?);
    // Overrides work on any file: a stronger actuator, a gentler strategy multiplier.
    scenario.controller.tmax = Some(1.5);
    scenario.controller.mu = Some(1.5);

    let opts = RunOptions {
        duration: Some(4.0),
        ..RunOptions::default()
    };
    let run = Prepared::new(&scenario, "user-llc", &opts)?.run(&opts)?;
    let s = &run.summary;
    print!("{}", s.table());
    match s.t_settled_5deg {
        Some(t) => {
            println!("your controller keeps every joint within 5° of Table 4 from t = {t:.3} s")
        }
        None => println!(
            "your controller does not settle within 5° in {:.1} s",
            s.duration
        ),
    }
    // The full trajectory is there too (one sample per millisecond).
    let last = run.trajectory.samples.last().ok_or("empty run")?;
    println!("final gains K = {:.3?}", last.k);
    Ok(())
}
