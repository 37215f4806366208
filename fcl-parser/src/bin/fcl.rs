//! `fcl`: check, evaluate, explain, format, plot and benchmark FCL files.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use fcl_parser::diagnostic::{render, Style};
use fcl_parser::{Dialect, Document, Options};
use fuzzy::{Engine, EngineDef, Evaluator};

#[derive(Parser)]
#[command(
    name = "fcl",
    version,
    about = "Check, evaluate, explain, format, plot and benchmark FCL (IEC 61131-7) files"
)]
struct Cli {
    /// Which FCL dialect to accept.
    #[arg(long, value_enum, default_value_t = DialectArg::Tolerant, global = true)]
    dialect: DialectArg,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Clone, Copy, ValueEnum)]
enum DialectArg {
    Strict,
    Tolerant,
    Jfuzzylogic,
    Fuzzylite,
}

#[derive(Subcommand)]
enum Cmd {
    /// Check files: exit 0 when all are valid (warnings may print), 1 otherwise.
    Check {
        /// FCL files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Skip the lints.
        #[arg(long)]
        no_lints: bool,
    },
    /// Evaluate: print each output as `NAME = VALUE`, or a CSV with --csv.
    Eval {
        /// FCL file.
        file: PathBuf,
        /// Function block to use (default: the first).
        #[arg(long)]
        block: Option<String>,
        /// Input values, `NAME=VALUE`.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Evaluate every row of this CSV (header: input names) on one engine instance.
        #[arg(long, value_name = "INPUTS.csv")]
        csv: Option<PathBuf>,
    },
    /// Show term degrees and the rules that fired for one set of inputs.
    Explain {
        /// FCL file.
        file: PathBuf,
        /// Function block to use (default: the first).
        #[arg(long)]
        block: Option<String>,
        /// Input values, `NAME=VALUE`.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Print the file in canonical formatting, keeping its comments (each next to the item
    /// it was written beside).
    Fmt {
        /// FCL file.
        file: PathBuf,
        /// Replace the file (written to a temporary file, then renamed).
        #[arg(long, conflicts_with = "check")]
        write: bool,
        /// Change nothing; exit with status 1 if the file is not canonically formatted.
        #[arg(long)]
        check: bool,
        /// Leave the comments out.
        #[arg(long)]
        drop_comments: bool,
    },
    /// Plot the control surface of an output over two inputs (one input: transfer curve).
    Surface {
        /// FCL file.
        file: PathBuf,
        /// Function block to use (default: the first).
        #[arg(long)]
        block: Option<String>,
        /// Input on the x axis.
        #[arg(long)]
        x: String,
        /// Input on the y axis (omit for a transfer curve).
        #[arg(long)]
        y: Option<String>,
        /// Output to plot (default: the first).
        #[arg(long)]
        output: Option<String>,
        /// Values of the other inputs (default: the middle of their range).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Samples per axis.
        #[arg(long, default_value_t = 51)]
        steps: usize,
        /// Image file (.svg or .png).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the samples as CSV on stdout instead of plotting.
        #[arg(long)]
        csv: bool,
    },
    /// Measure evaluations per second on random inputs within the input ranges.
    Bench {
        /// FCL file.
        file: PathBuf,
        /// Function block to use (default: the first).
        #[arg(long)]
        block: Option<String>,
        /// Number of evaluations.
        #[arg(long, default_value_t = 100_000)]
        iterations: u64,
    },
}

/// A failure already reported on stderr (diagnostics) or a message to print.
enum Fail {
    Reported,
    Msg(String),
}

impl<E: std::fmt::Display> From<E> for Fail {
    fn from(e: E) -> Self {
        Fail::Msg(e.to_string())
    }
}

type Res<T> = Result<T, Fail>;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let dialect = match cli.dialect {
        DialectArg::Strict => Dialect::Strict,
        DialectArg::Tolerant => Dialect::Tolerant,
        DialectArg::Jfuzzylogic => Dialect::JFuzzyLogic,
        DialectArg::Fuzzylite => Dialect::Fuzzylite,
    };
    let r = match cli.cmd {
        Cmd::Check { files, no_lints } => check(&files, dialect, !no_lints),
        Cmd::Eval {
            file,
            block,
            set,
            csv,
        } => eval(&file, dialect, block.as_deref(), &set, csv.as_deref()),
        Cmd::Explain { file, block, set } => explain(&file, dialect, block.as_deref(), &set),
        Cmd::Fmt {
            file,
            write,
            check,
            drop_comments,
        } => fmt(&file, dialect, write, check, drop_comments),
        Cmd::Surface {
            file,
            block,
            x,
            y,
            output,
            set,
            steps,
            out,
            csv,
        } => surface(
            &file,
            dialect,
            block.as_deref(),
            &x,
            y.as_deref(),
            output.as_deref(),
            &set,
            steps,
            out.as_deref(),
            csv,
        ),
        Cmd::Bench {
            file,
            block,
            iterations,
        } => bench(&file, dialect, block.as_deref(), iterations),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(Fail::Reported) => ExitCode::FAILURE,
        Err(Fail::Msg(m)) => {
            let _ = writeln!(std::io::stderr(), "fcl: error: {m}");
            ExitCode::FAILURE
        }
    }
}

fn err_style() -> Style {
    Style {
        color: std::io::stderr().is_terminal(),
    }
}

/// Loads a file, printing diagnostics; warnings are printed when `warnings` is set.
fn load(path: &Path, dialect: Dialect, lints: bool, warnings: bool) -> Res<Document> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let shown = path.display().to_string();
    let opts = Options {
        dialect,
        lints,
        ..Options::default()
    };
    match fcl_parser::load_bytes(&bytes, &opts) {
        Ok(doc) => {
            if warnings && !doc.warnings.is_empty() {
                eprint!("{}", render(&doc.warnings, &bytes, &shown, err_style()));
            }
            Ok(doc)
        }
        Err(e) => {
            eprint!("{}", e.render(&bytes, &shown, err_style()));
            Err(Fail::Reported)
        }
    }
}

fn engine_for(path: &Path, dialect: Dialect, block: Option<&str>) -> Res<Engine> {
    let doc = load(path, dialect, false, false)?;
    Ok(doc.engine(block)?.clone())
}

fn check(files: &[PathBuf], dialect: Dialect, lints: bool) -> Res<()> {
    let mut ok = true;
    for f in files {
        match load(f, dialect, lints, true) {
            Ok(_) => {}
            Err(Fail::Reported) => ok = false,
            Err(Fail::Msg(m)) => {
                eprintln!("fcl: error: {m}");
                ok = false;
            }
        }
    }
    if ok {
        Ok(())
    } else {
        Err(Fail::Reported)
    }
}

/// Parses `--set NAME=VALUE` against the engine's inputs (names in any case).
fn inputs_from_sets(engine: &Engine, sets: &[String], defaults: Option<&[f64]>) -> Res<Vec<f64>> {
    let n = engine.num_inputs();
    let mut vals: Vec<Option<f64>> = match defaults {
        Some(d) => d.iter().copied().map(Some).collect(),
        None => vec![None; n],
    };
    for s in sets {
        let (name, v) = s
            .split_once('=')
            .ok_or_else(|| format!("--set expects NAME=VALUE, got `{s}`"))?;
        let id = engine.input_id_ignore_case(name.trim()).ok_or_else(|| {
            format!(
                "no input named `{}` (inputs: {})",
                name.trim(),
                engine.input_names().collect::<Vec<_>>().join(", ")
            )
        })?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| format!("--set {name}: `{}` is not a number", v.trim()))?;
        vals[id.0] = Some(v);
    }
    let names: Vec<&str> = engine.input_names().collect();
    vals.iter()
        .enumerate()
        .map(|(i, v)| {
            v.ok_or_else(|| {
                Fail::Msg(format!(
                    "input `{}` is not set (use --set {}=VALUE)",
                    names[i], names[i]
                ))
            })
        })
        .collect()
}

fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else {
        format!("{v}")
    }
}

fn eval(
    path: &Path,
    dialect: Dialect,
    block: Option<&str>,
    sets: &[String],
    csv: Option<&Path>,
) -> Res<()> {
    let engine = engine_for(path, dialect, block)?;
    let mut ev = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    if let Some(csv) = csv {
        let text = std::fs::read_to_string(csv)
            .map_err(|e| format!("cannot read {}: {e}", csv.display()))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or("the CSV file is empty")?;
        let cols: Vec<&str> = header
            .split(',')
            .map(|c| c.trim().trim_matches('"'))
            .collect();
        let mut map = Vec::with_capacity(cols.len());
        for c in &cols {
            let id = engine.input_id_ignore_case(c).ok_or_else(|| {
                format!(
                    "CSV column `{c}` is not an input (inputs: {})",
                    engine.input_names().collect::<Vec<_>>().join(", ")
                )
            })?;
            map.push(id.0);
        }
        for (i, name) in engine.input_names().enumerate() {
            if !map.contains(&i) {
                return Err(Fail::Msg(format!(
                    "the CSV has no column for input `{name}`"
                )));
            }
        }
        let outs: Vec<&str> = engine.output_names().collect();
        writeln!(w, "{},{}", cols.join(","), outs.join(","))?;
        let mut x = vec![0.0; engine.num_inputs()];
        for (ln, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != cols.len() {
                return Err(Fail::Msg(format!(
                    "{}:{}: expected {} values, found {}",
                    csv.display(),
                    ln + 1,
                    cols.len(),
                    cells.len()
                )));
            }
            for (k, c) in cells.iter().enumerate() {
                x[map[k]] = c
                    .parse()
                    .map_err(|_| format!("{}:{}: `{c}` is not a number", csv.display(), ln + 1))?;
            }
            ev.evaluate(&x, &mut out)
                .map_err(|e| format!("{}:{}: {e}", csv.display(), ln + 1))?;
            let row: Vec<String> = map
                .iter()
                .map(|&i| fmt_num(x[i]))
                .chain(out.iter().map(|&v| fmt_num(v)))
                .collect();
            writeln!(w, "{}", row.join(","))?;
        }
        w.flush()?;
        return Ok(());
    }
    let x = inputs_from_sets(&engine, sets, None)?;
    ev.evaluate(&x, &mut out)?;
    for (name, v) in engine.output_names().zip(&out) {
        writeln!(w, "{name} = {}", fmt_num(*v))?;
    }
    w.flush()?;
    Ok(())
}

fn explain(path: &Path, dialect: Dialect, block: Option<&str>, sets: &[String]) -> Res<()> {
    let engine = engine_for(path, dialect, block)?;
    let def = engine.def().clone();
    let mut ev = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    let x = inputs_from_sets(&engine, sets, None)?;
    ev.evaluate(&x, &mut out)?;
    let mut w = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(w, "inputs:")?;
    for (i, v) in def.inputs.iter().enumerate() {
        let degs = ev.input_degrees(fuzzy::InputId(i));
        let terms: Vec<String> = v
            .terms
            .iter()
            .zip(degs)
            .map(|(t, d)| format!("{} = {}", t.name, fmt_num(*d)))
            .collect();
        writeln!(w, "  {} = {}: {}", v.name, fmt_num(x[i]), terms.join(", "))?;
    }
    writeln!(w, "rules fired:")?;
    let mut any = false;
    for (b, r, d) in ev.fired_rules() {
        any = true;
        let blk = &def.rule_blocks[b];
        let rule = &blk.rules[r];
        let label = rule.label.clone().unwrap_or_else(|| (r + 1).to_string());
        let bname = if blk.name.is_empty() {
            format!("#{}", b + 1)
        } else {
            blk.name.clone()
        };
        writeln!(
            w,
            "  {bname} RULE {label}: {}  {}",
            fmt_num(d),
            fcl_parser::write::rule_text(rule)
        )?;
    }
    if !any {
        writeln!(w, "  (none: outputs take their DEFAULT)")?;
    }
    writeln!(w, "outputs:")?;
    for (o, v) in def.outputs.iter().enumerate() {
        let degs = ev.output_term_degrees(fuzzy::OutputId(o));
        let terms: Vec<String> = v
            .terms
            .iter()
            .zip(degs)
            .map(|(t, d)| format!("{} = {}", t.name, fmt_num(*d)))
            .collect();
        writeln!(
            w,
            "  {} = {} ({})",
            v.name,
            fmt_num(out[o]),
            terms.join(", ")
        )?;
    }
    w.flush()?;
    Ok(())
}

/// Writes `data` to `path` completely or not at all (temporary file, then rename).
fn write_atomic(path: &Path, data: &[u8]) -> Res<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or("not a file path")?.to_string_lossy();
    let tmp = dir.join(format!(".{name}.fcl-tmp-{}", std::process::id()));
    let r = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(data)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = r {
        let _ = std::fs::remove_file(&tmp);
        return Err(Fail::Msg(format!("cannot write {}: {e}", path.display())));
    }
    Ok(())
}

fn fmt(path: &Path, dialect: Dialect, write: bool, check: bool, drop_comments: bool) -> Res<()> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let shown = path.display().to_string();
    let opts = Options {
        dialect,
        lints: false,
        ..Options::default()
    };
    let result = match std::str::from_utf8(&bytes) {
        Ok(src) if drop_comments => fcl_parser::load_str(src, &opts)
            .map(|doc| fcl_parser::write::write_all(doc.blocks.iter().map(|b| b.def()))),
        Ok(src) => fcl_parser::format::format(src, &opts).map(|f| f.text),
        // the loader words the UTF-8 error with its position
        Err(_) => fcl_parser::load_bytes(&bytes, &opts).map(|_| String::new()),
    };
    let text = match result {
        Ok(t) => t,
        Err(e) => {
            eprint!("{}", e.render(&bytes, &shown, err_style()));
            return Err(Fail::Reported);
        }
    };
    if check {
        if text.as_bytes() == bytes.as_slice() {
            return Ok(());
        }
        eprintln!("{shown}: not canonically formatted (run `fcl fmt --write {shown}`)");
        return Err(Fail::Reported);
    }
    if write {
        if text.as_bytes() == bytes.as_slice() {
            return Ok(());
        }
        write_atomic(path, text.as_bytes())
    } else {
        std::io::stdout().write_all(text.as_bytes())?;
        Ok(())
    }
}

fn range_of(def: &EngineDef, i: usize) -> Res<(f64, f64)> {
    let v = &def.inputs[i];
    if let Some(r) = v.range {
        return Ok(r);
    }
    Err(Fail::Msg(format!(
        "input `{}` has no RANGE; add `RANGE := (min .. max);` to its FUZZIFY block",
        v.name
    )))
}

#[allow(clippy::too_many_arguments)]
fn surface(
    path: &Path,
    dialect: Dialect,
    block: Option<&str>,
    xname: &str,
    yname: Option<&str>,
    output: Option<&str>,
    sets: &[String],
    steps: usize,
    out_path: Option<&Path>,
    csv: bool,
) -> Res<()> {
    let engine = engine_for(path, dialect, block)?;
    let def = engine.def().clone();
    let steps = steps.clamp(2, 2000);
    let xi = engine
        .input_id_ignore_case(xname)
        .ok_or_else(|| format!("no input named `{xname}`"))?
        .0;
    let yi = match yname {
        Some(n) => Some(
            engine
                .input_id_ignore_case(n)
                .ok_or_else(|| format!("no input named `{n}`"))?
                .0,
        ),
        None => None,
    };
    let oi = match output {
        Some(n) => {
            engine
                .output_id_ignore_case(n)
                .ok_or_else(|| format!("no output named `{n}`"))?
                .0
        }
        None => {
            if engine.num_outputs() == 0 {
                return Err(Fail::Msg("the engine has no outputs".into()));
            }
            0
        }
    };
    let mids: Vec<f64> = def
        .inputs
        .iter()
        .map(|v| v.range.map_or(0.0, |(a, b)| 0.5 * (a + b)))
        .collect();
    let base = inputs_from_sets(&engine, sets, Some(&mids))?;
    let (x0, x1) = range_of(&def, xi)?;
    let yr = match yi {
        Some(y) => Some(range_of(&def, y)?),
        None => None,
    };
    let mut ev = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    let mut x = base.clone();
    let at = |k: usize, lo: f64, hi: f64| lo + (hi - lo) * k as f64 / (steps - 1) as f64;
    let mut samples: Vec<(f64, f64, f64)> = Vec::new();
    let ny = if yi.is_some() { steps } else { 1 };
    for j in 0..ny {
        for k in 0..steps {
            x[xi] = at(k, x0, x1);
            let yv = match (yi, yr) {
                (Some(y), Some((y0, y1))) => {
                    x[y] = at(j, y0, y1);
                    x[y]
                }
                _ => 0.0,
            };
            ev.evaluate(&x, &mut out)?;
            samples.push((x[xi], yv, out[oi]));
        }
    }
    let oname = def.outputs[oi].name.clone();
    let xn = def.inputs[xi].name.clone();
    if csv || out_path.is_none() {
        let mut w = std::io::BufWriter::new(std::io::stdout().lock());
        match yi {
            Some(y) => writeln!(w, "{xn},{},{oname}", def.inputs[y].name)?,
            None => writeln!(w, "{xn},{oname}")?,
        }
        for (a, b, c) in &samples {
            if yi.is_some() {
                writeln!(w, "{},{},{}", fmt_num(*a), fmt_num(*b), fmt_num(*c))?;
            } else {
                writeln!(w, "{},{}", fmt_num(*a), fmt_num(*c))?;
            }
        }
        w.flush()?;
        if out_path.is_none() {
            return Ok(());
        }
    }
    let Some(out_path) = out_path else {
        return Ok(());
    };
    let yn = yi.map(|y| def.inputs[y].name.clone());
    let plot = plot::Plot {
        samples: &samples,
        steps,
        x: (&xn, x0, x1),
        y: yn.as_deref().zip(yr),
        output: &oname,
    };
    let png = out_path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if png {
        let dir = out_path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let tmp = dir.join(format!(".fcl-surface-{}.png", std::process::id()));
        let r = plot::png(&plot, &tmp)
            .and_then(|()| std::fs::rename(&tmp, out_path).map_err(Fail::from));
        if r.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        return r;
    }
    write_atomic(out_path, plot::svg(&plot)?.as_bytes())
}

fn bench(path: &Path, dialect: Dialect, block: Option<&str>, iterations: u64) -> Res<()> {
    let engine = engine_for(path, dialect, block)?;
    let def = engine.def().clone();
    let ranges: Vec<(f64, f64)> = def
        .inputs
        .iter()
        .map(|v| v.range.unwrap_or((0.0, 1.0)))
        .collect();
    let mut ev: Evaluator = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    let mut x = vec![0.0; ranges.len()];
    // xorshift64*: reproducible inputs without a dependency
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let tty = std::io::stderr().is_terminal();
    let iterations = iterations.max(1);
    let mut sink = 0.0;
    let t = Instant::now();
    for n in 0..iterations {
        for (v, (lo, hi)) in x.iter_mut().zip(&ranges) {
            *v = lo + (hi - lo) * next();
        }
        ev.evaluate(&x, &mut out)?;
        sink += out.first().copied().unwrap_or(0.0);
        if tty && n % (iterations / 20).max(1) == 0 {
            eprint!("\r{:3}%", n * 100 / iterations);
        }
    }
    let dt = t.elapsed().as_secs_f64();
    if tty {
        eprint!("\r    \r");
    }
    std::hint::black_box(sink);
    let per = dt * 1e9 / iterations as f64;
    println!("{iterations} evaluations in {:.3} s", dt);
    println!("{:.0} evaluations/s", iterations as f64 / dt);
    println!("{per:.1} ns/eval");
    Ok(())
}

mod plot {
    use plotters::prelude::*;

    use super::{Fail, Res};

    pub struct Plot<'a> {
        pub samples: &'a [(f64, f64, f64)],
        pub steps: usize,
        pub x: (&'a str, f64, f64),
        pub y: Option<(&'a str, (f64, f64))>,
        pub output: &'a str,
    }

    static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
    const W: u32 = 800;
    const H: u32 = 600;

    fn register() {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    }

    fn err<E: std::fmt::Debug>(e: E) -> Fail {
        Fail::Msg(format!("plotting failed: {e:?}"))
    }

    /// Viridis-like colour ramp for t in [0, 1].
    fn color(t: f64) -> RGBColor {
        let stops = [
            (68, 1, 84),
            (59, 82, 139),
            (33, 145, 140),
            (94, 201, 98),
            (253, 231, 37),
        ];
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = t * (stops.len() - 1) as f64;
        let i = (s.floor() as usize).min(stops.len() - 2);
        let f = s - i as f64;
        let lerp = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
        RGBColor(
            lerp(stops[i].0, stops[i + 1].0),
            lerp(stops[i].1, stops[i + 1].1),
            lerp(stops[i].2, stops[i + 1].2),
        )
    }

    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, plotters::coord::Shift>,
        p: &Plot<'_>,
    ) -> Res<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(err)?;
        let finite: Vec<f64> = p
            .samples
            .iter()
            .map(|s| s.2)
            .filter(|v| v.is_finite())
            .collect();
        let (zmin, zmax) = finite
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (zmin, zmax) = if zmin.is_finite() && zmax > zmin {
            (zmin, zmax)
        } else if zmin.is_finite() {
            (zmin - 1.0, zmin + 1.0)
        } else {
            (0.0, 1.0)
        };
        let (xn, x0, x1) = p.x;
        match p.y {
            None => {
                let title = format!("{} over {xn}", p.output);
                let mut chart = ChartBuilder::on(&root)
                    .caption(title, ("sans-serif", 22))
                    .margin(15)
                    .x_label_area_size(40)
                    .y_label_area_size(60)
                    .build_cartesian_2d(x0..x1, zmin..zmax)
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc(xn)
                    .y_desc(p.output)
                    .draw()
                    .map_err(err)?;
                chart
                    .draw_series(LineSeries::new(
                        p.samples
                            .iter()
                            .filter(|s| s.2.is_finite())
                            .map(|s| (s.0, s.2)),
                        BLUE.stroke_width(2),
                    ))
                    .map_err(err)?;
            }
            Some((yn, (y0, y1))) => {
                let (main, bar) = root.split_horizontally(W - 110);
                let title = format!("{} over {xn} × {yn}", p.output);
                let mut chart = ChartBuilder::on(&main)
                    .caption(title, ("sans-serif", 22))
                    .margin(15)
                    .x_label_area_size(40)
                    .y_label_area_size(60)
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc(xn)
                    .y_desc(yn)
                    .disable_mesh()
                    .draw()
                    .map_err(err)?;
                let n = p.steps;
                let dx = (x1 - x0) / (n - 1) as f64;
                let dy = (y1 - y0) / (n - 1) as f64;
                chart
                    .draw_series(p.samples.iter().map(|&(x, y, z)| {
                        let c = if z.is_finite() {
                            color((z - zmin) / (zmax - zmin))
                        } else {
                            RGBColor(200, 200, 200)
                        };
                        Rectangle::new(
                            [
                                ((x - dx / 2.0).max(x0), (y - dy / 2.0).max(y0)),
                                ((x + dx / 2.0).min(x1), (y + dy / 2.0).min(y1)),
                            ],
                            c.filled(),
                        )
                    }))
                    .map_err(err)?;
                let mut cb = ChartBuilder::on(&bar)
                    .margin_top(50)
                    .margin_bottom(55)
                    .margin_right(10)
                    .y_label_area_size(55)
                    .build_cartesian_2d(0.0..1.0, zmin..zmax)
                    .map_err(err)?;
                cb.configure_mesh()
                    .disable_x_axis()
                    .disable_mesh()
                    .y_desc(p.output)
                    .y_label_style(("sans-serif", 13))
                    .axis_desc_style(("sans-serif", 15))
                    .draw()
                    .map_err(err)?;
                let k = 100;
                cb.draw_series((0..k).map(|i| {
                    let a = zmin + (zmax - zmin) * i as f64 / k as f64;
                    let b = zmin + (zmax - zmin) * (i + 1) as f64 / k as f64;
                    Rectangle::new([(0.0, a), (1.0, b)], color(i as f64 / k as f64).filled())
                }))
                .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
        Ok(())
    }

    pub fn svg(p: &Plot<'_>) -> Res<String> {
        register();
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, (W, H)).into_drawing_area();
            draw(root, p)?;
        }
        Ok(s)
    }

    /// Renders a PNG into `tmp` (the caller renames it into place).
    pub fn png(p: &Plot<'_>, tmp: &std::path::Path) -> Res<()> {
        register();
        let root = BitMapBackend::new(tmp, (W, H)).into_drawing_area();
        draw(root, p)
    }
}
