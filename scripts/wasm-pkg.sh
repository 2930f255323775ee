#!/usr/bin/env bash
# Builds pkg/ for the browser: scripts/build-wasm.sh when the WASM package's own build script is
# there (issue 4), otherwise the same wasm-pack call it makes (--target web, release, wasm-opt
# from npm's binaryen on the PATH).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -x scripts/build-wasm.sh ]; then
  exec scripts/build-wasm.sh
fi
export PATH="$PWD/node_modules/.bin:$PATH"
exec wasm-pack build --target web --out-dir pkg --release
