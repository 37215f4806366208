//! Linguistic input and output variables (definitions).

use serde::{Deserialize, Serialize};

use crate::norm::SNorm;
use crate::term::{Shape, TermDef};

/// Default number of samples for the numerical defuzzification of smooth outputs.
pub const DEFAULT_RESOLUTION: usize = 1000;

fn yes() -> bool {
    true
}

fn default_resolution() -> usize {
    DEFAULT_RESOLUTION
}

/// An input variable (IEC `VAR_INPUT` + `FUZZIFY`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputVariable {
    /// Unique among all variables of the engine (compared exactly).
    pub name: String,
    /// The universe `(min, max)`, `min < max`. Informational unless `lock_range` is set.
    #[serde(default)]
    pub range: Option<(f64, f64)>,
    /// The linguistic terms.
    #[serde(default)]
    pub terms: Vec<TermDef>,
    /// Clamp inputs to `range` before fuzzifying (fuzzylite `lock-range`). Off by default:
    /// IEC never clamps inputs, flat continuation of the terms handles far values.
    /// Requires a range.
    #[serde(default)]
    pub lock_range: bool,
    /// A disabled input gives degree 0 to all its terms and is not checked for finiteness
    /// (a non-finite value reads as 0 where it is used as a parameter or weight).
    #[serde(default = "yes")]
    pub enabled: bool,
}

impl InputVariable {
    /// An input with a range and no terms.
    ///
    /// ```
    /// use fuzzy::{InputVariable, Shape};
    /// let x = InputVariable::new("x", -1.0, 1.0)
    ///     .term("neg", Shape::triangle(-1.0, -1.0, 0.0))
    ///     .term("pos", Shape::triangle(0.0, 1.0, 1.0));
    /// assert_eq!(x.terms.len(), 2);
    /// ```
    pub fn new(name: impl Into<String>, min: f64, max: f64) -> InputVariable {
        InputVariable {
            name: name.into(),
            range: Some((min, max)),
            terms: Vec::new(),
            lock_range: false,
            enabled: true,
        }
    }

    /// An input without a range.
    pub fn unbounded(name: impl Into<String>) -> InputVariable {
        InputVariable {
            range: None,
            ..InputVariable::new(name, 0.0, 0.0)
        }
    }

    /// Adds a term of height 1.
    pub fn term(mut self, name: impl Into<String>, shape: Shape) -> InputVariable {
        self.terms.push(TermDef::new(name, shape));
        self
    }

    /// Adds a term.
    pub fn term_def(mut self, term: TermDef) -> InputVariable {
        self.terms.push(term);
        self
    }

    /// Sets `lock_range`.
    pub fn locked(mut self, lock: bool) -> InputVariable {
        self.lock_range = lock;
        self
    }
}

/// How an output's accumulated fuzzy set becomes a crisp number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Defuzzifier {
    /// Centre of gravity `∫u·μ(u)du / ∫μ(u)du` over the range (IEC `COG`).
    Centroid,
    /// The abscissa splitting the area in two equal halves (IEC `COA`); where a zero
    /// gap straddles the half, its left end.
    Bisector,
    /// Smallest abscissa of the supremum (IEC `LM`); on a plateau, its left end.
    SmallestOfMaximum,
    /// Largest abscissa of the supremum (IEC `RM`).
    LargestOfMaximum,
    /// Mean of maximum `(LM + RM) / 2` (jFuzzyLogic/fuzzylite `MM`).
    MeanOfMaximum,
    /// `Σ xᵢ·dᵢ / Σ dᵢ` over singleton terms (IEC `COGS`, fuzzylite `WeightedAverage`).
    WeightedAverage,
    /// `Σ xᵢ·dᵢ` over singleton terms (fuzzylite `WeightedSum`, FCL `COGSS`).
    WeightedSum,
}

impl Defuzzifier {
    /// True for the defuzzifiers that work on singleton terms.
    pub fn is_weighted(self) -> bool {
        matches!(
            self,
            Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum
        )
    }
}

/// An output variable (IEC `VAR_OUTPUT` + `DEFUZZIFY`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputVariable {
    /// Unique among all variables of the engine (compared exactly).
    pub name: String,
    /// The defuzzification interval `(min, max)`, `min < max`; membership functions are
    /// limited to it. `None`: the hull of the term abscissae (IEC/jFuzzyLogic), which
    /// needs every term to have a bounded support (not Gaussian, sigmoid, …).
    /// Ignored by the weighted defuzzifiers except for `lock_range`.
    #[serde(default)]
    pub range: Option<(f64, f64)>,
    /// The linguistic terms.
    #[serde(default)]
    pub terms: Vec<TermDef>,
    /// The defuzzification method (IEC `METHOD`).
    pub defuzzifier: Defuzzifier,
    /// The value when no rule is active (IEC `DEFAULT`); `None` gives NaN ("no value").
    #[serde(default)]
    pub default: Option<f64>,
    /// IEC `DEFAULT := NC` / fuzzylite `LOCK : PREVIOUS`: when no rule is active keep the
    /// evaluator's previous output; before any output was computed, fall back to `default`.
    #[serde(default)]
    pub hold_previous: bool,
    /// The accumulation S-norm given in DEFUZZIFY (fuzzylite's place for ACCU). `None`:
    /// the ACCU of the rule blocks concluding this output, or MAX if they give none.
    /// Where both are given they must agree.
    #[serde(default)]
    pub accumulation: Option<SNorm>,
    /// Clamp the crisp output to `range` (fuzzylite `LOCK : RANGE`). Requires a range.
    #[serde(default)]
    pub lock_range: bool,
    /// A disabled output is not computed; it reads NaN.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Number of samples of the numerical method used when the accumulated set is not
    /// piecewise linear (smooth terms, conclusion hedges, activation other than MIN/PROD,
    /// accumulation other than MAX/BSUM/NSUM/SUM): the composite midpoint rule over the
    /// range with this many cells. Piecewise-linear sets ignore it (exact closed form).
    #[serde(default = "default_resolution")]
    pub resolution: usize,
}

impl OutputVariable {
    /// An output with a range, no terms, [`Defuzzifier::Centroid`] and no default.
    ///
    /// ```
    /// use fuzzy::{OutputVariable, Shape, Defuzzifier};
    /// let y = OutputVariable::new("y", 0.0, 10.0)
    ///     .term("low", Shape::triangle(0.0, 0.0, 5.0))
    ///     .term("high", Shape::triangle(5.0, 10.0, 10.0))
    ///     .defuzzifier(Defuzzifier::Centroid)
    ///     .default_value(5.0);
    /// assert_eq!(y.default, Some(5.0));
    /// ```
    pub fn new(name: impl Into<String>, min: f64, max: f64) -> OutputVariable {
        OutputVariable {
            name: name.into(),
            range: Some((min, max)),
            terms: Vec::new(),
            defuzzifier: Defuzzifier::Centroid,
            default: None,
            hold_previous: false,
            accumulation: None,
            lock_range: false,
            enabled: true,
            resolution: DEFAULT_RESOLUTION,
        }
    }

    /// An output without a range (the hull of its terms is used).
    pub fn unbounded(name: impl Into<String>) -> OutputVariable {
        OutputVariable {
            range: None,
            ..OutputVariable::new(name, 0.0, 0.0)
        }
    }

    /// Adds a term of height 1.
    pub fn term(mut self, name: impl Into<String>, shape: Shape) -> OutputVariable {
        self.terms.push(TermDef::new(name, shape));
        self
    }

    /// Adds a term.
    pub fn term_def(mut self, term: TermDef) -> OutputVariable {
        self.terms.push(term);
        self
    }

    /// Sets the defuzzifier.
    pub fn defuzzifier(mut self, d: Defuzzifier) -> OutputVariable {
        self.defuzzifier = d;
        self
    }

    /// Sets the default value.
    pub fn default_value(mut self, v: f64) -> OutputVariable {
        self.default = Some(v);
        self
    }

    /// Sets `hold_previous` (IEC NC).
    pub fn hold(mut self, hold: bool) -> OutputVariable {
        self.hold_previous = hold;
        self
    }

    /// Sets the accumulation operator.
    pub fn accumulate(mut self, s: SNorm) -> OutputVariable {
        self.accumulation = Some(s);
        self
    }

    /// Sets `lock_range`.
    pub fn locked(mut self, lock: bool) -> OutputVariable {
        self.lock_range = lock;
        self
    }

    /// Sets the numerical resolution.
    pub fn with_resolution(mut self, n: usize) -> OutputVariable {
        self.resolution = n;
        self
    }
}
