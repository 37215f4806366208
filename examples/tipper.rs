//! Load an FCL file and evaluate it as a library user would.
//!
//! `cargo run --example tipper [FILE]` (default: `examples/tipper.fcl`).

use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tipper.fcl").to_string());
    let text = std::fs::read_to_string(&path)?;
    let doc = match fcl_parser::load_str(&text, &fcl_parser::Options::default()) {
        Ok(doc) => doc,
        Err(e) => {
            // the same rendering as `fcl check`: file:line:col, the line and a caret
            eprint!(
                "{}",
                e.render(text.as_bytes(), &path, fcl_parser::Style::plain())
            );
            return Err("invalid FCL".into());
        }
    };
    let def = doc.block(None)?.clone();
    let engine = fuzzy::Engine::new(def)?;
    let service = engine.input_id("service").ok_or("no input `service`")?;
    let food = engine.input_id("food").ok_or("no input `food`")?;
    let mut ev = engine.evaluator();
    let mut x = vec![0.0; engine.num_inputs()];
    let mut tip = vec![0.0; engine.num_outputs()];
    println!("service  food   tip");
    for (s, f) in [(0.0, 0.0), (3.0, 8.0), (5.0, 5.0), (9.0, 9.0), (10.0, 2.0)] {
        x[service.0] = s;
        x[food.0] = f;
        ev.evaluate(&x, &mut tip)?;
        println!("{s:7.1} {f:5.1} {:6.2}", tip[0]);
    }
    Ok(())
}
