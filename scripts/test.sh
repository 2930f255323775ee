#!/usr/bin/env bash
# Every test: native Rust tests (unit, integration, property, CLI), then the WASM build and its
# tests. Installs what is missing first (scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# The property tests draw their cases from this seed, so that a run is repeatable (without it
# proptest seeds itself from the OS; PROPTEST_RNG_SEED=... scripts/test.sh explores others).
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-20261222}"
cargo test --all-targets
# The WASM package: wasm-pack test --node, the release build, node --test tests/js/.
scripts/test-wasm.sh
# The browser app in headless Chromium (builds pkg/ first; tests/browser/).
SKIP_WASM_BUILD=1 scripts/test-browser.sh
# A one-minute fuzz smoke run of every cargo-fuzz target (fuzz/; skipped without nightly).
scripts/fuzz-smoke.sh
