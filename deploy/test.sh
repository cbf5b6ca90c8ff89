#!/usr/bin/env bash
# The README's test command: install what the build needs, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
