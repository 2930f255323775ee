#!/usr/bin/env bash
# One set-up for a fresh machine, used by the README's commands and by .ci/run.
# Idempotent: each step checks what is already there at the pinned version and skips it.
# Pins: keep WASM_BINDGEN_VERSION equal to the `wasm-bindgen = "=…"` line in Cargo.toml.
set -euo pipefail

WASM_PACK_VERSION=0.15.1
WASM_BINDGEN_VERSION=0.2.130
NEED_BROWSER=${NEED_BROWSER:-1}

cd "$(dirname "$0")/.."
log() { printf 'setup: %s\n' "$*" >&2; }

# The compiler pinned in rust-toolchain.toml, with the wasm32 target and rust-src (the package's
# .wasm files are built with the standard library rebuilt for size: -Zbuild-std in
# scripts/build-wasm.sh needs the library's sources). rustup reads the pin; `toolchain install`
# with no name installs the active one, components and targets included, and skips what is there.
TOOLCHAIN=$(sed -n 's/^channel *= *"\(.*\)"/\1/p' rust-toolchain.toml)
if ! rustup run "$TOOLCHAIN" rustc --version >/dev/null 2>&1 \
  || ! rustup +"$TOOLCHAIN" target list --installed | grep -qx wasm32-unknown-unknown \
  || ! rustup +"$TOOLCHAIN" component list --installed | grep -qx rust-src; then
  log "installing the pinned Rust toolchain $TOOLCHAIN (rust-toolchain.toml) with wasm32 and rust-src"
  rustup toolchain install
fi

if [ "$(wasm-pack --version 2>/dev/null | awk '{print $2}')" != "$WASM_PACK_VERSION" ]; then
  log "installing wasm-pack $WASM_PACK_VERSION (about 2 minutes)"
  cargo install wasm-pack --locked --version "$WASM_PACK_VERSION"
fi

if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$WASM_BINDGEN_VERSION" ]; then
  log "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION (about 4 minutes)"
  # Not --locked: its lock file names a dependency version the registry does not serve.
  cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --force
fi

# npm devDependencies: binaryen (wasm-opt on the PATH of npm scripts), playwright-core.
if [ ! -x node_modules/.bin/wasm-opt ] || [ package.json -nt node_modules/.package-lock.json ]; then
  log "installing npm devDependencies"
  if [ -f package-lock.json ]; then npm ci --no-audit --no-fund; else npm install --no-audit --no-fund; fi
fi

# Debian's binaryen: wasm-split (and its wasm-dis), which scripts/split-wasm.mjs uses to split
# the package's .wasm into the start and robot modules; npm's binaryen does not ship wasm-split.
if ! command -v wasm-split >/dev/null; then
  log "installing Debian's binaryen (wasm-split)"
  if [ "$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq binaryen >/dev/null
fi

if [ "$NEED_BROWSER" = 1 ] && [ ! -x /usr/bin/chromium ]; then
  log "installing Debian's chromium (headless browser tests)"
  if [ "$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi
log "ready"
