"""Python side of the comparison: pyfuzzylite and scikit-fuzzy.

  python3 py_timer.py TOOL BUILD_DIR ENGINE MIN_SECONDS MAX_ROWS OUT.csv

TOOL is one of
  pyfl        pyfuzzylite, one engine.process() per input row (the scalar API)
  pyfl-batch  pyfuzzylite, all rows at once as numpy arrays (its vectorised API)
  skfuzzy     scikit-fuzzy ControlSystemSimulation, one compute() per row
Times passes over the first MAX_ROWS rows of BUILD_DIR/inputs/ENGINE.csv (a warm-up pass
first) until MIN_SECONDS, writes the outputs of the last pass to OUT.csv (after timing)
and prints one JSON line. pyfuzzylite reads the same FLL file as fuzzylite (Centroid
resolution as written there: 100). scikit-fuzzy has no file format: the engine is built
from engines.py on universes of SKF_POINTS samples, on which every breakpoint of the
input terms lies, so its error comes from its sampled output universe.
"""

import json
import math
import os
import sys
import time

import numpy as np

import engines as E

SKF_POINTS = 1001


def load_rows(build, name, max_rows):
    rows = np.loadtxt(os.path.join(build, "inputs", name + ".csv"), delimiter=",", skiprows=1, ndmin=2)
    return rows[:max_rows]


def make_pyfl(build, name):
    import fuzzylite as fl

    engine = fl.FllImporter().from_file(os.path.join(build, "engines", name + ".fll"))
    if not engine.is_ready():
        raise SystemExit("pyfuzzylite: engine %s not ready" % name)
    return engine


def scalar(v):
    a = np.asarray(v, dtype=float).ravel()
    return float(a[0]) if a.size else math.nan


def run_pyfl(build, name, rows):
    engine = make_pyfl(build, name)
    ins = engine.input_variables
    out = engine.output_variables[0]
    res = [0.0] * len(rows)

    def one_pass():
        for r, row in enumerate(rows):
            for iv, x in zip(ins, row):
                iv.value = float(x)
            engine.process()
            res[r] = out.value

    return one_pass, lambda: [scalar(v) for v in res]


def run_pyfl_batch(build, name, rows):
    engine = make_pyfl(build, name)
    ins = engine.input_variables
    out = engine.output_variables[0]
    cols = [np.ascontiguousarray(rows[:, i]) for i in range(rows.shape[1])]
    holder = {}

    def one_pass():
        for iv, c in zip(ins, cols):
            iv.value = c
        engine.process()
        holder["v"] = out.value

    return one_pass, lambda: [float(x) for x in np.asarray(holder["v"], dtype=float).ravel()]


def skf_term(universe, t, lo, hi):
    import skfuzzy as fuzz

    k = t[0]
    if k == "tri":
        return fuzz.trimf(universe, list(t[1:]))
    if k == "trap":
        return fuzz.trapmf(universe, list(t[1:]))
    if k == "L":
        return fuzz.trapmf(universe, [lo, lo, t[1], t[2]])
    if k == "R":
        return fuzz.trapmf(universe, [t[1], t[2], hi, hi])
    raise ValueError(k)


def run_skfuzzy(build, name, rows):
    import skfuzzy.control as ctrl

    eng = next(e for e in E.ENGINES if e["name"] == name)
    vars_ = {}
    for vname, lo, hi, terms in eng["inputs"]:
        a = ctrl.Antecedent(np.linspace(lo, hi, SKF_POINTS), vname)
        for tn, t in terms:
            a[tn] = skf_term(a.universe, t, lo, hi)
        vars_[vname] = a
    oname, lo, hi, terms = eng["output"]
    c = ctrl.Consequent(np.linspace(lo, hi, SKF_POINTS), oname, defuzzify_method="centroid")
    for tn, t in terms:
        c[tn] = skf_term(c.universe, t, lo, hi)
    rules = []
    for conn, ante, (_o, ot) in eng["rules"]:
        term = vars_[ante[0][0]][ante[0][1]]
        for v, tn in ante[1:]:
            term = (term & vars_[v][tn]) if conn == "and" else (term | vars_[v][tn])
        rules.append(ctrl.Rule(term, c[ot]))
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)
    names = [v[0] for v in eng["inputs"]]
    res = [math.nan] * len(rows)

    def one_pass():
        for r, row in enumerate(rows):
            for n, x in zip(names, row):
                sim.input[n] = float(x)
            sim.compute()
            res[r] = sim.output.get(oname, math.nan)

    return one_pass, lambda: [float(v) for v in res]


def main():
    tool, build, name = sys.argv[1], sys.argv[2], sys.argv[3]
    min_s, max_rows, outpath = float(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
    rows = load_rows(build, name, max_rows)
    make = {"pyfl": run_pyfl, "pyfl-batch": run_pyfl_batch, "skfuzzy": run_skfuzzy}[tool]
    one_pass, results = make(build, name, rows)
    one_pass()  # warm-up
    passes = 0
    t0 = time.perf_counter()
    while True:
        one_pass()
        passes += 1
        elapsed = time.perf_counter() - t0
        if elapsed >= min_s:
            break
    vals = results()
    tmp = outpath + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(repr(v) for v in vals) + "\n")
    os.replace(tmp, outpath)
    evals = passes * len(rows)
    print(json.dumps({"evals": evals, "seconds": elapsed, "evals_per_s": evals / elapsed}))


if __name__ == "__main__":
    main()
