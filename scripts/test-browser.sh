#!/usr/bin/env bash
# The browser app's tests in real headless Chromium (Debian's /usr/bin/chromium through npm's
# playwright-core). Builds the WASM package first unless SKIP_WASM_BUILD=1 and pkg/ exists.
# Screenshots land in test-artifacts/ (gitignored).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${SKIP_WASM_BUILD:-0}" != 1 ] || [ ! -f pkg/mkt_gmm.js ]; then
  scripts/build-wasm.sh
fi
mkdir -p test-artifacts
node --test --test-reporter=spec tests/browser/ 2>&1 | tee test-artifacts/browser-tests.log
exit "${PIPESTATUS[0]}"
