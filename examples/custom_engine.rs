//! Builds a fuzzy engine in code, evaluates it, and shows which rules fired.
//!
//! Run: `cargo run --example custom_engine`.

use fuzzy::{
    Defuzzifier, EngineDef, Error, Expr, Hedge, InputVariable, OutputVariable, Rule, RuleBlock,
    Shape, TNorm,
};

fn main() -> Result<(), Error> {
    // A fan controller: temperature and humidity -> fan speed in percent.
    let engine = EngineDef::new("fan")
        .input(
            InputVariable::new("temperature", 10.0, 40.0)
                .term("cool", Shape::ramp(22.0, 15.0))
                .term("warm", Shape::triangle(18.0, 25.0, 32.0))
                .term("hot", Shape::ramp(28.0, 35.0)),
        )
        .input(
            InputVariable::new("humidity", 0.0, 100.0)
                .term("dry", Shape::trapezoid(0.0, 0.0, 30.0, 50.0))
                .term("humid", Shape::trapezoid(40.0, 70.0, 100.0, 100.0)),
        )
        .output(
            OutputVariable::new("fan", 0.0, 100.0)
                .term("off", Shape::triangle(0.0, 0.0, 20.0))
                .term("low", Shape::triangle(10.0, 35.0, 60.0))
                .term("high", Shape::trapezoid(50.0, 80.0, 100.0, 100.0))
                .defuzzifier(Defuzzifier::Centroid)
                .default_value(0.0),
        )
        .rule_block(
            RuleBlock::new("comfort")
                .and_or(TNorm::Min)
                .activation(TNorm::Min)
                .rule(Rule::new(Expr::is("temperature", "cool"), "fan", "off"))
                .rule(Rule::new(
                    Expr::is("temperature", "warm").and(Expr::is("humidity", "dry")),
                    "fan",
                    "low",
                ))
                .rule(
                    Rule::new(
                        Expr::is("temperature", "warm").and(Expr::is("humidity", "humid")),
                        "fan",
                        "high",
                    )
                    .with_weight(0.8),
                )
                .rule(Rule::new(
                    Expr::is_hedged("temperature", &[Hedge::Somewhat], "hot"),
                    "fan",
                    "high",
                )),
        )
        .build()?;

    let mut ev = engine.evaluator();
    let mut fan = [0.0];
    println!("temperature  humidity   fan %");
    for (t, h) in [(14.0, 20.0), (21.0, 35.0), (26.0, 80.0), (33.0, 40.0)] {
        ev.evaluate(&[t, h], &mut fan)?;
        let fired: Vec<String> = ev
            .fired_rules()
            .map(|(_, r, d)| format!("rule {} ({d:.2})", r + 1))
            .collect();
        println!("{t:>11.1} {h:>9.1} {:>7.2}   {}", fan[0], fired.join(", "));
    }
    Ok(())
}
