//! The writer: [`fuzzy::EngineDef`] to canonical FCL.
//!
//! IEC spellings wherever the standard can say it (point lists, singletons, `IS NOT`,
//! `WITH`, `DEFAULT := NC`), dialect spellings otherwise (fuzzylite class names for other
//! shapes, `RANGE` in FUZZIFY, hedges, `LOCK`, `ENABLED`). Numbers are written with Rust's
//! shortest round-tripping form, so [`crate::parse`] of the output gives back the same
//! definition exactly.

use std::fmt::Write as _;

use fuzzy::{EngineDef, Expr, Hedge, Param, Rule, Shape, TermDef};

use crate::lower::{defuzzifier_name, snorm_name, tnorm_name};

fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.to_string()
    } else {
        // `{:?}` is the shortest text that reads back to the same f64 (`0.1`, `1e-7`, `1.0`)
        let s = format!("{v:?}");
        s.strip_suffix(".0").map_or(s.clone(), str::to_string)
    }
}

fn param(p: &Param) -> String {
    match p {
        Param::Value(v) => num(*v),
        Param::Input(n) => n.clone(),
    }
}

fn hedge(h: Hedge) -> &'static str {
    match h {
        Hedge::Not => "not",
        Hedge::Very => "very",
        Hedge::Somewhat => "somewhat",
        Hedge::Extremely => "extremely",
        Hedge::Seldom => "seldom",
        Hedge::Any => "any",
    }
}

fn args(ps: &[&Param]) -> String {
    ps.iter().map(|p| param(p)).collect::<Vec<_>>().join(" ")
}

fn term(t: &TermDef) -> String {
    let pts = |v: &[(Param, Param)]| {
        v.iter()
            .map(|(x, y)| format!("({}, {})", param(x), param(y)))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let h = if t.height == 1.0 {
        String::new()
    } else {
        format!(" {}", num(t.height))
    };
    let body = match &t.shape {
        Shape::Points(v) if t.height == 1.0 => pts(v),
        Shape::Points(v) => format!(
            "Discrete {}",
            v.iter()
                .map(|(x, y)| format!("{} {}", param(x), param(y)))
                .collect::<Vec<_>>()
                .join(" ")
        ),
        Shape::Singleton(p) if t.height == 1.0 => param(p),
        Shape::Singleton(p) => format!("Constant {}", param(p)),
        Shape::Singletons(v) => format!("SINGLETONS {}", pts(v)),
        Shape::Triangle(a, b, c) => format!("Triangle {}", args(&[a, b, c])),
        Shape::Trapezoid(a, b, c, d) => format!("Trapezoid {}", args(&[a, b, c, d])),
        Shape::Rectangle(a, b) => format!("Rectangle {}", args(&[a, b])),
        Shape::Ramp(a, b) => format!("Ramp {}", args(&[a, b])),
        Shape::Gaussian(a, b) => format!("Gaussian {}", args(&[a, b])),
        Shape::Gaussian2(a, b, c, d) => format!("GaussianProduct {}", args(&[a, b, c, d])),
        Shape::Bell(a, b, c) => format!("Bell {}", args(&[a, b, c])),
        Shape::Sigmoid(a, b) => format!("Sigmoid {}", args(&[a, b])),
        Shape::SigmoidDifference(a, b, c, d) => {
            format!("SigmoidDifference {}", args(&[a, b, c, d]))
        }
        Shape::SigmoidProduct(a, b, c, d) => format!("SigmoidProduct {}", args(&[a, b, c, d])),
        Shape::SShape(a, b) => format!("SShape {}", args(&[a, b])),
        Shape::ZShape(a, b) => format!("ZShape {}", args(&[a, b])),
        Shape::PiShape(a, b, c, d) => format!("PiShape {}", args(&[a, b, c, d])),
        Shape::Cosine(a, b) => format!("Cosine {}", args(&[a, b])),
        Shape::Spike(a, b) => format!("Spike {}", args(&[a, b])),
        Shape::Concave(a, b) => format!("Concave {}", args(&[a, b])),
        Shape::Binary(a, b) => format!("Binary {}", args(&[a, b])),
    };
    let h = match &t.shape {
        Shape::Points(_) | Shape::Singleton(_) => h,
        _ if t.height == 1.0 => String::new(),
        _ => h,
    };
    format!("TERM {} := {body}{h};", t.name)
}

fn expr(e: &Expr, out: &mut String) {
    match e {
        Expr::Is {
            var,
            hedges,
            term,
            negated,
        } => {
            let _ = write!(out, "{var} IS ");
            if *negated {
                out.push_str("NOT ");
            }
            for h in hedges {
                out.push_str(hedge(*h));
                out.push(' ');
            }
            out.push_str(term);
        }
        Expr::Var(v) => out.push_str(v),
        Expr::Not(x) => {
            out.push_str("NOT ");
            atom(x, out);
        }
        Expr::And(a, b) => {
            // the left spine of a chain reads back as written; other nesting gets parentheses
            match &**a {
                Expr::And(..) | Expr::Not(_) | Expr::Is { .. } | Expr::Var(_) => expr(a, out),
                _ => atom(a, out),
            }
            out.push_str(" AND ");
            match &**b {
                Expr::Not(_) | Expr::Is { .. } | Expr::Var(_) => expr(b, out),
                _ => atom(b, out),
            }
        }
        Expr::Or(a, b) => {
            match &**a {
                Expr::Or(..) | Expr::Not(_) | Expr::Is { .. } | Expr::Var(_) => expr(a, out),
                _ => atom(a, out),
            }
            out.push_str(" OR ");
            match &**b {
                Expr::Not(_) | Expr::Is { .. } | Expr::Var(_) => expr(b, out),
                _ => atom(b, out),
            }
        }
    }
}

fn atom(e: &Expr, out: &mut String) {
    match e {
        Expr::And(..) | Expr::Or(..) => {
            out.push('(');
            expr(e, out);
            out.push(')');
        }
        Expr::Is { .. } => {
            // `NOT x IS t` reads as NOT (x IS t); parentheses make it obvious
            out.push('(');
            expr(e, out);
            out.push(')');
        }
        _ => expr(e, out),
    }
}

fn range(r: Option<(f64, f64)>) -> Option<String> {
    r.map(|(a, b)| format!("    RANGE := ({} .. {});\n", num(a), num(b)))
}

/// Writes a single engine definition as one FUNCTION_BLOCK.
///
/// Names are written as they are: definitions read from FCL always have valid ones; a
/// definition built in code must use FCL identifiers (a letter or `_`, then letters, digits
/// and `_`; not a keyword such as `RANGE`) for the text to read back.
pub fn write(def: &EngineDef) -> String {
    let mut s = String::new();
    if def.name.is_empty() {
        // jFuzzyLogic allows an unnamed block; keep it unnamed so the text reads back equal
        s.push_str("FUNCTION_BLOCK\n\n");
    } else {
        let _ = writeln!(s, "FUNCTION_BLOCK {}\n", def.name);
    }
    if !def.inputs.is_empty() {
        s.push_str("VAR_INPUT\n");
        for v in &def.inputs {
            let _ = writeln!(s, "    {} : REAL;", v.name);
        }
        s.push_str("END_VAR\n\n");
    }
    if !def.outputs.is_empty() {
        s.push_str("VAR_OUTPUT\n");
        for v in &def.outputs {
            let _ = writeln!(s, "    {} : REAL;", v.name);
        }
        s.push_str("END_VAR\n\n");
    }
    for v in &def.inputs {
        let trivial = v.terms.is_empty() && v.range.is_none() && v.enabled && !v.lock_range;
        if trivial {
            continue;
        }
        let _ = writeln!(s, "FUZZIFY {}", v.name);
        if let Some(r) = range(v.range) {
            s.push_str(&r);
        }
        for t in &v.terms {
            let _ = writeln!(s, "    {}", term(t));
        }
        if v.lock_range {
            s.push_str("    LOCK : RANGE;\n");
        }
        if !v.enabled {
            s.push_str("    ENABLED : FALSE;\n");
        }
        s.push_str("END_FUZZIFY\n\n");
    }
    for v in &def.outputs {
        let _ = writeln!(s, "DEFUZZIFY {}", v.name);
        for t in &v.terms {
            let _ = writeln!(s, "    {}", term(t));
        }
        let _ = writeln!(s, "    METHOD : {};", defuzzifier_name(v.defuzzifier));
        if let Some(a) = v.accumulation {
            let _ = writeln!(s, "    ACCU : {};", snorm_name(a));
        }
        match (v.default, v.hold_previous) {
            (Some(d), false) => {
                let _ = writeln!(s, "    DEFAULT := {};", num(d));
            }
            (Some(d), true) => {
                let _ = writeln!(s, "    DEFAULT := {} | NC;", num(d));
            }
            (None, true) => s.push_str("    DEFAULT := NC;\n"),
            (None, false) => s.push_str("    DEFAULT := nan;\n"),
        }
        if let Some(r) = range(v.range) {
            s.push_str(&r);
        }
        if v.lock_range {
            s.push_str("    LOCK : RANGE;\n");
        }
        if !v.enabled {
            s.push_str("    ENABLED : FALSE;\n");
        }
        s.push_str("END_DEFUZZIFY\n\n");
    }
    for b in &def.rule_blocks {
        if b.name.is_empty() {
            s.push_str("RULEBLOCK\n");
        } else {
            let _ = writeln!(s, "RULEBLOCK {}", b.name);
        }
        let _ = writeln!(s, "    AND : {};", tnorm_name(b.and));
        let _ = writeln!(s, "    OR : {};", snorm_name(b.or));
        let _ = writeln!(s, "    ACT : {};", tnorm_name(b.activation));
        if let Some(a) = b.accumulation {
            let _ = writeln!(s, "    ACCU : {};", snorm_name(a));
        }
        if !b.enabled {
            s.push_str("    ENABLED : FALSE;\n");
        }
        for (i, r) in b.rules.iter().enumerate() {
            let label = r.label.clone().unwrap_or_else(|| (i + 1).to_string());
            let _ = writeln!(s, "    RULE {label} : {};", rule_text(r));
        }
        s.push_str("END_RULEBLOCK\n\n");
    }
    s.push_str("END_FUNCTION_BLOCK\n");
    s
}

/// A rule as FCL text, `IF ... THEN ... [WITH w]`, without label and `;`.
pub fn rule_text(r: &Rule) -> String {
    let mut s = String::new();
    let mut cond = String::new();
    expr(&r.antecedent, &mut cond);
    let _ = write!(s, "IF {cond} THEN ");
    for (k, c) in r.conclusions.iter().enumerate() {
        if k > 0 {
            s.push_str(", ");
        }
        let _ = write!(s, "{} IS ", c.var);
        for h in &c.hedges {
            s.push_str(hedge(*h));
            s.push(' ');
        }
        s.push_str(&c.term);
        if c.weight != Param::Value(1.0) {
            let _ = write!(s, " WITH {}", param(&c.weight));
        }
    }
    // a WITH at the end of the rule weighs the rule, so when the last subconclusion has its
    // own weight the rule's weight follows it even if it is 1
    let last_own = r
        .conclusions
        .last()
        .is_some_and(|c| c.weight != Param::Value(1.0));
    if r.weight != Param::Value(1.0) || last_own {
        let _ = write!(s, " WITH {}", param(&r.weight));
    }
    s
}

/// Writes several engines as one file of several FUNCTION_BLOCKs.
pub fn write_all<'a>(defs: impl IntoIterator<Item = &'a EngineDef>) -> String {
    defs.into_iter().map(write).collect::<Vec<_>>().join("\n")
}
