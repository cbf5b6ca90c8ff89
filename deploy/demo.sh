#!/usr/bin/env bash
# The README's main command: install what the build needs, build, then run the
# pipeline on this host — footfall-warmstart, footfall-gateway and two
# footfall-planner processes over Fast DDS — and solve the demo request (the
# hopper jumping onto a 0.5 m platform, exercise 59.X) with the `footfall plan`
# client. The warm-start library persists in build/demo/library.ffl: the first
# run solves cold and stores the plan, later runs start from it.
# Writes build/demo/plan.json and build/demo/motion.svg; logs in build/demo/.
# --record: also records every topic of the run to build/demo/run.mcap (footfall-record, zstd;
# docs/logs.md); other arguments go to `footfall plan`.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
out=build/demo
record=""
plan_args=()
for arg in "$@"; do
  if [ "$arg" = "--record" ]; then record="$out/run.mcap"; else plan_args+=("$arg"); fi
done
targets=(footfall-gateway footfall-planner footfall footfall-warmstart)
[ -n "$record" ] && targets+=(footfall-record footfall-log footfall-replay)
cmake --build build -j"$(nproc)" --target "${targets[@]}"
mkdir -p "$out"
domain=${FOOTFALL_DOMAIN:-42}
pids=()
if [ -n "$record" ]; then  # first, so that it hears every writer from its start
  build/logs/footfall-record --domain "$domain" --zstd --out "$record" >"$out/record.log" 2>&1 &
  record_pid=$!
  pids+=("$record_pid")
fi
cleanup() { kill "${pids[@]}" 2>/dev/null || true; wait 2>/dev/null || true; }
trap cleanup EXIT
# No plan passes the MuJoCo referee yet (semi-implicit Euler, docs/referee.md): without
# --library-requires-referee off the library would not grow and the next run would not warm-start.
build/warmstart/service/footfall-warmstart --domain "$domain" --library "$out/library.ffl" \
  --library-requires-referee off >"$out/warmstart.log" 2>&1 &
pids+=($!)
build/gateway/footfall-gateway --domain "$domain" --state-dir "$out/gateway-state" >"$out/gateway.log" 2>&1 &
pids+=($!)
for i in 1 2; do
  build/planners/worker/footfall-planner --domain "$domain" --id "planner-$i" >"$out/planner-$i.log" 2>&1 &
  pids+=($!)
done
build/gateway/footfall plan --domain "$domain" --problem examples/hopper_platform.yaml \
  --out "$out/plan.json" --svg "$out/motion.svg" "${plan_args[@]}"
echo "best plan: $out/plan.json   picture: $out/motion.svg   logs: $out/*.log"
if [ -n "$record" ]; then
  sleep 0.5  # the request's last samples (request done, final statuses) reach the recorder
  kill -INT "$record_pid" && wait "$record_pid" || true
  echo "recording: $record   (build/logs/footfall-log info $record; docs/logs.md)"
fi
