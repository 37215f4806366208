//! The fast path of the sample engines (support-filtered fuzzification, degrees folded
//! per output term, stack-only centroid sweep) against the general path (activation
//! list, general cell sweep) and against a sampled centroid of the implied set.
#![allow(clippy::unwrap_used)]

use fuzzy::samples::{grid3, pd, tipper};
use fuzzy::*;
use proptest::prelude::*;

/// The same engine with a second activation operator on the output (a block whose only
/// rule has weight 0, so it never fires): that disables the folded fast path.
fn general(def: EngineDef) -> Engine {
    let input = def.inputs[0].name.clone();
    let in_term = def.inputs[0].terms[0].name.clone();
    let output = def.outputs[0].name.clone();
    let out_term = def.outputs[0].terms[0].name.clone();
    def.rule_block(
        RuleBlock::new("probe")
            .activation(TNorm::Product)
            .rule(Rule::new(Expr::is(input, in_term), output, out_term).with_weight(0.0)),
    )
    .build()
    .unwrap()
}

/// Midpoint-rule centroid of the implied set with `n` cells.
fn sampled(ev: &Evaluator, lo: f64, hi: f64, n: usize) -> Option<f64> {
    let h = (hi - lo) / n as f64;
    let (mut a, mut m) = (0.0, 0.0);
    for i in 0..n {
        let x = lo + (i as f64 + 0.5) * h;
        let y = ev.membership(OutputId(0), x);
        a += y;
        m += x * y;
    }
    (a > 0.0).then(|| m / a)
}

fn agree(def: EngineDef, row: &[f64]) -> Result<(), TestCaseError> {
    let (lo, hi) = def.outputs[0].range.unwrap();
    let fast = def.clone().build().unwrap();
    let slow = general(def);
    let (mut ef, mut es) = (fast.evaluator(), slow.evaluator());
    let (mut yf, mut ys) = ([0.0], [0.0]);
    ef.evaluate(row, &mut yf).unwrap();
    es.evaluate(row, &mut ys).unwrap();
    prop_assert!(
        (yf[0] - ys[0]).abs() <= 1e-12 * (hi - lo),
        "fast {} vs general {}",
        yf[0],
        ys[0]
    );
    for i in 0..fast.num_inputs() {
        prop_assert_eq!(ef.input_degrees(InputId(i)), es.input_degrees(InputId(i)));
    }
    prop_assert_eq!(
        ef.output_term_degrees(OutputId(0)),
        es.output_term_degrees(OutputId(0))
    );
    // Both memberships describe the same set; its sampled centroid matches the exact one.
    for x in [lo, 0.3 * lo + 0.7 * hi, 0.5 * (lo + hi), hi] {
        let (a, b) = (ef.membership(OutputId(0), x), es.membership(OutputId(0), x));
        prop_assert!(
            (a - b).abs() <= 1e-15,
            "membership at {}: {} vs {}",
            x,
            a,
            b
        );
    }
    if let Some(c) = sampled(&ef, lo, hi, 200_000) {
        prop_assert!(
            (yf[0] - c).abs() <= 1e-8 * (hi - lo),
            "exact {} vs sampled {}",
            yf[0],
            c
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn pd_fast_path_agrees(row in prop::collection::vec(-1.2..1.2f64, 2)) {
        agree(pd(), &row)?;
    }

    #[test]
    fn tipper_fast_path_agrees(row in prop::collection::vec(-1.0..11.0f64, 3)) {
        agree(tipper(), &row)?;
    }

    #[test]
    fn grid3_fast_path_agrees(row in prop::collection::vec(-1.2..1.2f64, 3)) {
        agree(grid3(), &row)?;
    }
}
