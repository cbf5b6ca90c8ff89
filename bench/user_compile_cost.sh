#!/usr/bin/env bash
# Compile time of a user's MPCC program in several variants, interleaved run by run so that the
# shared machine's load falls on all of them alike (BENCHMARKS.md, "Compile cost"):
#   bench/user_compile_cost.sh RUNS INCLUDE_DIR:SOURCE...
# e.g. headers and examples/mpcc/main.cc of two commits (git archive into two directories).
# Prints, per variant and for -O3 and -O0 (g++ -c), the medians of wall and user + system CPU time.
set -euo pipefail
runs="$1"
shift
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for ((k = 0; k < runs; ++k)); do
  for ((v = 1; v <= $#; ++v)); do
    spec="${!v}"
    for opt in O3 O0; do
      /usr/bin/time -f "%e %U %S" -o "$out/$v-$opt-$k" g++ "-$opt" -DNDEBUG -std=gnu++20 -isystem "${spec%%:*}" \
        -isystem /usr/include/eigen3 -c "${spec#*:}" -o "$out/o.o"
    done
  done
done
echo "| variant | -O3 wall (s) | -O3 CPU (s) | -O0 wall (s) | -O0 CPU (s) |"
for ((v = 1; v <= $#; ++v)); do
  python3 - "${!v}" "$out" "$v" "$runs" <<'PY'
import statistics, sys
spec, out, v, runs = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
cells = []
for opt in ("O3", "O0"):
    rows = [open(f"{out}/{v}-{opt}-{k}").read().split() for k in range(runs)]
    cells.append(f"{statistics.median(float(r[0]) for r in rows):.2f}")
    cells.append(f"{statistics.median(float(r[1]) + float(r[2]) for r in rows):.2f}")
print(f"| {spec} | " + " | ".join(cells) + " |")
PY
done
