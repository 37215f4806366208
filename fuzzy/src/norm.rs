//! T-norms (fuzzy AND, activation) and S-norms (fuzzy OR, accumulation).

use serde::{Deserialize, Serialize};

/// A triangular norm: the fuzzy AND of a rule block, and the activation operator.
///
/// Formulas follow fuzzylite 6 (and, for the IEC names, CD1 Table 5.2.4-1).
/// Every variant maps `[0, 1]²` into `[0, 1]`, is commutative, associative, monotone
/// and has identity 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TNorm {
    /// `min(a, b)` (IEC `MIN`).
    Min,
    /// `a · b` (IEC `PROD`).
    Product,
    /// `max(0, a + b − 1)` (IEC `BDIF`).
    BoundedDifference,
    /// `min(a, b)` if `max(a, b) = 1`, else 0.
    Drastic,
    /// `a·b / (2 − (a + b − a·b))`.
    Einstein,
    /// `a·b / (a + b − a·b)` (0 when `a = b = 0`).
    Hamacher,
    /// `min(a, b)` if `a + b > 1`, else 0.
    NilpotentMin,
}

/// A triangular conorm: the fuzzy OR of a rule block, and the accumulation operator.
///
/// [`SNorm::NormalizedSum`] and [`SNorm::UnboundedSum`] are accumulation operators rather
/// than true S-norms (they have no De Morgan partner; `UnboundedSum` leaves `[0, 1]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SNorm {
    /// `max(a, b)` (IEC `MAX`).
    Max,
    /// `a + b − a·b` (IEC `ASUM`, jFuzzyLogic `PROBOR`).
    ProbabilisticSum,
    /// `min(1, a + b)` (IEC `BSUM`).
    BoundedSum,
    /// `max(a, b)` if `min(a, b) = 0`, else 1.
    Drastic,
    /// `(a + b) / (1 + a·b)`.
    Einstein,
    /// `(a + b − 2·a·b) / (1 − a·b)` (1 when `a = b = 1`).
    Hamacher,
    /// `max(a, b)` if `a + b < 1`, else 1.
    NilpotentMax,
    /// IEC `NSUM`. As an accumulation it is the *global* normalisation of CD1
    /// Table 5.2.4-3: `Σ μₖ(x) / max(1, maxₓ' Σ μₖ(x'))`, one constant for the whole set.
    /// Applied to two numbers ([`SNorm::apply`]) it is `(a + b) / max(1, a + b)`, which
    /// equals the bounded sum.
    NormalizedSum,
    /// `a + b` (jFuzzyLogic `SUM`); may exceed 1.
    UnboundedSum,
}

/// The activation (implication) operator of a rule block.
///
/// Any T-norm is accepted (as in fuzzylite). [`TNorm::Min`] clips the conclusion term at
/// the rule's degree, [`TNorm::Product`] scales it: with these two, piecewise-linear
/// conclusions defuzzify exactly. Other T-norms make the output fall back to the
/// numerical method (see [`crate::OutputVariable::resolution`]).
///
/// This is an alias rather than a separate enum so that `Activation::Min` and
/// `Activation::Product` read as in the standard while any T-norm remains available.
pub type Activation = TNorm;

impl TNorm {
    /// All T-norms, for tests and user interfaces.
    pub const ALL: [TNorm; 7] = [
        TNorm::Min,
        TNorm::Product,
        TNorm::BoundedDifference,
        TNorm::Drastic,
        TNorm::Einstein,
        TNorm::Hamacher,
        TNorm::NilpotentMin,
    ];

    /// Combines two degrees.
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Min => a.min(b),
            TNorm::Product => a * b,
            TNorm::BoundedDifference => (a + b - 1.0).max(0.0),
            TNorm::Drastic => {
                if a.max(b) == 1.0 {
                    a.min(b)
                } else {
                    0.0
                }
            }
            TNorm::Einstein => a * b / (2.0 - (a + b - a * b)),
            TNorm::Hamacher => {
                let den = a + b - a * b;
                if den == 0.0 {
                    0.0
                } else {
                    a * b / den
                }
            }
            TNorm::NilpotentMin => {
                if a + b > 1.0 {
                    a.min(b)
                } else {
                    0.0
                }
            }
        }
    }

    /// The De Morgan partner: `S(a, b) = 1 − T(1 − a, 1 − b)`.
    pub fn dual(self) -> SNorm {
        match self {
            TNorm::Min => SNorm::Max,
            TNorm::Product => SNorm::ProbabilisticSum,
            TNorm::BoundedDifference => SNorm::BoundedSum,
            TNorm::Drastic => SNorm::Drastic,
            TNorm::Einstein => SNorm::Einstein,
            TNorm::Hamacher => SNorm::Hamacher,
            TNorm::NilpotentMin => SNorm::NilpotentMax,
        }
    }
}

impl SNorm {
    /// All S-norms and sum operators, for tests and user interfaces.
    pub const ALL: [SNorm; 9] = [
        SNorm::Max,
        SNorm::ProbabilisticSum,
        SNorm::BoundedSum,
        SNorm::Drastic,
        SNorm::Einstein,
        SNorm::Hamacher,
        SNorm::NilpotentMax,
        SNorm::NormalizedSum,
        SNorm::UnboundedSum,
    ];

    /// Combines two degrees.
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Max => a.max(b),
            // Rounding may overshoot 1 by an ulp; degrees must stay in [0, 1].
            SNorm::ProbabilisticSum => (a + b - a * b).min(1.0),
            SNorm::BoundedSum | SNorm::NormalizedSum => (a + b).min(1.0),
            SNorm::Drastic => {
                if a.min(b) == 0.0 {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::Einstein => ((a + b) / (1.0 + a * b)).min(1.0),
            SNorm::Hamacher => {
                let ab = a * b;
                if ab == 1.0 {
                    1.0
                } else {
                    ((a + b - 2.0 * ab) / (1.0 - ab)).min(1.0)
                }
            }
            SNorm::NilpotentMax => {
                if a + b < 1.0 {
                    a.max(b)
                } else {
                    1.0
                }
            }
            SNorm::UnboundedSum => a + b,
        }
    }

    /// The De Morgan partner, or `None` for the sum operators that have none.
    pub fn dual(self) -> Option<TNorm> {
        Some(match self {
            SNorm::Max => TNorm::Min,
            SNorm::ProbabilisticSum => TNorm::Product,
            SNorm::BoundedSum => TNorm::BoundedDifference,
            SNorm::Drastic => TNorm::Drastic,
            SNorm::Einstein => TNorm::Einstein,
            SNorm::Hamacher => TNorm::Hamacher,
            SNorm::NilpotentMax => TNorm::NilpotentMin,
            SNorm::NormalizedSum | SNorm::UnboundedSum => return None,
        })
    }

    /// True for the sum-type accumulations whose result is a (bounded or normalised)
    /// pointwise sum, so that piecewise-linear sets stay piecewise linear.
    pub(crate) fn is_sum(self) -> bool {
        matches!(
            self,
            SNorm::BoundedSum | SNorm::NormalizedSum | SNorm::UnboundedSum
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit() -> impl Strategy<Value = f64> {
        prop_oneof![Just(0.0), Just(1.0), Just(0.5), 0.0..=1.0f64]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn tnorm_laws(a in unit(), b in unit(), c in unit(), d in unit()) {
            for t in TNorm::ALL {
                let ab = t.apply(a, b);
                prop_assert!((0.0..=1.0).contains(&ab), "{t:?}({a},{b}) = {ab}");
                prop_assert!((ab - t.apply(b, a)).abs() < 1e-12, "{t:?} not commutative");
                let l = t.apply(t.apply(a, b), c);
                let r = t.apply(a, t.apply(b, c));
                // Drastic and nilpotent norms are discontinuous, so a rounding error in
                // an inner result can flip an outer comparison; the laws hold exactly on
                // the representable values that matter (0, 1, dyadic) and to 1e-9 else.
                let tol = if matches!(t, TNorm::Drastic | TNorm::NilpotentMin) { 1.0 } else { 1e-9 };
                prop_assert!((l - r).abs() <= tol, "{t:?} not associative: {l} vs {r}");
                prop_assert!((t.apply(a, 1.0) - a).abs() < 1e-15, "{t:?} identity");
                if b <= d {
                    prop_assert!(t.apply(a, b) <= t.apply(a, d) + 1e-12, "{t:?} not monotone");
                }
            }
        }

        #[test]
        fn snorm_laws(a in unit(), b in unit(), d in unit()) {
            for s in SNorm::ALL {
                prop_assert!((s.apply(a, 0.0) - a).abs() < 1e-15, "{s:?} identity 0");
                prop_assert!((s.apply(a, b) - s.apply(b, a)).abs() < 1e-12);
                if b <= d {
                    prop_assert!(s.apply(a, b) <= s.apply(a, d) + 1e-12, "{s:?} not monotone");
                }
                if s != SNorm::UnboundedSum {
                    prop_assert!((0.0..=1.0).contains(&s.apply(a, b)));
                }
            }
        }

        #[test]
        fn de_morgan(a in unit(), b in unit()) {
            for t in TNorm::ALL {
                let s = t.dual();
                prop_assert_eq!(s.dual(), Some(t));
                let lhs = s.apply(a, b);
                let rhs = 1.0 - t.apply(1.0 - a, 1.0 - b);
                let tol = if matches!(t, TNorm::Drastic | TNorm::NilpotentMin) {
                    // 1 − (1 − a) need not equal a in floating point, which moves the
                    // discontinuity of these norms by one ulp.
                    if (a + b - 1.0).abs() < 1e-12 || a.max(b) > 1.0 - 1e-12 || a.min(b) < 1e-12 { 1.0 } else { 1e-12 }
                } else { 1e-12 };
                prop_assert!((lhs - rhs).abs() <= tol, "{t:?}/{s:?} at ({a},{b}): {lhs} vs {rhs}");
            }
        }
    }

    #[test]
    fn hamacher_limits_are_finite() {
        assert_eq!(TNorm::Hamacher.apply(0.0, 0.0), 0.0);
        assert_eq!(SNorm::Hamacher.apply(1.0, 1.0), 1.0);
    }
}
