//! Linguistic hedges (`x IS very cold`).

use serde::{Deserialize, Serialize};

/// A hedge modifies a membership degree. Definitions follow fuzzylite 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Hedge {
    /// `1 − x`.
    Not,
    /// `x²`.
    Very,
    /// `√x`.
    Somewhat,
    /// `2x²` for `x ≤ 0.5`, else `1 − 2(1 − x)²`.
    Extremely,
    /// `√(x/2)` for `x ≤ 0.5`, else `1 − √((1 − x)/2)`.
    Seldom,
    /// Always 1.
    Any,
}

impl Hedge {
    /// All hedges.
    pub const ALL: [Hedge; 6] = [
        Hedge::Not,
        Hedge::Very,
        Hedge::Somewhat,
        Hedge::Extremely,
        Hedge::Seldom,
        Hedge::Any,
    ];

    /// Applies the hedge to a degree in `[0, 1]`.
    #[inline]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Hedge::Not => 1.0 - x,
            Hedge::Very => x * x,
            Hedge::Somewhat => x.sqrt(),
            Hedge::Extremely => {
                if x <= 0.5 {
                    2.0 * x * x
                } else {
                    let y = 1.0 - x;
                    1.0 - 2.0 * y * y
                }
            }
            Hedge::Seldom => {
                if x <= 0.5 {
                    (x / 2.0).sqrt()
                } else {
                    1.0 - ((1.0 - x) / 2.0).sqrt()
                }
            }
            Hedge::Any => 1.0,
        }
    }

    /// True if the hedge maps degree 0 to 0, so a zero term degree stays zero.
    pub(crate) fn keeps_zero(self) -> bool {
        !matches!(self, Hedge::Not | Hedge::Any)
    }

    /// Applies a list of hedges written left to right (`very somewhat x` applies
    /// `somewhat` first): the last hedge is the one closest to the term.
    #[inline]
    pub fn apply_all(hedges: &[Hedge], x: f64) -> f64 {
        hedges.iter().rev().fold(x, |acc, h| h.apply(acc))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn hedges_stay_in_unit_interval_and_are_monotone(a in 0.0..=1.0f64, b in 0.0..=1.0f64) {
            for h in Hedge::ALL {
                let (lo, hi) = (a.min(b), a.max(b));
                let (ylo, yhi) = (h.apply(lo), h.apply(hi));
                prop_assert!((0.0..=1.0).contains(&ylo));
                match h {
                    Hedge::Not => prop_assert!(ylo >= yhi),
                    _ => prop_assert!(ylo <= yhi + 1e-15, "{h:?} not monotone"),
                }
            }
        }
    }

    #[test]
    fn order_is_outermost_first() {
        // very(not(0.2)) = 0.64, not(very(0.2)) = 0.96
        assert!((Hedge::apply_all(&[Hedge::Very, Hedge::Not], 0.2) - 0.64).abs() < 1e-12);
        assert!((Hedge::apply_all(&[Hedge::Not, Hedge::Very], 0.2) - 0.96).abs() < 1e-12);
    }

    #[test]
    fn extremely_and_seldom_are_continuous_at_half() {
        for h in [Hedge::Extremely, Hedge::Seldom] {
            let l = h.apply(0.5);
            let r = h.apply(0.5 + 1e-12);
            assert!((l - r).abs() < 1e-9, "{h:?}");
            assert!((l - 0.5).abs() < 1e-12);
        }
    }
}
