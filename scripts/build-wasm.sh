#!/usr/bin/env bash
# Builds the npm package `mkt-gmm` into pkg/: two wasm-pack builds (release, --target web: ES
# modules for browsers without a bundler and for Node 20) of the same crate with different
# features, the start module (`--features wasm-core` → mkt_gmm_bg.wasm: import of JSON, fit,
# GMR, transfer, pick-and-place scenes) and the lazily loaded robot module (`--features
# wasm-robot` → mkt_gmm_robot_bg.wasm: UR5, joint paths and exports, CSV/MAT import), each
# through wasm-opt from npm's binaryen (the flags are in Cargo.toml,
# [package.metadata.wasm-pack.profile.release]); then completes the package (scripts/pkg-json.mjs:
# the entry that joins both). The start module is built at opt-level "z" (for size: its budget
# is 250 KB gzipped) but for the kernels crate (kernels/: the EM pass, the Eq. 10 objective,
# GMR, the interactive GMR mean), which Cargo.toml keeps at 3; the robot module stays at 3 (at "z" it is
# 17 KB smaller and plans joint paths 2.3× slower: README, "WebAssembly package", Size); native
# builds are at 3. Quiet on success; on failure prints the build log.
# Prints the .wasm sizes (raw and gzip -9) with --size.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -x node_modules/.bin/wasm-opt ]; then
  echo "build-wasm: node_modules/.bin/wasm-opt is missing; run scripts/setup.sh (or npm ci) first" >&2
  exit 1
fi
# wasm-pack looks for wasm-opt on the PATH (otherwise it tries a download, which fails offline).
export PATH="$PWD/node_modules/.bin:$PATH"

log=$(mktemp)
robot=$(mktemp -d)
trap 'rm -rf "$log" "$robot"' EXIT
# The standard library is rebuilt with the crate (-Zbuild-std, from the rust-src component that
# scripts/setup.sh adds), so that LTO, the opt-level and the size settings reach it too: its
# size-optimised algorithms (the optimize_for_size feature) and no file/line/column records for
# panics (location-detail=none: a panic, which no input reaches (tests/js/bad_inputs.test.mjs,
# fuzz/), still prints its message through console_error_panic_hook, without the place). These
# are unstable flags of the stable 1.95 compiler, enabled for this build only by
# RUSTC_BOOTSTRAP=1: the same compiler as every other build and test, no nightly toolchain.
# They take 15.8 KB gzipped off the start module and 6.7 KB off the robot module (README,
# "WebAssembly package", Size).
BUILD_STD="-Zbuild-std=std,panic_abort -Zbuild-std-features=optimize_for_size"
SIZE_RUSTFLAGS="-Zlocation-detail=none"
# build OUT_DIR OUT_NAME FEATURE OPT_LEVEL (the release profile's, for every crate but the kernels)
build() {
  if ! RUSTC_BOOTSTRAP=1 RUSTFLAGS="$SIZE_RUSTFLAGS" CARGO_PROFILE_RELEASE_OPT_LEVEL="$4" \
    wasm-pack build --release --target web --out-dir "$1" --out-name "$2" -- \
    --no-default-features --features "$3" $BUILD_STD >"$log" 2>&1; then
    cat "$log" >&2
    echo "build-wasm: wasm-pack build ($3) failed" >&2
    exit 1
  fi
  if ! grep -q "wasm-opt" "$log" && ! grep -qi "optimizing wasm binaries" "$log"; then
    cat "$log" >&2
    echo "build-wasm: wasm-opt did not run ($3)" >&2
    exit 1
  fi
}
build "$robot" mkt_gmm_robot wasm-robot 3
build pkg mkt_gmm wasm-core z
for f in mkt_gmm_robot.js mkt_gmm_robot.d.ts mkt_gmm_robot_bg.wasm mkt_gmm_robot_bg.wasm.d.ts; do
  if [ -f "$robot/$f" ]; then cp "$robot/$f" pkg/; fi
done
node scripts/pkg-json.mjs

if [ "${1:-}" = "--size" ]; then
  total=0
  for f in pkg/mkt_gmm_bg.wasm pkg/mkt_gmm_robot_bg.wasm; do
    raw=$(stat -c %s "$f")
    gz=$(gzip -9 -c "$f" | wc -c)
    total=$((total + gz))
    printf '%s: %d bytes raw, %d bytes gzip -9\n' "$f" "$raw" "$gz"
  done
  printf 'both: %d bytes gzip -9\n' "$total"
fi
