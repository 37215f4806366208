//! Rule blocks, rules, antecedent expressions and conclusions (definitions).

use serde::{Deserialize, Serialize};

use crate::hedge::Hedge;
use crate::norm::{Activation, SNorm, TNorm};
use crate::term::Param;

fn yes() -> bool {
    true
}

fn one() -> Param {
    Param::Value(1.0)
}

/// An antecedent (condition) expression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Expr {
    /// `var IS [NOT] hedges… term`: the degree of `term` of input `var`, modified by the
    /// hedges (written left to right, so the last is applied first), then complemented
    /// if `negated` (IEC `IS NOT`).
    Is {
        /// Input variable name.
        var: String,
        /// Hedges, outermost first.
        #[serde(default)]
        hedges: Vec<Hedge>,
        /// Term name.
        term: String,
        /// `IS NOT`.
        #[serde(default)]
        negated: bool,
    },
    /// A bare input variable used as a degree (IEC: an externally computed degree); its
    /// value is clamped to `[0, 1]`.
    Var(String),
    /// `NOT e` = `1 − e`.
    Not(Box<Expr>),
    /// `a AND b` with the block's T-norm.
    And(Box<Expr>, Box<Expr>),
    /// `a OR b` with the block's S-norm.
    Or(Box<Expr>, Box<Expr>),
}

impl Expr {
    /// `var IS term`.
    pub fn is(var: impl Into<String>, term: impl Into<String>) -> Expr {
        Expr::Is {
            var: var.into(),
            hedges: Vec::new(),
            term: term.into(),
            negated: false,
        }
    }

    /// `var IS NOT term`.
    pub fn is_not(var: impl Into<String>, term: impl Into<String>) -> Expr {
        Expr::Is {
            var: var.into(),
            hedges: Vec::new(),
            term: term.into(),
            negated: true,
        }
    }

    /// `var IS hedges… term`.
    pub fn is_hedged(var: impl Into<String>, hedges: &[Hedge], term: impl Into<String>) -> Expr {
        Expr::Is {
            var: var.into(),
            hedges: hedges.to_vec(),
            term: term.into(),
            negated: false,
        }
    }

    /// `self AND other`.
    pub fn and(self, other: Expr) -> Expr {
        Expr::And(Box::new(self), Box::new(other))
    }

    /// `self OR other`.
    pub fn or(self, other: Expr) -> Expr {
        Expr::Or(Box::new(self), Box::new(other))
    }

    /// `NOT self`.
    #[allow(clippy::should_implement_trait)]
    pub fn not(self) -> Expr {
        Expr::Not(Box::new(self))
    }
}

/// One subconclusion `var IS hedges… term [WITH weight]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Conclusion {
    /// Output variable name.
    pub var: String,
    /// Hedges applied to the term's membership function (fuzzylite); they make the
    /// output's set smooth, so it is defuzzified numerically.
    #[serde(default)]
    pub hedges: Vec<Hedge>,
    /// Term name.
    pub term: String,
    /// Multiplies the rule's degree for this subconclusion (CD1 5.2.4 text); a constant in
    /// `[0, 1]`, or an input whose value is clamped to `[0, 1]`.
    #[serde(default = "one")]
    pub weight: Param,
}

impl Conclusion {
    /// `var IS term` with weight 1.
    pub fn new(var: impl Into<String>, term: impl Into<String>) -> Conclusion {
        Conclusion {
            var: var.into(),
            hedges: Vec::new(),
            term: term.into(),
            weight: one(),
        }
    }

    /// Sets the weight.
    pub fn with_weight(mut self, w: impl Into<Param>) -> Conclusion {
        self.weight = w.into();
        self
    }
}

/// A rule `IF antecedent THEN conclusions [WITH weight]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    /// The rule's label (IEC `RULE 1 :`), if any; only for messages and introspection.
    #[serde(default)]
    pub label: Option<String>,
    /// The condition.
    pub antecedent: Expr,
    /// At least one subconclusion.
    pub conclusions: Vec<Conclusion>,
    /// Multiplies the antecedent's degree before activation (fuzzylite, jFuzzyLogic and
    /// CD1 Annex A agree); a constant in `[0, 1]` or an input clamped to `[0, 1]`.
    #[serde(default = "one")]
    pub weight: Param,
}

impl Rule {
    /// `IF antecedent THEN var IS term`.
    ///
    /// ```
    /// use fuzzy::{Expr, Rule};
    /// let r = Rule::new(Expr::is("e", "neg").and(Expr::is("de", "neg")), "u", "neg")
    ///     .then("v", "low")
    ///     .with_weight(0.5);
    /// assert_eq!(r.conclusions.len(), 2);
    /// ```
    pub fn new(antecedent: Expr, var: impl Into<String>, term: impl Into<String>) -> Rule {
        Rule {
            label: None,
            antecedent,
            conclusions: vec![Conclusion::new(var, term)],
            weight: one(),
        }
    }

    /// Adds a subconclusion.
    pub fn then(mut self, var: impl Into<String>, term: impl Into<String>) -> Rule {
        self.conclusions.push(Conclusion::new(var, term));
        self
    }

    /// Sets the rule weight.
    pub fn with_weight(mut self, w: impl Into<Param>) -> Rule {
        self.weight = w.into();
        self
    }

    /// Sets the label.
    pub fn labelled(mut self, label: impl Into<String>) -> Rule {
        self.label = Some(label.into());
        self
    }
}

/// A rule block (IEC `RULEBLOCK`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleBlock {
    /// The block's name; non-empty names must be unique.
    pub name: String,
    /// The AND operator.
    pub and: TNorm,
    /// The OR operator; must be the De Morgan partner of `and` ([`TNorm::dual`]).
    pub or: SNorm,
    /// The activation (implication) operator.
    pub activation: Activation,
    /// IEC ACCU given in the block; see [`crate::OutputVariable::accumulation`].
    #[serde(default)]
    pub accumulation: Option<SNorm>,
    /// The rules.
    #[serde(default)]
    pub rules: Vec<Rule>,
    /// A disabled block fires no rule.
    #[serde(default = "yes")]
    pub enabled: bool,
}

impl RuleBlock {
    /// A block with MIN/MAX, MIN activation and no ACCU of its own.
    pub fn new(name: impl Into<String>) -> RuleBlock {
        RuleBlock {
            name: name.into(),
            and: TNorm::Min,
            or: SNorm::Max,
            activation: TNorm::Min,
            accumulation: None,
            rules: Vec::new(),
            enabled: true,
        }
    }

    /// Sets AND and its De Morgan partner OR.
    pub fn and_or(mut self, and: TNorm) -> RuleBlock {
        self.and = and;
        self.or = and.dual();
        self
    }

    /// Sets the activation operator.
    pub fn activation(mut self, act: Activation) -> RuleBlock {
        self.activation = act;
        self
    }

    /// Sets the block's accumulation operator.
    pub fn accumulate(mut self, s: SNorm) -> RuleBlock {
        self.accumulation = Some(s);
        self
    }

    /// Adds a rule.
    pub fn rule(mut self, rule: Rule) -> RuleBlock {
        self.rules.push(rule);
        self
    }
}
