"""Generate every input of the comparison into a build directory.

  python3 gen.py BUILD_DIR [N_INPUTS]

writes, for each engine in engines.py:
  BUILD_DIR/engines/NAME.fll   fuzzylite / pyfuzzylite definition
  BUILD_DIR/engines/NAME.fcl   standard FCL (ours)
  BUILD_DIR/engines/NAME.json  the same definition as JSON (ours, built in code)
  BUILD_DIR/inputs/NAME.csv    N fixed pseudo-random input rows (header = input names)
  BUILD_DIR/ref/NAME.csv       exact centroid for each row (closed form, engines.py)
and BUILD_DIR/fcl/big_{1,2,4,8}mb.fcl, the load-time files (see big_fcl), plus
BUILD_DIR/gen.json with the output ranges and the exact-vs-10^6-sample cross-check.
Deterministic: the same files on every run.
"""

import json
import os
import random
import sys

import engines as E


def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def big_fcl(target_bytes, seed=7):
    """A large FCL file that both fuzzylite's FclImporter and a standard parser read.

    fuzzylite's importer is line-oriented: one statement per line, upper-case block
    keywords, lower-case rule keywords, no (* *) comments, ACCU inside DEFUZZIFY, terms
    as point lists (imported as Discrete). Our parser is case-insensitive, so the same
    text is valid standard FCL for it.
    """
    rng = random.Random(seed)
    n_in, n_terms = 16, 9
    head = ["FUNCTION_BLOCK big", "VAR_INPUT"]
    head += ["x%d : REAL;" % i for i in range(n_in)]
    head += ["END_VAR", "VAR_OUTPUT", "y : REAL;", "END_VAR"]
    for i in range(n_in):
        head.append("FUZZIFY x%d" % i)
        for t in range(n_terms):
            a = t / n_terms
            head.append("TERM t%d := (%.4f, 0) (%.4f, 1) (%.4f, 0);" % (t, a, a + 0.5 / n_terms, a + 1 / n_terms))
        head.append("END_FUZZIFY")
    head.append("DEFUZZIFY y")
    for t in range(n_terms):
        a = t / n_terms
        head.append("TERM o%d := (%.4f, 0) (%.4f, 1) (%.4f, 0);" % (t, a, a + 0.5 / n_terms, a + 1 / n_terms))
    head += ["ACCU : MAX;", "METHOD : COG;", "DEFAULT := 0;", "RANGE := (0 .. 1);", "END_DEFUZZIFY",
             "RULEBLOCK rules", "AND : MIN;", "OR : MAX;", "ACT : MIN;"]
    text = "\n".join(head) + "\n"
    parts = [text]
    size = len(text)
    tail = "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n"
    k = 0
    while size + len(tail) < target_bytes:
        k += 1
        vs = rng.sample(range(n_in), 3)
        cond = " and ".join("x%d is t%d" % (v, rng.randrange(n_terms)) for v in vs)
        line = "RULE %d : if %s then y is o%d;\n" % (k, cond, rng.randrange(n_terms))
        parts.append(line)
        size += len(line)
    parts.append(tail)
    return "".join(parts), k


def main():
    build = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 10000
    for d in ["engines", "inputs", "ref", "fcl"]:
        os.makedirs(os.path.join(build, d), exist_ok=True)
    meta = {"n_inputs": n, "engines": {}, "fcl": {}}
    for eng in E.ENGINES:
        name = eng["name"]
        write_atomic(os.path.join(build, "engines", name + ".fll"), E.to_fll(eng))
        write_atomic(os.path.join(build, "engines", name + ".fcl"), E.to_fcl(eng))
        write_atomic(os.path.join(build, "engines", name + ".json"), E.to_json(eng))
        rng = random.Random("compare-" + name)
        rows = [[rng.uniform(lo, hi) for _n, lo, hi, _t in eng["inputs"]] for _ in range(n)]
        lines = [",".join(v[0] for v in eng["inputs"])]
        lines += [",".join(repr(x) for x in row) for row in rows]
        write_atomic(os.path.join(build, "inputs", name + ".csv"), "\n".join(lines) + "\n")
        ref = [E.exact_centroid(eng, row) for row in rows]
        write_atomic(os.path.join(build, "ref", name + ".csv"),
                     "\n".join("nan" if v is None else repr(v) for v in ref) + "\n")
        # Independent check of the closed form: a 10^6-sample midpoint rule on a few rows.
        worst = 0.0
        for row, v in list(zip(rows, ref))[:20]:
            s = E.sampled_centroid(eng, row, 1_000_000)
            if v is not None and s is not None:
                worst = max(worst, abs(s - v))
        _o, lo, hi, _t = eng["output"]
        meta["engines"][name] = {
            "title": eng["title"],
            "inputs": [v[0] for v in eng["inputs"]],
            "output": eng["output"][0],
            "range": [lo, hi],
            "rules": len(eng["rules"]),
            "no_rule_fired": sum(v is None for v in ref),
            "exact_vs_1e6_samples_rel": worst / (hi - lo),
        }
    for mb in [1, 2, 4, 8]:
        text, rules = big_fcl(mb * 1024 * 1024)
        path = os.path.join(build, "fcl", "big_%dmb.fcl" % mb)
        write_atomic(path, text)
        meta["fcl"]["big_%dmb" % mb] = {"bytes": len(text), "rules": rules}
    write_atomic(os.path.join(build, "gen.json"), json.dumps(meta, indent=1))


if __name__ == "__main__":
    main()
