#!/usr/bin/env bash
# The main job: installs what is missing (scripts/setup.sh), builds the WASM package into pkg/
# (scripts/build-wasm.sh: release, wasm-opt) and serves the browser app at http://localhost:8080 (PORT overrides).
# Stop it with Ctrl-C.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build-wasm.sh
PORT=${PORT:-8080}
echo "run: open http://localhost:$PORT/ in a browser (Ctrl-C stops the server)" >&2
exec env PORT="$PORT" node scripts/serve.mjs
