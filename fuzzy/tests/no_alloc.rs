//! `Evaluator::evaluate` and `Evaluator::evaluate_many` must not allocate: counted with a
//! global allocator wrapper.
#![allow(clippy::unwrap_used)]

use fuzzy::samples::{grid3, llc, pd, tipper};
use fuzzy::*;

fn assert_no_alloc(def: EngineDef, rows: &[Vec<f64>]) {
    let name = def.name.clone();
    let engine = def.build().unwrap();
    let mut ev = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    // The same rows as batches of six (a controller's joints), and one batch of all.
    let flat: Vec<f64> = rows.concat();
    let mut many = vec![0.0; rows.len() * engine.num_outputs()];
    let per = 6 * engine.num_inputs();
    let info = allocation_counter::measure(|| {
        for _ in 0..20 {
            for r in rows {
                ev.evaluate(r, &mut out).unwrap();
            }
        }
        ev.process().unwrap();
        for (x, y) in flat
            .chunks(per)
            .zip(many.chunks_mut(6 * engine.num_outputs()))
        {
            ev.evaluate_many(x, y).unwrap();
        }
        ev.evaluate_many(&flat, &mut many).unwrap();
    });
    assert_eq!(
        info.count_total, 0,
        "{name} allocated {} times",
        info.count_total
    );
}

fn grid(n: usize, lo: f64, hi: f64, dims: usize) -> Vec<Vec<f64>> {
    let mut rows = vec![vec![]];
    for _ in 0..dims {
        rows = rows
            .into_iter()
            .flat_map(|r| {
                (0..n).map(move |i| {
                    let mut r = r.clone();
                    r.push(lo + (hi - lo) * i as f64 / (n - 1) as f64);
                    r
                })
            })
            .collect();
    }
    rows
}

#[test]
fn sample_engines_do_not_allocate() {
    assert_no_alloc(pd(), &grid(9, -1.2, 1.2, 2));
    assert_no_alloc(tipper(), &grid(5, 0.0, 10.0, 3));
    assert_no_alloc(grid3(), &grid(5, -1.0, 1.0, 3));
    // The batch path of `evaluate_many` (a controller's shape).
    assert!(llc().build().unwrap().evaluator().batches_rows());
    assert_no_alloc(llc(), &grid(13, -1.2, 1.2, 2));
}

#[test]
fn every_path_is_allocation_free() {
    // Sum accumulation with MIN (per-activation sources), all exact defuzzifiers.
    for d in [
        Defuzzifier::Centroid,
        Defuzzifier::Bisector,
        Defuzzifier::SmallestOfMaximum,
        Defuzzifier::MeanOfMaximum,
    ] {
        for s in [
            SNorm::Max,
            SNorm::BoundedSum,
            SNorm::NormalizedSum,
            SNorm::ProbabilisticSum,
        ] {
            let mut g = grid3();
            g.outputs[0].defuzzifier = d;
            g.outputs[0].accumulation = Some(s);
            g.outputs[0].resolution = 50;
            assert_no_alloc(g, &grid(4, -1.0, 1.0, 3));
        }
    }
    // Smooth terms (numerical), hedges, variable parameters, singletons.
    let engine = EngineDef::new("mixed")
        .input(
            InputVariable::new("x", -1.0, 1.0)
                .term("g", Shape::gaussian(0.0, 0.4))
                .term(
                    "p",
                    Shape::Points(vec![("b".into(), 0.0.into()), (1.0.into(), 1.0.into())]),
                ),
        )
        .input(InputVariable::new("b", -1.0, 1.0))
        .output(
            OutputVariable::new("smooth", -1.0, 1.0)
                .term("s", Shape::sigmoid(0.0, 5.0))
                .term("v", Shape::Triangle((-1.0).into(), "b".into(), 1.0.into())),
        )
        .output(
            OutputVariable::new("cogs", -1.0, 1.0)
                .term("a", Shape::singleton(-0.5))
                .term("c", Shape::singletons(&[(0.2, 1.0), (0.6, 0.5)]))
                .defuzzifier(Defuzzifier::WeightedAverage),
        )
        .rule_block(
            RuleBlock::new("r")
                .rule(
                    Rule::new(Expr::is_hedged("x", &[Hedge::Very], "g"), "smooth", "s")
                        .then("cogs", "a"),
                )
                .rule(
                    Rule::new(Expr::is("x", "p").or(Expr::Var("b".into())), "smooth", "v")
                        .then("cogs", "c"),
                ),
        );
    assert_no_alloc(engine, &grid(7, -1.0, 1.0, 2));
}

#[test]
fn singleton_outputs_are_allocation_free() {
    // The folded singleton path (every accumulation), one rule concluding two outputs.
    for s in [
        SNorm::Max,
        SNorm::BoundedSum,
        SNorm::NormalizedSum,
        SNorm::UnboundedSum,
        SNorm::ProbabilisticSum,
    ] {
        let out = |name: &str| {
            OutputVariable::new(name, 0.0, 3.0)
                .term("one", Shape::singleton(1.0))
                .term("mu", Shape::singleton(2.0))
                .defuzzifier(Defuzzifier::WeightedAverage)
                .accumulate(s)
                .default_value(1.0)
        };
        let engine = EngineDef::new("hlc-like")
            .input(
                InputVariable::new("x", 0.0, 1.0)
                    .term("lo", Shape::points(&[(0.0, 1.0), (0.6, 0.0)]))
                    .term("hi", Shape::points(&[(0.4, 0.0), (1.0, 1.0)])),
            )
            .output(out("k1"))
            .output(out("k2"))
            .rule_block(
                RuleBlock::new("r")
                    .rule(Rule::new(Expr::is("x", "lo"), "k1", "one").then("k2", "mu"))
                    .rule(Rule::new(Expr::is("x", "hi"), "k1", "mu").then("k2", "one")),
            );
        assert_no_alloc(engine, &grid(11, -0.2, 1.2, 1));
    }
}
