#!/usr/bin/env bash
# Builds the npm package `mkt-gmm` into pkg/: wasm-pack (release, --target web: ES modules for
# browsers without a bundler and for Node 20), wasm-opt from npm's binaryen (the flags are in
# Cargo.toml, [package.metadata.wasm-pack.profile.release]), then completes pkg/package.json
# (scripts/pkg-json.mjs). Quiet on success; on failure prints the build log.
# Prints the .wasm size (raw and gzipped) with --size.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -x node_modules/.bin/wasm-opt ]; then
  echo "build-wasm: node_modules/.bin/wasm-opt is missing; run scripts/setup.sh (or npm ci) first" >&2
  exit 1
fi
# wasm-pack looks for wasm-opt on the PATH (otherwise it tries a download, which fails offline).
export PATH="$PWD/node_modules/.bin:$PATH"

log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! wasm-pack build --release --target web --out-dir pkg --out-name mkt_gmm >"$log" 2>&1; then
  cat "$log" >&2
  echo "build-wasm: wasm-pack build failed" >&2
  exit 1
fi
if ! grep -q "wasm-opt" "$log" && ! grep -qi "optimizing wasm binaries" "$log"; then
  cat "$log" >&2
  echo "build-wasm: wasm-opt did not run" >&2
  exit 1
fi
node scripts/pkg-json.mjs

if [ "${1:-}" = "--size" ]; then
  raw=$(stat -c %s pkg/mkt_gmm_bg.wasm)
  gz=$(gzip -9 -c pkg/mkt_gmm_bg.wasm | wc -c)
  printf 'pkg/mkt_gmm_bg.wasm: %d bytes raw, %d bytes gzip -9\n' "$raw" "$gz"
fi
