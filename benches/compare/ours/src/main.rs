//! Our side of the side-by-side comparison (driven by `benches/compare/run.sh`).
//!
//! ```text
//! compare-ours eval ENGINE.{fcl|json} INPUTS.csv MIN_SECONDS OUTPUTS.csv
//! compare-ours load FILE.fcl REPEATS
//! compare-ours --describe
//! ```
//!
//! `eval` builds the engine (from the harness's JSON definition through the `fuzzy` builder
//! API, or from FCL through `fcl-parser`), evaluates every input row once as a warm-up, then
//! times whole passes until `MIN_SECONDS` have elapsed, writes the outputs of the last pass
//! (after the clock stops) and prints one JSON line, the same protocol as `fl_timer.cpp`.
//! `load` times text-in-memory → ready engine for an FCL file.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use fuzzy::{
    Defuzzifier, Engine, EngineDef, Evaluator, Expr, InputVariable, OutputVariable, Rule,
    RuleBlock, SNorm, Shape, TNorm,
};
use serde::Deserialize;

/// Everything that can go wrong in this program.
#[derive(Debug, thiserror::Error)]
enum Error {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{path}:{line}: {msg}")]
    Csv {
        path: PathBuf,
        line: usize,
        msg: String,
    },
    #[error("{0}")]
    Definition(String),
    #[error("engine: {0}")]
    Engine(#[from] fuzzy::Error),
    #[error("FCL: {0}")]
    Fcl(String),
    #[error("{0}")]
    Usage(String),
}

type Result<T> = std::result::Result<T, Error>;

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}

/// The harness's JSON engine definition (written by `engines.py: to_json`).
#[derive(Debug, Deserialize)]
struct JsonEngine {
    name: String,
    inputs: Vec<JsonVar>,
    output: JsonVar,
    rules: Vec<JsonRule>,
}

#[derive(Debug, Deserialize)]
struct JsonVar {
    name: String,
    range: (f64, f64),
    terms: Vec<JsonTerm>,
}

#[derive(Debug, Deserialize)]
struct JsonTerm {
    name: String,
    kind: String,
    params: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct JsonRule {
    connective: String,
    #[serde(rename = "if")]
    antecedent: Vec<(String, String)>,
    then: (String, String),
}

/// The same native shapes fuzzylite's FLL file uses (Triangle, Trapezoid, Ramp).
fn shape(t: &JsonTerm) -> Result<Shape> {
    let p = &t.params;
    let bad = || {
        Error::Definition(format!(
            "term {}: kind {} with {} parameters",
            t.name,
            t.kind,
            p.len()
        ))
    };
    Ok(match (t.kind.as_str(), p.as_slice()) {
        ("tri", &[a, b, c]) => Shape::triangle(a, b, c),
        ("trap", &[a, b, c, d]) => Shape::trapezoid(a, b, c, d),
        // Left shoulder: 1 up to b, 0 from c on; fuzzylite's Ramp(start = c, end = b).
        ("L", &[b, c]) => Shape::ramp(c, b),
        ("R", &[a, b]) => Shape::ramp(a, b),
        _ => return Err(bad()),
    })
}

fn engine_from_json(path: &Path) -> Result<Engine> {
    engine_from_json_text(&read(path)?, path)
}

fn engine_from_json_text(text: &str, path: &Path) -> Result<Engine> {
    let j: JsonEngine = serde_json::from_str(text).map_err(|source| Error::Json {
        path: path.to_owned(),
        source,
    })?;
    let mut def = EngineDef::new(j.name.clone());
    for v in &j.inputs {
        let mut iv = InputVariable::new(v.name.clone(), v.range.0, v.range.1);
        for t in &v.terms {
            iv = iv.term(t.name.clone(), shape(t)?);
        }
        def = def.input(iv);
    }
    let o = &j.output;
    let mut ov = OutputVariable::new(o.name.clone(), o.range.0, o.range.1)
        .defuzzifier(Defuzzifier::Centroid)
        .accumulate(SNorm::Max)
        .default_value(0.0);
    for t in &o.terms {
        ov = ov.term(t.name.clone(), shape(t)?);
    }
    def = def.output(ov);
    let mut block = RuleBlock::new("rules")
        .and_or(TNorm::Min)
        .activation(TNorm::Min);
    for r in &j.rules {
        let mut lits = r
            .antecedent
            .iter()
            .map(|(v, t)| Expr::is(v.clone(), t.clone()));
        let first = lits
            .next()
            .ok_or_else(|| Error::Definition("rule without antecedent".into()))?;
        let expr = match r.connective.as_str() {
            "and" => lits.fold(first, Expr::and),
            "or" => lits.fold(first, Expr::or),
            c => return Err(Error::Definition(format!("unknown connective {c}"))),
        };
        block = block.rule(Rule::new(expr, r.then.0.clone(), r.then.1.clone()));
    }
    Ok(def.rule_block(block).build()?)
}

/// Text → ready engine: parse and lower (lints off: fuzzylite's importer does not lint
/// either), then validate and index (`Engine::new`), the same work fuzzylite's
/// `FclImporter::fromString` does before an engine can evaluate.
///
/// Never inlined: `driver.py` counts its instructions with callgrind by this name.
#[inline(never)]
fn engine_from_fcl_text(text: &str) -> Result<Engine> {
    fcl_parser::parse_engine(text).map_err(|e| Error::Fcl(e.to_string()))
}

fn load_engine(path: &Path) -> Result<Engine> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => engine_from_json(path),
        Some("fcl") => engine_from_fcl_text(&read(path)?),
        _ => Err(Error::Usage(format!(
            "{}: expected a .json or .fcl engine",
            path.display()
        ))),
    }
}

/// Input rows, row-major, with the column count checked against the engine.
fn read_csv(path: &Path, cols: usize) -> Result<Vec<f64>> {
    let text = read(path)?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.is_empty() {
            continue;
        }
        let before = out.len();
        for field in line.split(',') {
            let v: f64 = field.trim().parse().map_err(|_| Error::Csv {
                path: path.to_owned(),
                line: i + 1,
                msg: format!("not a number: {field:?}"),
            })?;
            out.push(v);
        }
        if out.len() - before != cols {
            return Err(Error::Csv {
                path: path.to_owned(),
                line: i + 1,
                msg: format!(
                    "{} fields, the engine has {cols} inputs",
                    out.len() - before
                ),
            });
        }
    }
    Ok(out)
}

fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("tmp");
    let io = |source| Error::Io {
        path: path.to_owned(),
        source,
    };
    std::fs::write(&tmp, text).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// One evaluation. Never inlined: `driver.py` counts its instructions with callgrind by
/// this name (fuzzylite's side is `fl::Engine::process()`).
#[inline(never)]
fn eval_one(
    ev: &mut Evaluator,
    row: &[f64],
    out: &mut [f64],
) -> std::result::Result<(), fuzzy::Error> {
    ev.evaluate(row, out)
}

fn eval_mode(engine_path: &Path, csv: &Path, min_seconds: f64, out_path: &Path) -> Result<()> {
    let engine = load_engine(engine_path)?;
    if engine.num_outputs() != 1 {
        return Err(Error::Definition("expected exactly one output".into()));
    }
    let ni = engine.num_inputs();
    let rows = read_csv(csv, ni)?;
    let n = rows.len() / ni.max(1);
    let mut ev = engine.evaluator();
    let mut results = vec![0.0; n];
    let mut out = [0.0];
    let mut passes = 0u64;
    let mut start = Instant::now();
    let mut elapsed;
    // Pass -1 is the warm-up; whole passes are timed so every row costs the same share.
    let mut pass = -1i64;
    loop {
        if pass == 0 {
            start = Instant::now();
        }
        for (r, row) in rows.chunks_exact(ni).enumerate() {
            eval_one(&mut ev, black_box(row), &mut out)?;
            results[r] = black_box(out[0]);
        }
        if pass >= 0 {
            passes += 1;
            elapsed = start.elapsed().as_secs_f64();
            if elapsed >= min_seconds {
                break;
            }
        }
        pass += 1;
    }
    let mut text = String::with_capacity(n * 24);
    for v in &results {
        text.push_str(&format!("{v:e}\n"));
    }
    write_atomic(out_path, &text)?;
    let evals = passes as f64 * n as f64;
    println!(
        "{{\"evals\": {evals}, \"seconds\": {elapsed}, \"evals_per_s\": {}}}",
        evals / elapsed
    );
    Ok(())
}

fn load_mode(path: &Path, repeats: usize) -> Result<()> {
    let text = read(path)?;
    let mut times = Vec::with_capacity(repeats);
    let mut rules = 0;
    for _ in 0..repeats {
        let t0 = Instant::now();
        let engine = engine_from_fcl_text(black_box(&text))?;
        times.push(t0.elapsed().as_secs_f64());
        rules = engine
            .def()
            .rule_blocks
            .iter()
            .map(|b| b.rules.len())
            .sum::<usize>();
        black_box(engine);
    }
    let t: Vec<String> = times.iter().map(|t| t.to_string()).collect();
    println!(
        "{{\"bytes\": {}, \"seconds\": [{}], \"rules\": {rules}, \"rules_loaded\": {rules}}}",
        text.len(),
        t.join(", ")
    );
    Ok(())
}

fn run(args: &[String]) -> Result<()> {
    let usage = || {
        Error::Usage(
            "usage: compare-ours eval ENGINE.{fcl|json} INPUTS.csv MIN_SECONDS OUT.csv\n       compare-ours load FILE.fcl REPEATS\n       compare-ours --describe".into(),
        )
    };
    let num = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| Error::Usage(format!("not a number: {s}")))
    };
    match args {
        [m] if m == "--describe" => {
            println!("fuzzy {v}, fcl-parser {v}", v = env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        [m, e, c, s, o] if m == "eval" => {
            eval_mode(Path::new(e), Path::new(c), num(s)?, Path::new(o))
        }
        [m, f, r] if m == "load" => load_mode(Path::new(f), num(r)? as usize),
        _ => Err(usage()),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("compare-ours: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Both shoulders, a trapezoid and an OR rule, in the two forms the harness writes
    // (engines.py: to_json and to_fcl). The JSON path maps shoulders to ramps by hand,
    // so the two must agree everywhere, including beyond the shoulders' ends.
    const JSON: &str = r#"{"name": "t", "inputs": [{"name": "x", "range": [0, 10], "terms": [
        {"name": "lo", "kind": "L", "params": [2, 5]},
        {"name": "mid", "kind": "trap", "params": [2, 4, 6, 8]},
        {"name": "hi", "kind": "R", "params": [5, 9]}]}],
      "output": {"name": "y", "range": [0, 30], "terms": [
        {"name": "a", "kind": "tri", "params": [0, 5, 12]},
        {"name": "b", "kind": "tri", "params": [18, 25, 32]}]},
      "rules": [{"connective": "or", "if": [["x", "lo"], ["x", "mid"]], "then": ["y", "a"]},
                {"connective": "and", "if": [["x", "hi"]], "then": ["y", "b"]}]}"#;
    const FCL: &str = "FUNCTION_BLOCK t
VAR_INPUT x : REAL; END_VAR
VAR_OUTPUT y : REAL; END_VAR
FUZZIFY x
  TERM lo := (2, 1) (5, 0);
  TERM mid := (2, 0) (4, 1) (6, 1) (8, 0);
  TERM hi := (5, 0) (9, 1);
END_FUZZIFY
DEFUZZIFY y
  TERM a := (0, 0) (5, 1) (12, 0);
  TERM b := (18, 0) (25, 1) (32, 0);
  ACCU : MAX; METHOD : COG; DEFAULT := 0; RANGE := (0 .. 30);
END_DEFUZZIFY
RULEBLOCK r
  AND : MIN; OR : MAX; ACT : MIN;
  RULE 1 : IF x IS lo OR x IS mid THEN y IS a;
  RULE 2 : IF x IS hi THEN y IS b;
END_RULEBLOCK
END_FUNCTION_BLOCK
";

    #[test]
    fn json_and_fcl_definitions_agree() -> Result<()> {
        let a = engine_from_json_text(JSON, Path::new("t.json"))?;
        let b = engine_from_fcl_text(FCL)?;
        let (mut ea, mut eb) = (a.evaluator(), b.evaluator());
        let (mut ya, mut yb) = ([0.0], [0.0]);
        for i in 0..=120 {
            let x = -1.0 + f64::from(i) * 0.1;
            eval_one(&mut ea, &[x], &mut ya)?;
            eval_one(&mut eb, &[x], &mut yb)?;
            assert!(
                (ya[0] - yb[0]).abs() <= 1e-12,
                "x = {x}: json {} vs fcl {}",
                ya[0],
                yb[0]
            );
        }
        // Only 'a' fires at x = 1 (lo = 1): the centroid of the a triangle is (0+5+12)/3.
        eval_one(&mut ea, &[1.0], &mut ya)?;
        assert!((ya[0] - 17.0 / 3.0).abs() < 1e-12, "{}", ya[0]);
        Ok(())
    }

    #[test]
    fn csv_with_wrong_column_count_is_an_error() {
        let dir = std::env::temp_dir().join(format!("compare-ours-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let p = dir.join("bad.csv");
        std::fs::write(&p, "a,b\n1,2\n3\n").expect("write");
        match read_csv(&p, 2) {
            Err(Error::Csv { line, .. }) => assert_eq!(line, 3),
            other => panic!("expected a CSV error, got {other:?}"),
        }
        assert!(matches!(read_csv(&p, 3), Err(Error::Csv { line: 2, .. })));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
