//! The syntax tree: what the text says, with a [`Span`] on every node, before any name
//! resolution. Keywords are not kept; identifiers keep the spelling of the source.

use crate::span::Span;

/// An identifier as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The spelling in the source.
    pub name: String,
    /// Where it is.
    pub span: Span,
}

impl Ident {
    /// Whether `self` names `kw`, ignoring ASCII case.
    pub fn is(&self, kw: &str) -> bool {
        self.name.eq_ignore_ascii_case(kw)
    }
}

/// A number literal (with its sign) or a variable reference.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number; `nan`/`inf` are allowed in the tolerant dialects.
    Number(f64, Span),
    /// A variable whose run-time value is used.
    Var(Ident),
}

impl Value {
    /// Where it is.
    pub fn span(&self) -> Span {
        match self {
            Value::Number(_, s) => *s,
            Value::Var(i) => i.span,
        }
    }
}

/// A whole file: one or more function blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// The function blocks in order.
    pub blocks: Vec<FunctionBlock>,
}

/// `FUNCTION_BLOCK name ... END_FUNCTION_BLOCK`.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionBlock {
    /// Its name (optional in jFuzzyLogic).
    pub name: Option<Ident>,
    /// Its items in source order.
    pub items: Vec<FbItem>,
    /// From `FUNCTION_BLOCK` to `END_FUNCTION_BLOCK`.
    pub span: Span,
    /// The `FUNCTION_BLOCK` keyword.
    pub keyword: Span,
}

/// One item of a function block.
#[derive(Debug, Clone, PartialEq)]
pub enum FbItem {
    /// `VAR_INPUT`, `VAR_OUTPUT` or `VAR`.
    Vars(VarSection),
    /// `FUZZIFY`.
    Fuzzify(FuzzifyBlock),
    /// `DEFUZZIFY`.
    Defuzzify(DefuzzifyBlock),
    /// `RULEBLOCK`.
    RuleBlock(RuleBlockDecl),
    /// `OPTIONS` / `OPTION` (content skipped).
    Options(Span),
}

/// Which kind of `VAR` section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    /// `VAR_INPUT`
    Input,
    /// `VAR_OUTPUT`
    Output,
    /// `VAR` (locals)
    Local,
}

/// `VAR_INPUT ... END_VAR` and friends.
#[derive(Debug, Clone, PartialEq)]
pub struct VarSection {
    /// Which section.
    pub kind: VarKind,
    /// Its declarations.
    pub decls: Vec<VarDecl>,
    /// The whole section.
    pub span: Span,
}

/// `a, b : REAL [:= 0.5]; [RANGE := (lo .. hi);]`.
#[derive(Debug, Clone, PartialEq)]
pub struct VarDecl {
    /// The declared names.
    pub names: Vec<Ident>,
    /// The data type as written.
    pub ty: Ident,
    /// The initial value.
    pub init: Option<Value>,
    /// jFuzzyLogic: a RANGE right after the declaration.
    pub range: Option<RangeDecl>,
    /// The declaration.
    pub span: Span,
}

/// `RANGE := (lo .. hi);`.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeDecl {
    /// Lower bound.
    pub lo: Value,
    /// Upper bound.
    pub hi: Value,
    /// The item.
    pub span: Span,
}

/// `FUZZIFY v ... END_FUZZIFY`.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzifyBlock {
    /// The input variable.
    pub var: Ident,
    /// Items in source order.
    pub items: Vec<VarItem>,
    /// The whole block.
    pub span: Span,
}

/// `DEFUZZIFY v ... END_DEFUZZIFY`.
#[derive(Debug, Clone, PartialEq)]
pub struct DefuzzifyBlock {
    /// The output variable.
    pub var: Ident,
    /// Items in source order.
    pub items: Vec<VarItem>,
    /// The whole block.
    pub span: Span,
}

/// An item of a FUZZIFY or DEFUZZIFY block.
#[derive(Debug, Clone, PartialEq)]
pub enum VarItem {
    /// `TERM name := ...;`
    Term(TermDecl),
    /// `RANGE := (lo .. hi);`
    Range(RangeDecl),
    /// `METHOD : COG;`
    Method(Ident, Span),
    /// `DEFAULT := value [| NC];` or `DEFAULT := NC;`
    Default(DefaultDecl),
    /// `ACCU : MAX;` (the CD1 examples put it here)
    Accu(Ident, Span),
    /// `LOCK : PREVIOUS | RANGE;` (fuzzylite)
    Lock(Vec<Ident>, Span),
    /// `ENABLED : TRUE;` (fuzzylite)
    Enabled(bool, Span),
}

/// `DEFAULT := ...;`
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultDecl {
    /// The value, `None` for a bare `NC`.
    pub value: Option<Value>,
    /// Whether `NC` (keep the previous output) was given.
    pub nc: bool,
    /// The item.
    pub span: Span,
}

/// `TERM name := membership;`
#[derive(Debug, Clone, PartialEq)]
pub struct TermDecl {
    /// The term's name.
    pub name: Ident,
    /// Its membership function.
    pub mf: Membership,
    /// The item.
    pub span: Span,
}

/// A membership function as written.
#[derive(Debug, Clone, PartialEq)]
pub enum Membership {
    /// `TERM t := 5;` (or a variable).
    Singleton(Value),
    /// IEC point list `(x, y) (x, y) ...`.
    Points(Vec<Point>),
    /// A named shape with parameters: jFuzzyLogic `TRIAN a b c`, fuzzylite `Triangle a b c`,
    /// jFuzzyLogic `SINGLETONS (x, y) ...` (as points in `args`, x then y).
    Shape {
        /// The shape keyword as written.
        name: Ident,
        /// The parameters.
        args: Vec<Value>,
    },
    /// fuzzylite `Function expr` / jFuzzyLogic `FUNCTION expr`: the expression's source text.
    Function {
        /// The expression as written.
        text: String,
        /// Where the expression is.
        span: Span,
    },
}

/// `(x, y)` in a point list.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Abscissa (may be a variable).
    pub x: Value,
    /// Degree (may be a variable).
    pub y: Value,
    /// The parenthesised point.
    pub span: Span,
}

/// `RULEBLOCK name ... END_RULEBLOCK`.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBlockDecl {
    /// Its name (optional in jFuzzyLogic and fuzzylite).
    pub name: Option<Ident>,
    /// Items in source order.
    pub items: Vec<RuleBlockItem>,
    /// The whole block.
    pub span: Span,
    /// The `RULEBLOCK` keyword.
    pub keyword: Span,
}

/// An item of a rule block.
#[derive(Debug, Clone, PartialEq)]
pub enum RuleBlockItem {
    /// `AND : MIN;`
    And(Ident, Span),
    /// `OR : MAX;`
    Or(Ident, Span),
    /// `ACT : MIN;`
    Act(Ident, Span),
    /// `ACCU : MAX;`
    Accu(Ident, Span),
    /// `ENABLED : TRUE;`
    Enabled(bool, Span),
    /// A rule.
    Rule(RuleDecl),
}

/// `RULE n : IF cond THEN conclusions [WITH w];`
#[derive(Debug, Clone, PartialEq)]
pub struct RuleDecl {
    /// The label after RULE (an integer or, in jFuzzyLogic, an identifier).
    pub label: Option<Ident>,
    /// The condition.
    pub condition: Cond,
    /// The subconclusions.
    pub conclusions: Vec<Subconclusion>,
    /// The rule weight (a trailing `WITH`).
    pub weight: Option<Value>,
    /// The rule.
    pub span: Span,
}

/// A condition node.
#[derive(Debug, Clone, PartialEq)]
pub struct Cond {
    /// What it is.
    pub kind: CondKind,
    /// Where it is.
    pub span: Span,
}

/// The kinds of condition node. AND and OR are n-ary so long chains stay shallow.
#[derive(Debug, Clone, PartialEq)]
pub enum CondKind {
    /// `a AND b AND ...`
    And(Vec<Cond>),
    /// `a OR b OR ...`
    Or(Vec<Cond>),
    /// `NOT c`
    Not(Box<Cond>),
    /// `v IS [hedges] t`; `NOT` between IS and the term is kept as the hedge `not`.
    Is {
        /// The variable.
        var: Ident,
        /// Hedges in order (outermost first), including `not`.
        hedges: Vec<Ident>,
        /// The term.
        term: Ident,
    },
    /// A bare variable used as a degree.
    Var(Ident),
}

/// `v IS [hedges] t [WITH w]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Subconclusion {
    /// The output variable.
    pub var: Ident,
    /// Hedges written before the term (fuzzylite).
    pub hedges: Vec<Ident>,
    /// The term (None: a bare variable receiving the degree).
    pub term: Option<Ident>,
    /// Its own weight.
    pub weight: Option<Value>,
    /// The subconclusion.
    pub span: Span,
}
