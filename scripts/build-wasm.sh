#!/usr/bin/env bash
# Builds the npm package `mkt-gmm` into pkg/. One wasm-pack build (release, --target web: ES
# modules for browsers without a bundler and for Node 20) of the whole crate (`--features
# wasm-core,wasm-robot`), through wasm-opt from npm's binaryen (the flags are in Cargo.toml,
# [package.metadata.wasm-pack.profile.release]); scripts/split-wasm.mjs then splits its .wasm in
# two modules that share one memory, one function table and the code both need: the start
# module (mkt_gmm_bg.wasm: import of JSON, fit, GMR, transfer, pick-and-place scenes) and the
# lazily loaded robot module (mkt_gmm_robot_bg.wasm: UR5, joint paths and exports, CSV/MAT
# import). A second build of the start module alone (`--features wasm-core`, in a temporary
# directory) tells the splitter which functions the start module needs. scripts/pkg-json.mjs
# completes the package (the entry that joins both, the robot module's loader). Everything is
# built at opt-level "z" (for size: the start module's budget is 250 KB gzipped, both ≤ 330 KB)
# but for the kernels crate (kernels/: the EM pass, the Eq. 10 objective, GMR, the interactive
# GMR mean), which Cargo.toml keeps at 3; native builds are at 3. Quiet on success; on failure
# prints the build log. Prints the .wasm sizes (raw and gzip -9) with --size.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -x node_modules/.bin/wasm-opt ]; then
  echo "build-wasm: node_modules/.bin/wasm-opt is missing; run scripts/setup.sh (or npm ci) first" >&2
  exit 1
fi
# wasm-pack looks for wasm-opt on the PATH (otherwise it tries a download, which fails offline).
export PATH="$PWD/node_modules/.bin:$PATH"

log=$(mktemp)
start=$(mktemp -d)
split=$(mktemp -d)
trap 'rm -rf "$log" "$start" "$split"' EXIT
# The standard library is rebuilt with the crate (-Zbuild-std, from the rust-src component that
# scripts/setup.sh adds), so that LTO, the opt-level and the size settings reach it too: its
# size-optimised algorithms (the optimize_for_size feature), no file/line/column records for
# panics (location-detail=none) and -Cpanic=immediate-abort: a panic, which no input reaches
# (tests/js/bad_inputs.test.mjs, fuzz/), traps ("unreachable") without formatting a message,
# which takes the panic machinery out (8 KB gzipped). MKT_WASM_PANIC_MESSAGES=1 builds with the
# messages instead (printed by console_error_panic_hook; over the size budget), to debug one.
# These are unstable flags of the stable 1.95 compiler, enabled for this build only by
# RUSTC_BOOTSTRAP=1: the same compiler as every other build and test, no nightly toolchain
# (docs/npm.md, Size). The compiler is pinned in rust-toolchain.toml for that reason.
# MKT_WASM_STABLE=1 builds with stable flags only (no RUSTC_BOOTSTRAP, no -Z, the prebuilt std),
# to measure what the unstable flags buy (over the size budget; see the README, Toolchain).
BUILD_STD="-Zbuild-std=std,panic_abort -Zbuild-std-features=optimize_for_size"
SIZE_RUSTFLAGS="-Zlocation-detail=none"
BOOTSTRAP_ENV="RUSTC_BOOTSTRAP=1"
if [ "${MKT_WASM_PANIC_MESSAGES:-0}" != 1 ]; then
  SIZE_RUSTFLAGS="$SIZE_RUSTFLAGS -Zunstable-options -Cpanic=immediate-abort"
fi
if [ "${MKT_WASM_STABLE:-0}" = 1 ]; then
  BUILD_STD="" SIZE_RUSTFLAGS="" BOOTSTRAP_ENV="-u RUSTC_BOOTSTRAP"
fi
# build OUT_DIR FEATURES
build() {
  if ! env $BOOTSTRAP_ENV RUSTFLAGS="$SIZE_RUSTFLAGS" CARGO_PROFILE_RELEASE_OPT_LEVEL=z \
    wasm-pack build --release --target web --out-dir "$1" --out-name mkt_gmm -- \
    --no-default-features --features "$2" $BUILD_STD >"$log" 2>&1; then
    cat "$log" >&2
    echo "build-wasm: wasm-pack build ($2) failed" >&2
    exit 1
  fi
  if ! grep -q "wasm-opt" "$log" && ! grep -qi "optimizing wasm binaries" "$log"; then
    cat "$log" >&2
    echo "build-wasm: wasm-opt did not run ($2)" >&2
    exit 1
  fi
}
build "$start" wasm-core
build pkg wasm-core,wasm-robot
# MKT_WASM_NAMED=DIR keeps both builds before the split, with their function names (wasm-opt -g),
# for size analysis (docs/npm.md, Size: which functions are large, and in which module).
if [ -n "${MKT_WASM_NAMED:-}" ]; then
  mkdir -p "$MKT_WASM_NAMED"
  cp pkg/mkt_gmm_bg.wasm "$MKT_WASM_NAMED/combined.wasm"
  cp "$start/mkt_gmm_bg.wasm" "$MKT_WASM_NAMED/start.wasm"
fi
if ! node scripts/split-wasm.mjs pkg/mkt_gmm_bg.wasm "$start/mkt_gmm_bg.wasm" "$split/start.wasm" "$split/robot.wasm" 2>"$log"; then
  cat "$log" >&2
  echo "build-wasm: splitting the module failed" >&2
  exit 1
fi
mv "$split/start.wasm" pkg/mkt_gmm_bg.wasm
mv "$split/robot.wasm" pkg/mkt_gmm_robot_bg.wasm
rm -f pkg/mkt_gmm_robot.js pkg/mkt_gmm_robot.d.ts pkg/mkt_gmm_robot_bg.wasm.d.ts
node scripts/pkg-json.mjs "$start"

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
