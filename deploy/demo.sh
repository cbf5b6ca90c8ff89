#!/usr/bin/env bash
# The README's main command: install what the build needs, build, and solve
# the demo request (the hopper jumping onto a 0.5 m platform, exercise 59.X).
# Writes plan.json and motion.svg into build/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target footfall-solve
mkdir -p build/demo
build/planners/solve/footfall-solve --problem examples/hopper_platform.yaml \
  --out build/demo/plan.json --svg build/demo/motion.svg "$@"
echo "plan: build/demo/plan.json  picture: build/demo/motion.svg"
