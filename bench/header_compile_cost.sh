#!/usr/bin/env bash
# What a user's translation unit pays for each public header (BENCHMARKS.md, "Compile cost"):
#   bench/header_compile_cost.sh INCLUDE_DIR RUNS [CXX]
# For each header: a unit that includes only it, compiled with -O3 and -O0 (-c, g++ by default);
# then examples/mpcc/main.cc. Prints the medians of RUNS compiles (wall and user + system CPU time) and the peak memory.
# INCLUDE_DIR: planners/cito/include, or the include/ of an installed prefix.
set -euo pipefail
include="$1" runs="$2" cxx="${3:-g++}"
here="$(cd "$(dirname "$0")/.." && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
headers=(Eigen/Core Eigen/Core+unsupported/Eigen/AutoDiff)  # '+': one unit with both, in order
for h in nlp/autodiff.h nlp/local_function.h nlp/problem.h nlp/solver.h mpcc/mpcc.h mpcc/stationarity.h \
  mpcc/complementarity.h transcription/cito_solver.h; do
  [[ -f "$include/footfall/cito/$h" ]] && headers+=("footfall/cito/$h")
done
measure() {  # label source flags...
  local label="$1" src="$2"
  shift 2
  for ((k = 0; k < runs; ++k)); do
    /usr/bin/time -f "%e %U %S %M" -o "$out/t$k" "$cxx" "$@" -DNDEBUG -std=gnu++20 -isystem "$include" \
      -isystem /usr/include/eigen3 -c "$src" -o "$out/o.o"
  done
  python3 - "$label" "$out" "$runs" <<'PY'
import statistics, sys
label, out, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
rows = [open(f"{out}/t{k}").read().split() for k in range(runs)]
wall = statistics.median(float(r[0]) for r in rows)
cpu = statistics.median(float(r[1]) + float(r[2]) for r in rows)
mem = max(int(r[3]) for r in rows) // 1024
print(f"{label + ' | ' if label else ''}{wall:.2f} | {cpu:.2f} | {mem} |", end=" ")
PY
}
echo "| unit | -O3 wall (s) | CPU (s) | MB | -O0 wall (s) | CPU (s) | MB |"
for h in "${headers[@]}"; do
  printf '#include <%s>\n' ${h//+/ } >"$out/tu.cc"
  printf '| '
  measure "$h" "$out/tu.cc" -O3
  measure "" "$out/tu.cc" -O0
  echo
done
printf '| '
measure "examples/mpcc/main.cc" "$here/examples/mpcc/main.cc" -O3
measure "" "$here/examples/mpcc/main.cc" -O0
echo
