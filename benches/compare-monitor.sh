#!/usr/bin/env bash
# The monitoring benchmark against another revision on this machine: builds
# REV's `stlc` (release) in a worktree of its own, then runs
# `cargo bench --bench monitor` with it as the baseline, which prints each
# row's ratio and exits 1 when one falls below STLC_BENCH_FLOOR (default 0.67).
#
#     benches/compare-monitor.sh v0.1.0            # or any commit
#     STLC_BENCH_MAX=1000000 benches/compare-monitor.sh HEAD~5
set -euo pipefail
cd "$(dirname "$0")/.."
rev=${1:?usage: benches/compare-monitor.sh REV}
base=${STLC_BASELINE_DIR:-${TMPDIR:-/tmp}/stlc-baseline-$(git rev-parse --short "$rev")}
if [ ! -x "$base/target/release/stlc" ]; then
    git worktree add --force --detach "$base" "$rev" >/dev/null
    (cd "$base" && CARGO_TARGET_DIR="$base/target" cargo build --release --quiet)
fi
STLC_BENCH_BASELINE="$base/target/release/stlc" cargo bench --bench monitor
