#!/usr/bin/env bash
# The README's main command: install what the build needs, build, then run the local deployment
# (deploy/local.yaml) with footfall-launch — footfall-warmstart, footfall-gateway and a standby,
# one footfall-planner per core, over Fast DDS — and solve the demo request (the hopper jumping
# onto a 0.5 m block, TOWR's task, examples/hopper_block_towr.yaml; relax, one cold start, a plan
# that passes the MuJoCo referee) with the `footfall plan` client; then stop the deployment.
# The warm-start library persists in build/demo/library.ffl: the first run solves cold and stores
# the plan (it passes the referee), later runs also start from it.
# Writes build/demo/plan.json and build/demo/motion.svg; logs in build/demo/logs/ (one per process)
# and build/demo/launch.log (all of them, prefixed).
# --record: also builds footfall-record, which the deployment then runs (its recorder entry is
# optional: it runs where the program is built), recording every topic of the run to
# build/demo/recording.mcap (zstd; docs/logs.md); other arguments go to `footfall plan`.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
out=build/demo
record=""
plan_args=()
for arg in "$@"; do
  if [ "$arg" = "--record" ]; then record="$out/recording.mcap"; else plan_args+=("$arg"); fi
done
targets=(footfall-launch footfall-gateway footfall-planner footfall footfall-warmstart)
[ -n "$record" ] && targets+=(footfall-record footfall-log footfall-replay)
cmake --build build -j"$(nproc)" --target "${targets[@]}"
mkdir -p "$out"
export FOOTFALL_DOMAIN=${FOOTFALL_DOMAIN:-42}
export FOOTFALL_STATE="$out"
build/bin/footfall-launch deploy/local.yaml --log-dir "$out/logs" >"$out/launch.log" 2>&1 &
launcher=$!
stop() {  # SIGTERM: footfall-launch stops every process it started; its exit status says how
  kill -TERM "$launcher" 2>/dev/null || return 0
  local status=0
  wait "$launcher" || status=$?
  [ "$status" -eq 0 ] || echo "footfall-launch exited with status $status (docs/deployment.md): see $out/launch.log" >&2
  return "$status"
}
trap stop EXIT
build/gateway/footfall plan --problem examples/hopper_block_towr.yaml --strategies relax --seeds 1 \
  --out "$out/plan.json" --svg "$out/motion.svg" "${plan_args[@]}"
trap - EXIT
[ -n "$record" ] && sleep 0.5  # the request's last samples (request done, final statuses) reach the recorder
stop
echo "best plan: $out/plan.json   picture: $out/motion.svg   logs: $out/logs/ $out/launch.log"
if [ -n "$record" ]; then echo "recording: $record   (build/logs/footfall-log info $record; docs/logs.md)"; fi
