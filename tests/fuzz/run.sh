#!/usr/bin/env bash
# Runs every fuzz target of this crate for RUNS executions (default 1,000,000) from its committed seeds, at the
# lowest CPU priority, and stops at the first crash, abort or timeout (10 s per input). New corpus entries go to
# $CORPUS/<target> (default: a scratch folder under the system temp dir), so the committed seeds stay as they are.
# Usage: tests/fuzz/run.sh [RUNS] [TARGET...]   (from anywhere; needs a nightly toolchain and cargo-fuzz)
set -euo pipefail
cd "$(dirname "$0")"
runs=${1:-1000000}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(cargo +nightly fuzz list)
fi
corpus=${CORPUS:-${TMPDIR:-/tmp}/ppo-cim-fuzz-corpus}
cargo +nightly fuzz build -O
for t in "${targets[@]}"; do
    mkdir -p "$corpus/$t"
    echo "== $t: $runs runs"
    nice -n 19 cargo +nightly fuzz run -O "$t" "$corpus/$t" "seeds/$t" -- \
        -runs="$runs" -timeout=10 -print_final_stats=1
done
