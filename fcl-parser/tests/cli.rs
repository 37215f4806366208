//! The `fcl` binary, run as a user would: exit codes, stdout and stderr.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fcl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fcl"))
        .args(args)
        .output()
        .expect("run fcl")
}

fn fixture(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(p)
        .to_string_lossy()
        .into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fcl-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("tmp dir");
    d.join(name)
}

/// What the library computes for `file` at `inputs`, to compare the CLI against.
fn library_eval(file: &str, inputs: &[f64]) -> Vec<f64> {
    let text = std::fs::read_to_string(file).expect("read");
    let def = fcl_parser::parse(&text).expect("parse");
    let engine = fuzzy::Engine::new(def).expect("engine");
    let mut ev = engine.evaluator();
    let mut out = vec![0.0; engine.num_outputs()];
    ev.evaluate(inputs, &mut out).expect("eval");
    out
}

#[test]
fn check_exit_codes_and_diagnostics() {
    let ok = fcl(&[
        "check",
        &fixture("valid/iec_tipper.fcl"),
        &fixture("valid/jfl_shapes.fcl"),
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    let bad = fcl(&[
        "check",
        &fixture("valid/iec_tipper.fcl"),
        &fixture("invalid/unknown_term.fcl"),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let e = stderr(&bad);
    assert!(
        e.contains("unknown_term.fcl:21:28: error: `service` has no term `excellent`"),
        "{e}"
    );
    assert!(e.contains("^^^^^^^^^"), "{e}");
    // warnings print but do not fail
    let lint = fcl(&["check", &fixture("lint/lints.fcl")]);
    assert_eq!(lint.status.code(), Some(0));
    assert!(stderr(&lint).contains("warning: duplicate rule"));
    // piped output has no colour codes
    assert!(!e.contains('\x1b'));
    // a missing file is an error, not a panic
    let missing = fcl(&["check", "/nonexistent/x.fcl"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(stderr(&missing).contains("cannot read"));
}

#[test]
fn dialect_switch_rejects_extensions_in_strict_mode() {
    let f = fixture("valid/jfl_shapes.fcl");
    assert_eq!(fcl(&["check", &f]).status.code(), Some(0));
    let strict = fcl(&["--dialect", "strict", "check", &f]);
    assert_eq!(strict.status.code(), Some(1));
    assert!(
        stderr(&strict).contains("not standard FCL"),
        "{}",
        stderr(&strict)
    );
    assert_eq!(
        fcl(&[
            "--dialect",
            "strict",
            "check",
            &fixture("valid/strict_standard.fcl")
        ])
        .status
        .code(),
        Some(0)
    );
}

#[test]
fn eval_prints_outputs_by_name() {
    let f = fixture("valid/iec_tipper.fcl");
    let o = fcl(&["eval", &f, "--set", "service=3", "--set", "FOOD=8"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let want = library_eval(&f, &[3.0, 8.0]);
    assert_eq!(stdout(&o), format!("tip = {}\n", want[0]));
    let missing = fcl(&["eval", &f, "--set", "service=3"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(stderr(&missing).contains("input `food` is not set"));
    let unknown = fcl(&["eval", &f, "--set", "speed=3", "--set", "food=1"]);
    assert!(stderr(&unknown).contains("no input named `speed`"));
    let block = fcl(&[
        "eval",
        &fixture("valid/multi_blocks.fcl"),
        "--block",
        "SECOND",
        "--set",
        "speed=25",
        "--set",
        "load=0",
    ]);
    assert_eq!(stdout(&block), "power = 75\n", "{}", stderr(&block));
    let noblock = fcl(&[
        "eval",
        &fixture("valid/multi_blocks.fcl"),
        "--block",
        "third",
    ]);
    assert!(stderr(&noblock).contains("no FUNCTION_BLOCK named `third`"));
}

#[test]
fn eval_csv_keeps_one_instance_so_nc_holds() {
    let csv = tmp("nc.csv");
    std::fs::write(&csv, "E\n0\n-8\n0\n7\n0\n").expect("write csv");
    let o = fcl(&[
        "eval",
        &fixture("valid/default_nc.fcl"),
        "--csv",
        csv.to_str().expect("utf8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // before any rule fired there is no value; afterwards the last output holds
    assert_eq!(stdout(&o), "E,u\n0,NaN\n-8,1\n0,1\n7,-1\n0,-1\n");
    let bad = tmp("bad.csv");
    std::fs::write(&bad, "e\nxyz\n").expect("write csv");
    let o = fcl(&[
        "eval",
        &fixture("valid/default_nc.fcl"),
        "--csv",
        bad.to_str().expect("utf8"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("`xyz` is not a number"));
}

#[test]
fn explain_lists_degrees_and_fired_rules() {
    let o = fcl(&[
        "explain",
        &fixture("valid/iec_tipper.fcl"),
        "--set",
        "service=3",
        "--set",
        "food=8",
    ]);
    let s = stdout(&o);
    assert!(s.contains("service = 3: poor = 0.25"), "{s}");
    assert!(
        s.contains("No1 RULE 1: 0.25  IF service IS poor OR food IS rancid THEN tip IS cheap"),
        "{s}"
    );
    assert!(!s.contains("RULE 3"), "rule 3 does not fire: {s}");
}

#[test]
fn fmt_keeps_comments_checks_and_writes_the_file() {
    let src = fixture("valid/iec_valve.fcl");
    let original_text = std::fs::read_to_string(&src).expect("read");
    let o = fcl(&["fmt", &src]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let original = fcl_parser::parse(&original_text).expect("parse");
    assert_eq!(
        fcl_parser::parse(&text).expect("formatted parses"),
        original
    );
    // the fixture's comments are all in the output
    let comments =
        fcl_parser::lex::comments(&original_text, fcl_parser::Dialect::Tolerant).expect("lex");
    assert!(!comments.is_empty());
    for c in &comments {
        let c = original_text[c.start()..c.end()].trim_end();
        assert!(text.contains(c), "lost {c:?}:\n{text}");
    }
    let copy = tmp("valve.fcl");
    std::fs::copy(&src, &copy).expect("copy");
    let copy_s = copy.to_str().expect("utf8");
    // --check: the fixture is not canonical; nothing is written
    let check = fcl(&["fmt", copy_s, "--check"]);
    assert_eq!(check.status.code(), Some(1));
    assert!(
        stderr(&check).contains("not canonically formatted"),
        "{}",
        stderr(&check)
    );
    assert_eq!(std::fs::read_to_string(&copy).expect("read"), original_text);
    let w = fcl(&["fmt", copy_s, "--write"]);
    assert_eq!(w.status.code(), Some(0), "{}", stderr(&w));
    assert_eq!(std::fs::read_to_string(&copy).expect("read"), text);
    // idempotent, and now --check passes
    assert_eq!(stdout(&fcl(&["fmt", copy_s])), text);
    assert_eq!(fcl(&["fmt", copy_s, "--check"]).status.code(), Some(0));
    // --drop-comments leaves them out
    let bare = stdout(&fcl(&["fmt", copy_s, "--drop-comments"]));
    assert!(
        fcl_parser::lex::comments(&bare, fcl_parser::Dialect::Tolerant)
            .expect("lex")
            .is_empty()
    );
    assert_eq!(fcl_parser::parse(&bare).expect("parses"), original);
    // an invalid file is left alone, with a located error
    let bad = tmp("bad.fcl");
    std::fs::write(&bad, "FUNCTION_BLOCK\n").expect("write");
    let r = fcl(&["fmt", bad.to_str().expect("utf8"), "--write"]);
    assert_eq!(r.status.code(), Some(1));
    assert!(stderr(&r).contains("bad.fcl:"), "{}", stderr(&r));
    assert_eq!(
        std::fs::read_to_string(&bad).expect("read"),
        "FUNCTION_BLOCK\n"
    );
}

#[test]
fn surface_writes_csv_svg_and_png() {
    let f = fixture("valid/iec_tipper.fcl");
    let o = fcl(&[
        "surface", &f, "--x", "service", "--y", "food", "--steps", "5", "--csv",
    ]);
    let s = stdout(&o);
    let lines: Vec<&str> = s.lines().collect();
    assert_eq!(lines.len(), 26, "{s}");
    assert_eq!(lines[0], "service,food,tip");
    let row: Vec<f64> = lines[7]
        .split(',')
        .map(|c| c.parse().expect("number"))
        .collect();
    assert_eq!(row[2], library_eval(&f, &[row[0], row[1]])[0]);
    let svg = tmp("s.svg");
    let o = fcl(&[
        "surface",
        &f,
        "--x",
        "service",
        "--y",
        "food",
        "--out",
        svg.to_str().expect("utf8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).expect("svg");
    assert!(text.starts_with("<svg") && text.contains("tip over service"));
    let png = tmp("curve.png");
    let o = fcl(&[
        "surface",
        &f,
        "--x",
        "service",
        "--set",
        "food=5",
        "--out",
        png.to_str().expect("utf8"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bytes = std::fs::read(&png).expect("png");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let bad = fcl(&[
        "surface",
        &f,
        "--x",
        "nope",
        "--out",
        png.to_str().expect("utf8"),
    ]);
    assert!(stderr(&bad).contains("no input named `nope`"));
}

#[test]
fn bench_reports_rates() {
    let o = fcl(&[
        "bench",
        &fixture("valid/iec_tipper.fcl"),
        "--iterations",
        "2000",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(s.contains("evaluations/s") && s.contains("ns/eval"), "{s}");
}
