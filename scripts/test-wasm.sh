#!/usr/bin/env bash
# The WASM half of the test suite (called by scripts/test.sh; needs scripts/setup.sh first):
#   1. wasm-pack test --node: the core's own unit and integration tests compiled to wasm32,
#      plus tests/wasm_*.rs (the bindings);
#   2. the release build of the npm package into pkg/ (scripts/build-wasm.sh);
#   3. node --test tests/js/: the package from JS (fit, GMR, import, every error path), the
#      native/WASM parity check against the `mkt` CLI, and the npm pack/install/import test.
# Idempotent, quiet on success (each step's output is shown only when it fails).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/node_modules/.bin:$PATH"

log=$(mktemp)
trap 'rm -f "$log"' EXIT
step() {
  local name=$1
  shift
  if ! "$@" >"$log" 2>&1; then
    cat "$log" >&2
    echo "test-wasm: $name failed" >&2
    exit 1
  fi
}

step "wasm-pack test --node" wasm-pack test --node
step "the package build" scripts/build-wasm.sh
step "cargo build --profile test --bin mkt (native reference for the parity test)" cargo build --quiet --profile test --bin mkt
MKT_BIN="$(cargo metadata --format-version 1 --no-deps | node -e 'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).target_directory))')/debug/mkt"
export MKT_BIN
step "node --test tests/js/" node --test tests/js/
