//! The syntax tree: what the text says, with a [`Span`] on every node, before any name
//! resolution. Keywords are not kept; identifiers are slices of the source (no allocation per
//! identifier: a large rule base has hundreds of thousands).

use crate::span::Span;

/// An identifier as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident<'a> {
    /// The spelling in the source.
    pub name: &'a str,
    /// Where it is.
    pub span: Span,
}

impl Ident<'_> {
    /// Whether `self` names `kw`, ignoring ASCII case.
    pub fn is(&self, kw: &str) -> bool {
        self.name.eq_ignore_ascii_case(kw)
    }
}

/// A number literal (with its sign) or a variable reference.
#[derive(Debug, Clone, PartialEq)]
pub enum Value<'a> {
    /// A number; `nan`/`inf` are allowed in the tolerant dialects.
    Number(f64, Span),
    /// A variable whose run-time value is used.
    Var(Ident<'a>),
}

impl Value<'_> {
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
pub struct File<'a> {
    /// The function blocks in order.
    pub blocks: Vec<FunctionBlock<'a>>,
}

/// `FUNCTION_BLOCK name ... END_FUNCTION_BLOCK`.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionBlock<'a> {
    /// Its name (optional in jFuzzyLogic).
    pub name: Option<Ident<'a>>,
    /// Its items in source order.
    pub items: Vec<FbItem<'a>>,
    /// From `FUNCTION_BLOCK` to `END_FUNCTION_BLOCK`.
    pub span: Span,
    /// The `FUNCTION_BLOCK` keyword.
    pub keyword: Span,
}

/// One item of a function block.
#[derive(Debug, Clone, PartialEq)]
pub enum FbItem<'a> {
    /// `VAR_INPUT`, `VAR_OUTPUT` or `VAR`.
    Vars(VarSection<'a>),
    /// `FUZZIFY`.
    Fuzzify(FuzzifyBlock<'a>),
    /// `DEFUZZIFY`.
    Defuzzify(DefuzzifyBlock<'a>),
    /// `RULEBLOCK`.
    RuleBlock(RuleBlockDecl<'a>),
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
pub struct VarSection<'a> {
    /// Which section.
    pub kind: VarKind,
    /// Its declarations.
    pub decls: Vec<VarDecl<'a>>,
    /// The whole section.
    pub span: Span,
}

/// `a, b : REAL [:= 0.5]; [RANGE := (lo .. hi);]`.
#[derive(Debug, Clone, PartialEq)]
pub struct VarDecl<'a> {
    /// The declared names.
    pub names: Vec<Ident<'a>>,
    /// The data type as written.
    pub ty: Ident<'a>,
    /// The initial value.
    pub init: Option<Value<'a>>,
    /// jFuzzyLogic: a RANGE right after the declaration.
    pub range: Option<RangeDecl<'a>>,
    /// The declaration.
    pub span: Span,
}

/// `RANGE := (lo .. hi);`.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeDecl<'a> {
    /// Lower bound.
    pub lo: Value<'a>,
    /// Upper bound.
    pub hi: Value<'a>,
    /// The item.
    pub span: Span,
}

/// `FUZZIFY v ... END_FUZZIFY`.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzifyBlock<'a> {
    /// The input variable.
    pub var: Ident<'a>,
    /// Items in source order.
    pub items: Vec<VarItem<'a>>,
    /// The whole block.
    pub span: Span,
}

/// `DEFUZZIFY v ... END_DEFUZZIFY`.
#[derive(Debug, Clone, PartialEq)]
pub struct DefuzzifyBlock<'a> {
    /// The output variable.
    pub var: Ident<'a>,
    /// Items in source order.
    pub items: Vec<VarItem<'a>>,
    /// The whole block.
    pub span: Span,
}

/// An item of a FUZZIFY or DEFUZZIFY block.
#[derive(Debug, Clone, PartialEq)]
pub enum VarItem<'a> {
    /// `TERM name := ...;`
    Term(TermDecl<'a>),
    /// `RANGE := (lo .. hi);`
    Range(RangeDecl<'a>),
    /// `METHOD : COG;`
    Method(Ident<'a>, Span),
    /// `DEFAULT := value [| NC];` or `DEFAULT := NC;`
    Default(DefaultDecl<'a>),
    /// `ACCU : MAX;` (the CD1 examples put it here)
    Accu(Ident<'a>, Span),
    /// `LOCK : PREVIOUS | RANGE;` (fuzzylite)
    Lock(Vec<Ident<'a>>, Span),
    /// `ENABLED : TRUE;` (fuzzylite)
    Enabled(bool, Span),
}

/// `DEFAULT := ...;`
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultDecl<'a> {
    /// The value, `None` for a bare `NC`.
    pub value: Option<Value<'a>>,
    /// Whether `NC` (keep the previous output) was given.
    pub nc: bool,
    /// The item.
    pub span: Span,
}

/// `TERM name := membership;`
#[derive(Debug, Clone, PartialEq)]
pub struct TermDecl<'a> {
    /// The term's name.
    pub name: Ident<'a>,
    /// Its membership function.
    pub mf: Membership<'a>,
    /// The item.
    pub span: Span,
}

/// A membership function as written.
#[derive(Debug, Clone, PartialEq)]
pub enum Membership<'a> {
    /// `TERM t := 5;` (or a variable).
    Singleton(Value<'a>),
    /// IEC point list `(x, y) (x, y) ...`.
    Points(Vec<Point<'a>>),
    /// A named shape with parameters: jFuzzyLogic `TRIAN a b c`, fuzzylite `Triangle a b c`,
    /// jFuzzyLogic `SINGLETONS (x, y) ...` (as points in `args`, x then y).
    Shape {
        /// The shape keyword as written.
        name: Ident<'a>,
        /// The parameters.
        args: Vec<Value<'a>>,
    },
    /// fuzzylite `Function expr` / jFuzzyLogic `FUNCTION expr`: the expression's source text.
    Function {
        /// The expression as written.
        text: &'a str,
        /// Where the expression is.
        span: Span,
    },
}

/// `(x, y)` in a point list.
#[derive(Debug, Clone, PartialEq)]
pub struct Point<'a> {
    /// Abscissa (may be a variable).
    pub x: Value<'a>,
    /// Degree (may be a variable).
    pub y: Value<'a>,
    /// The parenthesised point.
    pub span: Span,
}

/// `RULEBLOCK name ... END_RULEBLOCK`.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBlockDecl<'a> {
    /// Its name (optional in jFuzzyLogic and fuzzylite).
    pub name: Option<Ident<'a>>,
    /// Items in source order.
    pub items: Vec<RuleBlockItem<'a>>,
    /// The whole block.
    pub span: Span,
    /// The `RULEBLOCK` keyword.
    pub keyword: Span,
}

/// An item of a rule block.
#[derive(Debug, Clone, PartialEq)]
pub enum RuleBlockItem<'a> {
    /// `AND : MIN;`
    And(Ident<'a>, Span),
    /// `OR : MAX;`
    Or(Ident<'a>, Span),
    /// `ACT : MIN;`
    Act(Ident<'a>, Span),
    /// `ACCU : MAX;`
    Accu(Ident<'a>, Span),
    /// `ENABLED : TRUE;`
    Enabled(bool, Span),
    /// A rule.
    Rule(RuleDecl<'a>),
}

/// `RULE n : IF cond THEN conclusions [WITH w];`
#[derive(Debug, Clone, PartialEq)]
pub struct RuleDecl<'a> {
    /// The label after RULE (an integer or, in jFuzzyLogic, an identifier).
    pub label: Option<Ident<'a>>,
    /// The condition.
    pub condition: Cond<'a>,
    /// The subconclusions.
    pub conclusions: Vec<Subconclusion<'a>>,
    /// The rule weight (a trailing `WITH`).
    pub weight: Option<Value<'a>>,
    /// The rule.
    pub span: Span,
}

/// A condition node.
#[derive(Debug, Clone, PartialEq)]
pub struct Cond<'a> {
    /// What it is.
    pub kind: CondKind<'a>,
    /// Where it is.
    pub span: Span,
}

/// The kinds of condition node. AND and OR are n-ary so long chains stay shallow.
#[derive(Debug, Clone, PartialEq)]
pub enum CondKind<'a> {
    /// `a AND b AND ...`
    And(Vec<Cond<'a>>),
    /// `a OR b OR ...`
    Or(Vec<Cond<'a>>),
    /// `NOT c`
    Not(Box<Cond<'a>>),
    /// `v IS [hedges] t`; `NOT` between IS and the term is kept as the hedge `not`.
    Is {
        /// The variable.
        var: Ident<'a>,
        /// Hedges in order (outermost first), including `not`.
        hedges: Vec<Ident<'a>>,
        /// The term.
        term: Ident<'a>,
    },
    /// A bare variable used as a degree.
    Var(Ident<'a>),
}

/// `v IS [hedges] t [WITH w]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Subconclusion<'a> {
    /// The output variable.
    pub var: Ident<'a>,
    /// Hedges written before the term (fuzzylite).
    pub hedges: Vec<Ident<'a>>,
    /// The term (None: a bare variable receiving the degree).
    pub term: Option<Ident<'a>>,
    /// Its own weight.
    pub weight: Option<Value<'a>>,
    /// The subconclusion.
    pub span: Span,
}
