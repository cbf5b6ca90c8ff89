#!/bin/sh
# ctest logs_node_install: copies the independent check (node/: package.json, package-lock.json,
# .npmrc, check.js, write.js) to DEST and installs the lockfile's exact versions there with `npm ci`.
# Exit code 77 (ctest: skipped) when node or npm is not installed.
set -eu
src=$1
dest=$2
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "logs_node_install: node or npm is not installed: the independent MCAP check (@mcap/core) is skipped"
  exit 77
fi
mkdir -p "$dest"
cp "$src/package.json" "$src/package-lock.json" "$src/.npmrc" "$src/check.js" "$src/write.js" "$dest/"
cd "$dest"
npm ci --no-audit --no-fund --loglevel=error
