#!/usr/bin/env bash
# Side-by-side comparison: ours vs fuzzylite 6.0, pyfuzzylite and scikit-fuzzy, the FCL
# importers, and the biped simulation. Writes benches/compare/RESULTS.md.
#
#   benches/compare/run.sh            # full run, about 7 minutes of measuring on 2 cores
#   ROUNDS=3 PY_ROUNDS=1 benches/compare/run.sh   # quicker, noisier
#
# Steps: install what is missing (Debian: fuzzylite libfuzzylite-dev g++ valgrind; PyPI:
# pyfuzzylite scikit-fuzzy and the modules scikit-fuzzy imports without declaring them),
# build the C++ timer against libfuzzylite (-O2) and our timer (cargo --release), generate
# the engines / inputs / exact references / big FCL files (gen.py), then measure in
# alternating rounds and write the report (driver.py). A part whose tool is missing or
# fails to build is reported as "not available: <reason>"; the run itself goes on.
# Environment: BUILD (default target/compare), ROUNDS, PY_ROUNDS, MIN_SECONDS,
# LOAD_REPEATS, N_INPUTS (default 10000), NO_INSTALL=1 to skip installing.
set -uo pipefail

HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="${BUILD:-$ROOT/target/compare}"
N_INPUTS="${N_INPUTS:-10000}"
mkdir -p "$BUILD"
TOOLS="$BUILD/tools.json"
echo '{"versions": {}}' > "$TOOLS"
LOG="$BUILD/build.log"
: > "$LOG"
START=$(date +%s)

say() { echo "[compare] $*"; }

# tool NAME ok|fail REASON [key=value ...]  — record what is available in tools.json.
tool() {
    python3 - "$TOOLS" "$@" <<'EOF'
import json, sys
path, name, status, reason, *kv = sys.argv[1:]
d = json.load(open(path))
t = d.setdefault(name, {})
t["ok"] = status == "ok"
if status != "ok":
    t["reason"] = reason
for item in kv:
    k, v = item.split("=", 1)
    t[k] = True if v == "true" else v
json.dump(d, open(path, "w"), indent=1)
EOF
}
version() {
    python3 - "$TOOLS" "$1" "$2" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
d["versions"][sys.argv[2]] = sys.argv[3]
json.dump(d, open(sys.argv[1], "w"), indent=1)
EOF
}

# ---------------------------------------------------------------- install
if [ "${NO_INSTALL:-0}" != 1 ]; then
    if [ ! -f /usr/include/fl/Headers.h ] || ! command -v g++ >/dev/null; then
        say "installing fuzzylite, libfuzzylite-dev, g++ (apt-get)"
        { apt-get update && apt-get install -y fuzzylite libfuzzylite-dev g++; } >>"$LOG" 2>&1 \
            || say "apt-get failed (see $LOG)"
    fi
    if ! command -v valgrind >/dev/null; then
        say "installing valgrind (apt-get), for instruction counts"
        { apt-get update && apt-get install -y valgrind; } >>"$LOG" 2>&1 || say "apt-get valgrind failed (see $LOG)"
    fi
    if ! python3 -c 'import fuzzylite, numpy' 2>/dev/null; then
        say "installing pyfuzzylite (pip)"
        python3 -m pip install -q pyfuzzylite >>"$LOG" 2>&1 || say "pip pyfuzzylite failed (see $LOG)"
    fi
    # scikit-fuzzy 0.5 imports scipy, networkx and packaging without declaring them.
    if ! python3 -c 'import skfuzzy.control' 2>/dev/null; then
        say "installing scikit-fuzzy (pip)"
        python3 -m pip install -q scikit-fuzzy scipy networkx packaging >>"$LOG" 2>&1 \
            || say "pip scikit-fuzzy failed (see $LOG)"
    fi
fi
if python3 -c 'import numpy' 2>/dev/null; then :; else
    say "numpy is required for gen.py"; exit 1
fi

# ---------------------------------------------------------------- fuzzylite (C++)
if [ ! -f /usr/include/fl/Headers.h ]; then
    tool fuzzylite fail "libfuzzylite-dev not installed"
elif g++ -O2 -std=c++11 -o "$BUILD/fl_timer" "$HERE/fl_timer.cpp" -lfuzzylite >>"$LOG" 2>&1; then
    tool fuzzylite ok "" "bin=$BUILD/fl_timer"
    version fuzzylite "$(dpkg-query -W -f='${Version}' libfuzzylite-dev 2>/dev/null) (Debian libfuzzylite, C++; timer at g++ -O2)"
    version gxx "$(g++ --version | head -1)"
else
    tool fuzzylite fail "fl_timer did not compile (see build.log)"
fi
if python3 -c 'import fuzzylite' 2>/dev/null; then
    tool pyfuzzylite ok ""
    version pyfuzzylite "$(python3 -c 'import fuzzylite; print(fuzzylite.__version__)')"
else
    tool pyfuzzylite fail "python module fuzzylite not importable"
fi
if python3 -c 'import skfuzzy.control' 2>/dev/null; then
    tool skfuzzy ok ""
    version skfuzzy "$(python3 -c 'import skfuzzy, numpy; print(skfuzzy.__version__, "(numpy", numpy.__version__ + ")")')"
else
    tool skfuzzy fail "python module skfuzzy not importable"
fi
version python "$(python3 --version 2>&1)"
if command -v valgrind >/dev/null; then
    tool valgrind ok ""
    version valgrind "$(valgrind --version)"
else
    tool valgrind fail "valgrind not installed"
fi

# ---------------------------------------------------------------- ours (Rust)
say "building our timer (cargo build --release -p compare-ours)"
if (cd "$ROOT" && cargo build --release -p compare-ours) >>"$LOG" 2>&1; then
    OURS="$ROOT/target/release/compare-ours"
    tool ours ok "" "bin=$OURS"
    version rustc "$(rustc --version) (cargo --release, default target CPU)"
    version ours "$(cd "$ROOT" && git rev-parse --short HEAD 2>/dev/null) ($("$OURS" --describe 2>/dev/null))"
else
    tool ours fail "compare-ours did not build (see build.log)"
fi

# ---------------------------------------------------------------- biped
SCEN="$ROOT/biped/scenarios/paper-swapped.toml"
say "building biped (cargo build --release -p biped)"
if ! (cd "$ROOT" && cargo build --release -p biped --bin biped) >>"$LOG" 2>&1; then
    tool biped fail "the biped binary did not build (see build.log)"
elif ! "$ROOT/target/release/biped" --help 2>/dev/null | grep -q simulate; then
    tool biped fail "\`biped simulate\` does not exist yet"
elif [ ! -f "$SCEN" ]; then
    tool biped fail "scenario biped/scenarios/paper-swapped.toml does not exist yet"
else
    if "$ROOT/target/release/biped" --help 2>/dev/null | grep -q sweep; then
        tool biped ok "" "bin=$ROOT/target/release/biped" "scenario=$SCEN" "sweep=true"
    else
        tool biped ok "" "bin=$ROOT/target/release/biped" "scenario=$SCEN" "sweep_reason=\`biped sweep\` does not exist yet"
    fi
    # The instruction/time driver of the closed loop's parts (where the time goes).
    if (cd "$ROOT" && cargo build --release -p biped --example count_loop) >>"$LOG" 2>&1; then
        tool biped_parts ok "" "bin=$ROOT/target/release/examples/count_loop"
    else
        tool biped_parts fail "the count_loop example did not build (see build.log)"
    fi
fi

# ---------------------------------------------------------------- inputs
say "generating engines, $N_INPUTS input rows per engine, exact references, FCL files"
(cd "$HERE" && python3 gen.py "$BUILD" "$N_INPUTS") || { say "gen.py failed"; exit 1; }
if [ -x "${OURS:-/nonexistent}" ] && "$OURS" load "$BUILD/engines/pd25.fcl" 1 >/dev/null 2>>"$LOG"; then
    tool ours_fcl ok ""
else
    tool ours_fcl fail "our FCL loader is not available yet (compare-ours load failed, see build.log)"
fi

# ---------------------------------------------------------------- measure
say "measuring (build took $(( $(date +%s) - START )) s)"
(cd "$HERE" && python3 driver.py "$BUILD" "$HERE/RESULTS.md") || { say "driver.py failed"; exit 1; }
say "done in $(( $(date +%s) - START )) s: $HERE/RESULTS.md"
