#!/bin/sh
# Run from the repository root after `cargo build --release -p fuzzy --example count_eval`.
# instructions per evaluation: (Ir(N2) - Ir(N1)) / (N2 - N1)
B=${B:-target/release/examples/count_eval}
for e in ${@:-pd tipper grid3 llc}; do
  a=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null $B $e 1024 2>&1 | grep -o 'refs: *[0-9,]*' | tr -dc 0-9)
  b=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null $B $e 5120 2>&1 | grep -o 'refs: *[0-9,]*' | tr -dc 0-9)
  echo "$e $(( (b - a) / 4096 )) instr/eval; $($B $e 1024)"
done
