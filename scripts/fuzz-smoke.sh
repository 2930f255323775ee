#!/usr/bin/env bash
# A short fuzz run of every cargo-fuzz target (fuzz/), for CI: about 10 s per target, so about
# a minute of fuzzing in all (plus the first build). Each target starts from its committed
# corpus (fuzz/corpus/<target>/); new inputs go to a throw-away folder, so the run leaves the
# work tree as it was. A crash fails the script and leaves the input in fuzz/artifacts/<target>/.
#
# Needs the nightly toolchain (libFuzzer's sanitizer flags): without it the script says so and
# exits 0. Installs cargo-fuzz when it is missing.
#   FUZZ_SECONDS=60 scripts/fuzz-smoke.sh          # longer per target
#   scripts/fuzz-smoke.sh import_csv transfer      # some targets only
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${FUZZ_SECONDS:-10}

if ! rustup run nightly rustc --version >/dev/null 2>&1; then
  echo "fuzz-smoke: skipped: the nightly toolchain is not installed (rustup toolchain install nightly)" >&2
  exit 0
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz-smoke: installing cargo-fuzz" >&2
  cargo install cargo-fuzz --locked
fi

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cargo +nightly fuzz list --fuzz-dir fuzz)
fi
log=$(mktemp)
scratch=$(mktemp -d)
trap 'rm -rf "$log" "$scratch"' EXIT
cargo +nightly fuzz build --fuzz-dir fuzz >"$log" 2>&1 || { cat "$log" >&2; echo "fuzz-smoke: build failed" >&2; exit 1; }
for t in "${targets[@]}"; do
  mkdir -p "$scratch/$t" "fuzz/corpus/$t"
  if ! cargo +nightly fuzz run --fuzz-dir fuzz "$t" "$scratch/$t" "fuzz/corpus/$t" -- \
      -max_total_time="$SECONDS_PER_TARGET" -max_len=4096 -rss_limit_mb=2048 -timeout=10 >"$log" 2>&1; then
    tail -n 60 "$log" >&2
    echo "fuzz-smoke: $t crashed; the input is in fuzz/artifacts/$t/" >&2
    exit 1
  fi
  runs=$(grep -o 'Done [0-9]* runs' "$log" | tail -1 || true)
  echo "fuzz-smoke: $t: ${runs:-ran} in ${SECONDS_PER_TARGET} s, no crash"
done
