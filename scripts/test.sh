#!/usr/bin/env bash
# Every test: native Rust tests (unit, integration, property, CLI), then the WASM build and its
# tests. Installs what is missing first (scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo test --all-targets
# The browser app in headless Chromium (builds pkg/ first; tests/browser/).
scripts/test-browser.sh
