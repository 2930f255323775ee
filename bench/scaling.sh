#!/usr/bin/env bash
# EM scaling: time per fit and per iteration over the number of samples (1k..1M, K = 8) and
# over K (2..20, 7 demos × 1000 samples), on the letter W; then the 1M-sample fit with its
# progress and its peak memory (/usr/bin/time -v). CPU time of the process (all threads), so
# the figures mean something on a shared machine. Needs `cargo build --release` first.
#   bench/scaling.sh [--clock wall|cpu]
set -euo pipefail
cd "$(dirname "$0")/.."
clock=${2:-cpu}
mkt=target/release/mkt
echo "# $(date -u +%FT%TZ), $(uptime | sed 's/.*load/load/'), clock $clock"
echo "## samples (10 demos of W, K = 8)"
for per in 100 1000 10000 100000; do
  "$mkt" bench --fit-only --clock "$clock" --k 8 --demo-count 10 --samples "$per" --json | tr -d '\n '; echo
done
echo "## K (7 demos of W x 1000 samples)"
for k in 2 4 8 12 16 20; do
  "$mkt" bench --fit-only --clock "$clock" --k "$k" --samples 1000 --json | tr -d '\n '; echo
done
echo "## 1M samples: progress (first and last lines) and peak memory"
/usr/bin/time -v "$mkt" bench --fit-only --progress --clock "$clock" --k 8 --demo-count 10 --samples 100000 --json 2>/tmp/mkt-1m.err
grep -m3 "EM iteration" /tmp/mkt-1m.err; echo "..."; grep "EM iteration" /tmp/mkt-1m.err | tail -2
grep -E "Maximum resident|Elapsed|User time|System time" /tmp/mkt-1m.err
