"""Run every measurement in alternation and write RESULTS.md (called by run.sh).

  python3 driver.py BUILD_DIR RESULTS.md

Reads the tools run.sh built (BUILD_DIR/tools.json says which exist and why not), runs
rounds of ours / theirs measurements, keeps every raw sample in BUILD_DIR/samples.jsonl,
and writes the report from those samples only. A part whose tool is missing or failed is
reported as "not available: <reason>"; nothing stops the whole run.

Knobs (environment): ROUNDS (default 5) for the compiled programs, PY_ROUNDS (3) for the
Python libraries, MIN_SECONDS (0.3) per compiled measurement, LOAD_ROUNDS (3) and
LOAD_REPEATS (2) for the FCL files, SIM_ROUNDS (3) and SWEEP_ROUNDS (2) for the biped.
"""

import datetime
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time

import engines as E

HERE = os.path.dirname(os.path.abspath(__file__))
ROUNDS = int(os.environ.get("ROUNDS", "5"))
PY_ROUNDS = int(os.environ.get("PY_ROUNDS", "3"))
MIN_S = float(os.environ.get("MIN_SECONDS", "0.3"))
LOAD_REPEATS = int(os.environ.get("LOAD_REPEATS", "2"))
LOAD_ROUNDS = int(os.environ.get("LOAD_ROUNDS", "3"))
SIM_ROUNDS = int(os.environ.get("SIM_ROUNDS", "3"))
SWEEP_ROUNDS = int(os.environ.get("SWEEP_ROUNDS", "2"))
SWEEP_RUNS = 64
ENGINES = [e["name"] for e in E.ENGINES]
# Rows per measurement for the slow Python tools (the first rows of the same input set).
PY_ROWS = {"pyfl": {"r125": 40, "default": 200}, "pyfl-batch": {"default": 10**9},
           "skfuzzy": {"r125": 10, "llc": 60, "pd25": 60, "default": 150}}
MB = [1, 2, 4, 8]


def rows_for(tool, eng):
    t = PY_ROWS[tool]
    return t.get(eng, t["default"])


class Runner:
    def __init__(self, build):
        self.build = build
        self.tools = json.load(open(os.path.join(build, "tools.json")))
        self.samples = []
        self.errors = {}
        self.log = open(os.path.join(build, "samples.jsonl"), "w")

    def available(self, tool):
        return self.tools.get(tool, {}).get("ok", False)

    def why_not(self, tool):
        return self.tools.get(tool, {}).get("reason", "not built")

    def run(self, key, cmd, timeout=300, env=None):
        """Run one measurement process; its last stdout line must be a JSON object."""
        if key in self.errors:
            return None
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                               env=dict(os.environ, **(env or {})))
        except subprocess.TimeoutExpired:
            self.errors[key] = "timed out after %d s" % timeout
            return None
        lines = [ln for ln in p.stdout.strip().splitlines() if ln.startswith("{")]
        if p.returncode != 0 or not lines:
            msg = (p.stderr.strip().splitlines() or p.stdout.strip().splitlines() or ["no output"])[-1]
            self.errors[key] = "exit %d: %s" % (p.returncode, msg[:200])
            return None
        try:
            return json.loads(lines[-1])
        except ValueError:
            self.errors[key] = "unreadable output: %s" % lines[-1][:200]
            return None

    def add(self, part, tool, eng, value, extra=None):
        s = {"part": part, "tool": tool, "engine": eng, "value": value}
        s.update(extra or {})
        self.samples.append(s)
        self.log.write(json.dumps(s) + "\n")
        self.log.flush()


def out_path(build, tool, eng):
    os.makedirs(os.path.join(build, "out"), exist_ok=True)
    return os.path.join(build, "out", "%s_%s.csv" % (tool, eng))


def measure_eval(R, rnd):
    b = R.build
    for eng in ENGINES:
        fll = os.path.join(b, "engines", eng + ".fll")
        fcl = os.path.join(b, "engines", eng + ".fcl")
        csv = os.path.join(b, "inputs", eng + ".csv")
        plan = []
        if R.available("ours"):
            # From the FCL file once our parser loads it; until then built in code from JSON.
            src = fcl if R.available("ours_fcl") else os.path.join(b, "engines", eng + ".json")
            plan.append(("ours", [R.tools["ours"]["bin"], "eval", src, csv, str(MIN_S), out_path(b, "ours", eng)]))
            if rnd == 0 and R.available("ours_fcl"):
                # Once: the code-built engine must give the same outputs as the FCL one.
                plan.append(("ours-json", [R.tools["ours"]["bin"], "eval", os.path.join(b, "engines", eng + ".json"),
                                           csv, "0", out_path(b, "ours-json", eng)]))
        if R.available("fuzzylite"):
            for res in (100, 1000):
                t = "fuzzylite-%d" % res
                plan.append((t, [R.tools["fuzzylite"]["bin"], "eval", fll, csv, str(res), str(MIN_S),
                                 out_path(b, t, eng)]))
        if rnd < PY_ROUNDS:
            for t, need in (("pyfl", "pyfuzzylite"), ("pyfl-batch", "pyfuzzylite"), ("skfuzzy", "skfuzzy")):
                if R.available(need):
                    # skfuzzy and scalar pyfuzzylite are slow: one pass over few rows.
                    ms = MIN_S if t == "pyfl-batch" else 0.0
                    plan.append((t, [sys.executable, os.path.join(HERE, "py_timer.py"), t, b, eng, str(ms),
                                     str(rows_for(t, eng)), out_path(b, t, eng)]))
        for tool, cmd in plan:
            res = R.run(("eval", tool, eng), cmd)
            if res and tool == "ours-json":
                R.add("cross", tool, eng, 0.0)
            elif res:
                R.add("eval", tool, eng, res["evals_per_s"], {"round": rnd, "evals": res["evals"]})


CG_ROWS = 200


def callgrind_ir(cmd, toggle):
    """Instructions executed inside `toggle` (callgrind), or None."""
    p = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                        "--toggle-collect=" + toggle] + cmd, capture_output=True, text=True, timeout=600)
    for ln in p.stderr.splitlines():
        if "refs:" in ln and p.returncode == 0:
            return int(ln.split("refs:")[1].strip().replace(",", ""))
    return None


def measure_callgrind(R):
    """Instruction counts per evaluation: deterministic, unlike the wall clock on a busy machine."""
    if not R.available("valgrind"):
        return
    b = R.build
    for eng in ENGINES:
        rows = open(os.path.join(b, "inputs", eng + ".csv")).read().splitlines()[:CG_ROWS + 1]
        small = os.path.join(b, "inputs", eng + "_cg.csv")
        with open(small, "w") as f:
            f.write("\n".join(rows) + "\n")
        # MIN_SECONDS = 0: exactly two passes (warm-up + one timed) over CG_ROWS rows.
        plan = []
        if R.available("ours"):
            src = os.path.join(b, "engines", eng + (".fcl" if R.available("ours_fcl") else ".json"))
            plan.append(("ours", [R.tools["ours"]["bin"], "eval", src, small, "0", out_path(b, "cg", eng)],
                         "compare_ours::eval_one"))
        if R.available("fuzzylite"):
            for res in (100, 1000):
                plan.append(("fuzzylite-%d" % res, [R.tools["fuzzylite"]["bin"], "eval",
                                                    os.path.join(b, "engines", eng + ".fll"), small, str(res), "0",
                                                    out_path(b, "cg", eng)], "fl::Engine::process()"))
        for tool, cmd, toggle in plan:
            ir = callgrind_ir(cmd, toggle)
            if ir:
                R.add("callgrind", tool, eng, ir / (2 * CG_ROWS))
            else:
                R.errors[("callgrind", tool, eng)] = "callgrind run failed"


def measure_callgrind_load(R):
    if not R.available("valgrind"):
        return
    f = os.path.join(R.build, "fcl", "big_1mb.fcl")
    plan = []
    if R.available("ours_fcl"):
        plan.append(("ours", [R.tools["ours"]["bin"], "load", f, "1"], "compare_ours::engine_from_fcl_text"))
    if R.available("fuzzylite"):
        plan.append(("fuzzylite", [R.tools["fuzzylite"]["bin"], "load", f, "1"], "fl::FclImporter::fromString*"))
    for tool, cmd, toggle in plan:
        ir = callgrind_ir(cmd, toggle)
        if ir:
            R.add("callgrind-load", tool, 1, ir)


def measure_load(R, rnd):
    b = R.build
    for mb in MB:
        f = os.path.join(b, "fcl", "big_%dmb.fcl" % mb)
        plan = []
        if R.available("ours_fcl"):
            plan.append(("ours", [R.tools["ours"]["bin"], "load", f, str(LOAD_REPEATS)]))
        if R.available("fuzzylite") and mb in (1, 8):
            plan.append(("fuzzylite", [R.tools["fuzzylite"]["bin"], "load", f, str(LOAD_REPEATS)]))
        for tool, cmd in plan:
            res = R.run(("load", tool, mb), cmd)
            if res:
                # Within one process: the median of the repeats (the first includes warm-up).
                R.add("load", tool, mb, statistics.median(res["seconds"]),
                      {"round": rnd, "bytes": res["bytes"], "rules": res.get("rules"),
                       "rules_loaded": res.get("rules_loaded")})


def scenario_duration(path):
    import tomllib

    try:
        with open(path, "rb") as f:
            return float(tomllib.load(f)["simulation"]["duration"])
    except (OSError, KeyError, ValueError, TypeError):
        return None


def measure_biped(R, rnd):
    if not R.available("biped"):
        return
    bt = R.tools["biped"]
    dur = scenario_duration(bt["scenario"])
    if dur is None:
        R.errors.setdefault(("biped", "simulate"), "no [simulation] duration in the scenario")
        return
    if rnd < SIM_ROUNDS and ("biped", "simulate") not in R.errors:
        d = os.path.join(R.build, "biped", "sim%d" % rnd)
        ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run([bt["bin"], "simulate", bt["scenario"], "--out", d], capture_output=True, text=True,
                           timeout=300)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            R.errors[("biped", "simulate")] = "exit %d: %s" % (
                p.returncode, (p.stderr.strip().splitlines() or ["?"])[-1][:200])
        else:
            summ = {}
            try:
                summ = json.load(open(os.path.join(d, "summary.json")))
            except (OSError, ValueError):
                pass
            inner = summ.get("wall_time_s")
            ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
            R.add("biped", "simulate", "process", dur / wall, {"round": rnd})
            if cpu > 0:
                R.add("biped", "simulate", "cpu", dur / cpu, {"round": rnd})
            if isinstance(inner, (int, float)) and inner > 0:
                R.add("biped", "simulate", "summary", dur / inner, {"round": rnd, "steps": summ.get("steps")})
    if rnd < SIM_ROUNDS:
        measure_biped_parts(R, rnd, dur)
    if not bt.get("sweep") or rnd >= SWEEP_ROUNDS:
        return
    # 64 runs of the same scenario, mu = 1.00, 1.05, ..., 4.15 (one value each).
    values = ",".join("%.2f" % (1 + 0.05 * k) for k in range(SWEEP_RUNS))
    for threads in (1, 2):
        if ("biped", "sweep") in R.errors:
            return
        d = os.path.join(R.build, "biped", "sweep%d_%d" % (rnd, threads))
        ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run([bt["bin"], "sweep", bt["scenario"], "--param", "mu=" + values, "--out", d],
                           capture_output=True, text=True, timeout=900,
                           env=dict(os.environ, RAYON_NUM_THREADS=str(threads)))
        wall = time.perf_counter() - t0
        ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
        runs = None
        for w in p.stdout.split("\n"):
            if " runs" in w and w.split()[0].isdigit():
                runs = int(w.split()[0])
        if p.returncode != 0 or runs != SWEEP_RUNS:
            R.errors[("biped", "sweep")] = "exit %d, %s runs: %s" % (
                p.returncode, runs, ((p.stderr.strip() or p.stdout.strip()).splitlines() or ["?"])[-1][:200])
            return
        R.add("sweep", "threads-%d" % threads, "sweep", runs / wall, {"round": rnd})
        # CPU seconds per wall second: shows whether the second thread got a core at all.
        R.add("sweep-cpu", "threads-%d" % threads, "sweep", cpu / wall, {"round": rnd})


def scenario_dt(path):
    import tomllib

    try:
        with open(path, "rb") as f:
            return float(tomllib.load(f)["integrator"]["dt"])
    except (OSError, KeyError, ValueError, TypeError):
        return None


def loop_run(R, mode, n):
    """Wall time (s) of `count_loop MODE N`'s loop alone, from its `loop_s` field, or None."""
    bt = R.tools["biped_parts"]
    p = subprocess.run([bt["bin"], mode, str(n)], capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        R.errors[("biped", "parts")] = "count_loop %s exit %d: %s" % (
            mode, p.returncode, (p.stderr.strip().splitlines() or ["?"])[-1][:200])
        return None
    for w in p.stdout.split(","):
        if w.strip().startswith("loop_s "):
            return float(w.split()[1])
    R.errors[("biped", "parts")] = "count_loop %s printed no loop_s" % mode
    return None


def measure_biped_parts(R, rnd, dur):
    """Where the closed loop's time goes: the same RK4 steps under a saturated PD law (the
    dynamics-only floor), the closed loop without recording, and the controller alone."""
    if not R.available("biped_parts") or ("biped", "parts") in R.errors:
        return
    dt = scenario_dt(R.tools["biped"]["scenario"])
    if not dt:
        R.errors[("biped", "parts")] = "no [integrator] dt in the scenario"
        return
    steps = int(round(dur / dt))
    for mode, n in (("pd", steps), ("step", steps), ("ctrl", 4 * steps)):
        t = loop_run(R, mode, n)
        if t is None:
            return
        R.add("biped-parts", mode, "loop", t, {"round": rnd, "n": n})
    R.parts_steps = steps


def measure_callgrind_biped(R):
    """Instructions per RK4 step under the PD law and under the controllers, and per
    controller evaluation (difference of two counts, so setup cancels)."""
    if not R.available("valgrind") or not R.available("biped_parts"):
        return
    bt = R.tools["biped_parts"]
    for mode, (a, b) in (("pd", (500, 1500)), ("step", (500, 1500)), ("ctrl", (1000, 3000))):
        ia = callgrind_ir([bt["bin"], mode, str(a)], "main")
        ib = callgrind_ir([bt["bin"], mode, str(b)], "main")
        if ia is None or ib is None:
            R.errors[("callgrind", "biped", mode)] = "callgrind failed"
            continue
        R.add("callgrind-biped", mode, "per", (ib - ia) / (b - a))


# ---------------------------------------------------------------------------------------
# report


def vals(R, part, tool, eng):
    return [s["value"] for s in R.samples if s["part"] == part and s["tool"] == tool and s["engine"] == eng]


def fmt(x):
    if x is None:
        return "–"
    if x >= 1e6:
        return "%.2fM" % (x / 1e6)
    if x >= 1e4:
        return "%.0fk" % (x / 1e3)
    if x >= 100:
        return "%.0f" % x
    if x >= 1:
        return "%.1f" % x
    return "%.3g" % x


def med_range(v, f=fmt):
    if not v:
        return None
    return "%s [%s–%s]" % (f(statistics.median(v)), f(min(v)), f(max(v)))


def ratio(a, b):
    """Ratio of medians with the worst/best pairing of the extremes."""
    if not a or not b:
        return None, None
    m = statistics.median(a) / statistics.median(b)
    return m, "%s [%s–%s]" % (fmt(m), fmt(min(a) / max(b)), fmt(max(a) / min(b)))


def read_floats(path, n=None):
    try:
        with open(path) as f:
            v = [float(x) for x in f.read().split()]
    except (OSError, ValueError):
        return None
    return v[:n] if n else v


def accuracy(R, tool, eng, meta):
    lo, hi = meta["engines"][eng]["range"]
    out = read_floats(out_path(R.build, tool, eng))
    if out is None:
        return None, 0
    ref = read_floats(os.path.join(R.build, "ref", eng + ".csv"), len(out))
    if len(ref) != len(out):
        return None, 0
    worst = 0.0
    for a, b in zip(out, ref):
        if a != a or b != b:  # NaN on either side: count as a full-range error
            worst = max(worst, 0.0 if (a != a and b != b) else float("inf"))
        else:
            worst = max(worst, abs(a - b) / (hi - lo))
    return worst, len(out)


def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True, timeout=30).stdout.strip()
    except Exception:  # noqa: BLE001 - machine facts are best-effort
        return ""


TOOL_NAMES = {"ours": "ours", "fuzzylite-100": "fuzzylite 6.0 (res 100)",
              "fuzzylite-1000": "fuzzylite 6.0 (res 1000)", "pyfl": "pyfuzzylite (scalar)",
              "pyfl-batch": "pyfuzzylite (numpy batch)", "skfuzzy": "scikit-fuzzy"}
TOOL_NEED = {"ours": "ours", "fuzzylite-100": "fuzzylite", "fuzzylite-1000": "fuzzylite",
             "pyfl": "pyfuzzylite", "pyfl-batch": "pyfuzzylite", "skfuzzy": "skfuzzy"}


def report(R, path, started, load_before, load_after, elapsed):
    meta = json.load(open(os.path.join(R.build, "gen.json")))
    T = R.tools
    L = []
    L.append("# Side-by-side comparison: results")
    L.append("")
    L.append("Generated by `benches/compare/run.sh` on %s UTC in %.0f s; every number below was "
             "measured in that run (raw samples: `samples.jsonl` in the build directory). "
             "Do not edit by hand." % (started, elapsed))
    L.append("")
    L.append("## Machine and versions")
    L.append("")
    cpu = sh("lscpu | sed -n 's/^Model name: *//p'") or platform.processor()
    cpu += " (family %s, model %s%s)" % (sh("lscpu | sed -n 's/^CPU family: *//p'"), sh("lscpu | sed -n 's/^Model: *//p'"),
                                         ", AVX-512" if "avx512f" in sh("grep -m1 flags /proc/cpuinfo") else "")
    L.append("| item | value |")
    L.append("|---|---|")
    L.append("| CPU | %s, %s cores (`nproc`) |" % (cpu, os.cpu_count()))
    L.append("| OS | %s |" % sh("uname -sr"))
    L.append("| load average (1 min) before / after | %s / %s |" % (load_before, load_after))
    for k in ["fuzzylite", "pyfuzzylite", "skfuzzy", "ours", "gxx", "rustc", "python", "valgrind"]:
        v = T.get("versions", {}).get(k)
        if v:
            L.append("| %s | %s |" % (k, v))
    L.append("| rounds | evaluation: %d alternating rounds of the compiled programs (%.2f s each), %d of the "
             "Python libraries; FCL load: %d; biped: %d simulations, %d sweeps per thread count |" % (
                 ROUNDS, MIN_S, PY_ROUNDS, LOAD_ROUNDS, SIM_ROUNDS, SWEEP_ROUNDS))
    L.append("| time per part | %s |" % ", ".join("%s %.0f s" % kv for kv in getattr(R, "spent", {}).items()))
    L.append("")
    L.append("The machine has 2 cores shared with other jobs, so every figure is the median over rounds "
             "with [min–max]; measurements of ours and theirs alternate within each round so that "
             "background load hits both alike.")
    L.append("")
    L.append("Every program evaluates the same %d pseudo-random input rows per engine (fixed seed, "
             "`inputs/*.csv`; the slow Python tools take the first rows of the same set). fuzzylite and "
             "pyfuzzylite read the same FLL files; ours reads the standard FCL written from the same "
             "definition (`engines.py`); scikit-fuzzy is built in code from it on %d-point universes." %
             (meta["n_inputs"], 1001))
    L.append("")
    L.append("## 1. Evaluation throughput (evaluations per second)")
    L.append("")
    tools = ["ours", "fuzzylite-100", "fuzzylite-1000", "pyfl", "pyfl-batch", "skfuzzy"]
    L.append("| engine | " + " | ".join(TOOL_NAMES[t] for t in tools) + " |")
    L.append("|---|" + "---|" * len(tools))
    for eng in ENGINES:
        cells = []
        for t in tools:
            v = vals(R, "eval", t, eng)
            cells.append(med_range(v) or na(R, ("eval", t, eng), TOOL_NEED[t]))
        L.append("| %s | %s |" % (meta["engines"][eng]["title"], " | ".join(cells)))
    L.append("")
    L.append("Speed-up of ours (ratio of medians [worst–best pairing of extremes]):")
    L.append("")
    L.append("| engine | " + " | ".join("vs " + TOOL_NAMES[t] for t in tools[1:]) + " |")
    L.append("|---|" + "---|" * (len(tools) - 1))
    for eng in ENGINES:
        ours = vals(R, "eval", "ours", eng)
        cells = [ratio(ours, vals(R, "eval", t, eng))[1] or "–" for t in tools[1:]]
        L.append("| %s | %s |" % (meta["engines"][eng]["title"], " | ".join(cells)))
    L.append("")
    L.append("Instructions per evaluation (callgrind, %d rows x 2 passes; counts only the evaluation call: "
             "`Evaluator::evaluate` / `Engine::process`). Unlike the wall clock these do not depend on the load "
             "of the machine:" % CG_ROWS)
    L.append("")
    if not R.available("valgrind"):
        L.append("not available: %s" % R.why_not("valgrind"))
    else:
        L.append("| engine | ours | fuzzylite (res 100) | fuzzylite (res 1000) | ratio vs res 100 | ratio vs res 1000 |")
        L.append("|---|---|---|---|---|---|")
        for eng in ENGINES:
            o = vals(R, "callgrind", "ours", eng)
            f1, f2 = vals(R, "callgrind", "fuzzylite-100", eng), vals(R, "callgrind", "fuzzylite-1000", eng)
            rt = lambda f: "%.1fx" % (f[0] / o[0]) if (o and f) else "–"  # noqa: E731
            L.append("| %s | %s | %s | %s | %s | %s |" % (
                meta["engines"][eng]["title"], *("%.0f" % v[0] if v else "–" for v in (o, f1, f2)), rt(f1), rt(f2)))
    L.append("")
    L.append("## 2. Accuracy (max |output − exact centroid| / output range)")
    L.append("")
    L.append("The reference is the closed-form centroid of the piecewise-linear aggregated set "
             "(`engines.py: exact_centroid`), independent of every program measured; on 20 rows per "
             "engine it agrees with a 10^6-sample midpoint rule to %s of the range (the sampling error)." %
             ("%.1e" % max(m["exact_vs_1e6_samples_rel"] for m in meta["engines"].values())))
    L.append("")
    L.append("| engine | " + " | ".join(TOOL_NAMES[t] for t in tools) + " |")
    L.append("|---|" + "---|" * len(tools))
    acc = {}
    for eng in ENGINES:
        cells = []
        for t in tools:
            err, n = accuracy(R, t, eng, meta) if vals(R, "eval", t, eng) else (None, 0)
            acc[(t, eng)] = err
            cells.append("%.2e (%d rows)" % (err, n) if err is not None else "–")
        L.append("| %s | %s |" % (meta["engines"][eng]["title"], " | ".join(cells)))
    L.append("")
    if R.available("ours"):
        L.append("Ours evaluated the engines %s." % (
            "read from the FCL files" if R.available("ours_fcl") else
            "built in code from the JSON definition (native Triangle/Trapezoid/Ramp shapes), since " +
            R.why_not("ours_fcl")))
        cross = []
        for eng in ENGINES:
            a = read_floats(out_path(R.build, "ours", eng))
            c = read_floats(out_path(R.build, "ours-json", eng))
            if vals(R, "cross", "ours-json", eng) and a and c and len(a) == len(c):
                cross.append(max(abs(x - y) for x, y in zip(a, c)))
        if cross:
            L.append(" The same engines built in code (native shapes) give outputs within %.1e of the FCL-loaded "
                     "ones (point-list terms) on every row." % max(cross))
        L.append("")
    L.append("## 3. FCL load time (text in memory → ready engine)")
    L.append("")
    L.append("Generated files (`gen.py: big_fcl`) in the dialect fuzzylite's FclImporter reads (one "
             "statement per line, lower-case rule keywords, point-list terms), which is also valid FCL "
             "for ours. Time per load, median of %d loads per process, then median [min–max] over rounds."
             % LOAD_REPEATS)
    L.append("")
    L.append("| file | bytes | rules | ours | fuzzylite FclImporter | ratio | ours MB/s |")
    L.append("|---|---|---|---|---|---|---|")
    for mb in MB:
        fm = meta["fcl"]["big_%dmb" % mb]
        o = vals(R, "load", "ours", mb)
        f = vals(R, "load", "fuzzylite", mb)
        ms = lambda x: "%.1f ms" % (x * 1e3)  # noqa: E731
        r = ratio(f, o)[1] if o and f else None
        L.append("| big_%dmb.fcl | %d | %d | %s | %s | %s | %s |" % (
            mb, fm["bytes"], fm["rules"],
            med_range(o, ms) or na(R, ("load", "ours", mb), "ours_fcl"),
            med_range(f, ms) or ("not measured (1 and 8 MB only)" if mb not in (1, 8)
                                 else na(R, ("load", "fuzzylite", mb), "fuzzylite")),
            r or "–", "%.1f" % (fm["bytes"] / 1e6 / statistics.median(o)) if o else "–"))
    co, cf = vals(R, "callgrind-load", "ours", 1), vals(R, "callgrind-load", "fuzzylite", 1)
    if co or cf:
        L.append("")
        L.append("Instructions for one load of big_1mb.fcl (callgrind): ours %s, fuzzylite %s%s." % (
            "%.0fM" % (co[0] / 1e6) if co else "–", "%.0fM" % (cf[0] / 1e6) if cf else "–",
            " (ratio %.1fx)" % (cf[0] / co[0]) if co and cf else ""))
    loaded = [s for s in R.samples if s["part"] == "load" and s["tool"] == "fuzzylite"]
    if loaded:
        s = loaded[-1]
        L.append("")
        L.append("fuzzylite check: %s of %s rules loaded (its importer drops rules it cannot parse "
                 "silently, so this is checked)." % (s["rules_loaded"], s["rules"]))
    L.append("")
    L.append("## 4. Biped simulation")
    L.append("")
    bsim = vals(R, "biped", "simulate", "summary") or vals(R, "biped", "simulate", "process")
    if not R.available("biped"):
        L.append("not available: %s" % R.why_not("biped"))
    elif ("biped", "simulate") in R.errors:
        L.append("not available: `biped simulate` failed: %s" % R.errors[("biped", "simulate")])
    else:
        src = "wall time from summary.json" if vals(R, "biped", "simulate", "summary") else \
            "process wall time (includes writing the outputs and plots)"
        L.append("| measurement | median [min–max] |")
        L.append("|---|---|")
        L.append("| %.0f s swapped scenario, simulated / wall time (%s) | %s |" % (
            scenario_duration(T["biped"]["scenario"]) or 0, src, med_range(bsim)))
        L.append("| same, process wall time incl. output files | %s |" % med_range(vals(R, "biped", "simulate", "process")))
        L.append("| same, process CPU time incl. output files (what a core to itself would give, roughly) | %s |" %
                 med_range(vals(R, "biped", "simulate", "cpu")))
        s1, s2 = vals(R, "sweep", "threads-1", "sweep"), vals(R, "sweep", "threads-2", "sweep")
        if s1 and s2:
            L.append("| 64-run sweep (mu = 1.00…4.15), runs/s, 1 thread (`RAYON_NUM_THREADS=1`) | %s |" % med_range(s1))
            L.append("| same, 2 threads | %s |" % med_range(s2))
            L.append("| 2 threads / 1 thread | %s |" % ratio(s2, s1)[1])
            c1, c2 = vals(R, "sweep-cpu", "threads-1", "sweep"), vals(R, "sweep-cpu", "threads-2", "sweep")
            L.append("| CPU time / wall time of the sweep process, 1 thread / 2 threads | %s / %s |" % (
                med_range(c1, lambda x: "%.2f" % x), med_range(c2, lambda x: "%.2f" % x)))
        else:
            L.append("| 64-run sweep | not available: %s |" % (
                R.errors.get(("biped", "sweep")) or T.get("biped", {}).get("sweep_reason", "no sweep")))
        report_biped_parts(R, L)
    L.append("")
    L.append("## Targets")
    L.append("")
    L.append("| target | measured | verdict |")
    L.append("|---|---|---|")

    def target(name, value, ok):
        if value is None:
            L.append("| %s | – | not available |" % name)
        else:
            L.append("| %s | %s | %s |" % (name, value, "met" if ok else "**missed**"))

    ours_pd = vals(R, "eval", "ours", "pd25")
    for t, need in (("fuzzylite-100", 30), ("fuzzylite-1000", 200)):
        m, _ = ratio(ours_pd, vals(R, "eval", t, "pd25"))
        target("PD engine ≥ %dx %s" % (need, TOOL_NAMES[t]), m and "%.1fx" % m, m is not None and m >= need)
    for t in ("fuzzylite-100", "fuzzylite-1000"):
        o, f = vals(R, "callgrind", "ours", "pd25"), vals(R, "callgrind", t, "pd25")
        if o and f:
            L.append("| (same, in instructions per evaluation: %s) | %.1fx | reported |" % (TOOL_NAMES[t], f[0] / o[0]))
    errs = [acc.get(("ours", e)) for e in ENGINES]
    errs = [e for e in errs if e is not None]
    target("ours error ≤ 1e-9 of output range (all engines)", "%.2e" % max(errs) if errs else None,
           bool(errs) and max(errs) <= 1e-9)
    fl_pd = acc.get(("fuzzylite-100", "pd25"))
    if fl_pd is not None:
        L.append("| (fuzzylite error, PD, res 100 / 1000) | %.2e / %s | reported |" % (
            fl_pd, "%.2e" % acc[("fuzzylite-1000", "pd25")] if acc.get(("fuzzylite-1000", "pd25")) is not None
            else "–"))
    m, _ = ratio(ours_pd, vals(R, "eval", "skfuzzy", "pd25"))
    target("PD engine ≥ 1000x scikit-fuzzy", m and "%.0fx" % m, m is not None and m >= 1000)
    a, b = vals(R, "eval", "ours", "r125"), ours_pd
    m = statistics.median(b) / statistics.median(a) if a and b else None
    target("125-rule time per evaluation ≤ 3x the 25-rule (PD)", m and "%.2fx" % m, m is not None and m <= 3)
    a, b = vals(R, "callgrind", "ours", "r125"), vals(R, "callgrind", "ours", "pd25")
    if a and b:
        L.append("| (same, in instructions per evaluation) | %.2fx | reported |" % (a[0] / b[0]))
    m, _ = ratio(vals(R, "load", "fuzzylite", 1), vals(R, "load", "ours", 1))
    target("parser ≥ 10x fuzzylite importer on 1 MB", m and "%.1fx" % m, m is not None and m >= 10)
    co, cf = vals(R, "callgrind-load", "ours", 1), vals(R, "callgrind-load", "fuzzylite", 1)
    if co and cf:
        L.append("| (same, in instructions) | %.1fx | reported |" % (cf[0] / co[0]))
    o1, o8 = vals(R, "load", "ours", 1), vals(R, "load", "ours", 8)
    if o1 and o8:
        per = (statistics.median(o8) / meta["fcl"]["big_8mb"]["bytes"]) / (
            statistics.median(o1) / meta["fcl"]["big_1mb"]["bytes"])
        target("parser linear 1 → 8 MB (time per byte at 8 MB / at 1 MB ≤ 1.25)", "%.2f" % per, per <= 1.25)
    else:
        target("parser linear 1 → 8 MB", None, False)
    target("biped 5 s swapped scenario ≥ 250x real time", "%.0fx" % statistics.median(bsim) if bsim else None,
           bool(bsim) and statistics.median(bsim) >= 250)
    tpd = vals(R, "biped-parts", "pd", "loop")
    if tpd and getattr(R, "parts_steps", None):
        dur = scenario_duration(T["biped"]["scenario"]) or 0
        L.append("| (ceiling set by the dynamics alone: same steps under a PD law) | %.0fx | reported |" % (
            dur / statistics.median(tpd)))
    m, _ = ratio(vals(R, "sweep", "threads-2", "sweep"), vals(R, "sweep", "threads-1", "sweep"))
    target("64-run sweep: 2 threads ≥ 1.8x 1 thread", m and "%.2fx" % m, m is not None and m >= 1.8)
    L.append("")
    if R.errors:
        L.append("## Measurements that failed")
        L.append("")
        for k, v in sorted(R.errors.items(), key=str):
            L.append("- `%s`: %s" % ("/".join(str(x) for x in k), v))
        L.append("")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(L))
    os.replace(tmp, path)


def report_biped_parts(R, L):
    """The rows of section 4 that split the closed loop into dynamics and controller."""
    if not R.available("biped_parts"):
        L.append("| where the time goes | not available: %s |" % R.why_not("biped_parts"))
        return
    if ("biped", "parts") in R.errors:
        L.append("| where the time goes | failed: %s |" % R.errors[("biped", "parts")])
        return
    tpd, tst, tct = (vals(R, "biped-parts", m, "loop") for m in ("pd", "step", "ctrl"))
    steps = getattr(R, "parts_steps", None)
    if not (tpd and tst and tct and steps):
        return
    dur = scenario_duration(R.tools["biped"]["scenario"]) or 0
    sim = lambda v: [dur / x for x in v]
    L.append("| where the time goes (`target/release/examples/count_loop`, the loop's own wall time, "
             "setup excluded): | |")
    L.append("| the same %d RK4 steps with projection under a saturated PD law instead of the controllers "
             "(the dynamics-only floor), simulated / wall time | %s |" % (steps, med_range(sim(tpd))))
    L.append("| the closed loop of the scenario without output recording, simulated / wall time | %s |" %
             med_range(sim(tst)))
    L.append("| the controller alone, %d evaluations (HLC + 6 LLC each; one per RK4 stage), ms | %s |" % (
        4 * steps, med_range([1e3 * x for x in tct])))
    share = [1 - a / b for a, b in zip(tpd, tst)]
    L.append("| share of the closed loop's time not in the dynamics (1 − floor/closed loop, per round) | %s |" %
             med_range([100 * x for x in share], lambda x: "%.0f %%" % x))
    cpd, cst, cct = (vals(R, "callgrind-biped", m, "per") for m in ("pd", "step", "ctrl"))
    if cpd and cst and cct:
        L.append("| instructions per RK4 step (callgrind): PD law / closed loop; per controller evaluation | "
                 "%.0f / %.0f; %.0f |" % (cpd[0], cst[0], cct[0]))


def na(R, key, need):
    if not R.available(need):
        return "not available: %s" % R.why_not(need)
    if key in R.errors:
        return "failed: %s" % R.errors[key]
    return "–"


def loadavg():
    try:
        return open("/proc/loadavg").read().split()[0]
    except OSError:
        return "?"


def main():
    build, results = sys.argv[1], sys.argv[2]
    R = Runner(build)
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M")
    lb = loadavg()
    t0 = time.time()
    spent = {}

    def timed(part, f, *a):
        t = time.time()
        f(*a)
        spent[part] = spent.get(part, 0.0) + time.time() - t

    for rnd in range(ROUNDS):
        print("round %d/%d: evaluation" % (rnd + 1, ROUNDS), flush=True)
        timed("evaluation", measure_eval, R, rnd)
        if rnd < LOAD_ROUNDS:
            print("round %d/%d: FCL load" % (rnd + 1, ROUNDS), flush=True)
            timed("FCL load", measure_load, R, rnd)
        if rnd < max(SIM_ROUNDS, SWEEP_ROUNDS):
            print("round %d/%d: biped" % (rnd + 1, ROUNDS), flush=True)
            timed("biped", measure_biped, R, rnd)
    print("instruction counts (callgrind)", flush=True)
    timed("callgrind", measure_callgrind, R)
    timed("callgrind", measure_callgrind_load, R)
    timed("callgrind", measure_callgrind_biped, R)
    R.spent = spent
    report(R, results, started, lb, loadavg(), time.time() - t0)
    print("wrote %s" % results)


if __name__ == "__main__":
    main()
