#!/usr/bin/env bash
# A fuzzing campaign: every target for SECONDS (default 600) of libFuzzer, JOBS at a time (default 1),
# from the seeded corpora (fuzz/seed-corpora.sh first). Each target's log goes to fuzz/logs/TARGET.log; a
# crash is kept under fuzz/artifacts/TARGET/. Prints one line per target: executions, coverage, corpus,
# crashes. Needs the nightly toolchain and `cargo install cargo-fuzz`.
# Usage: fuzz/campaign.sh [SECONDS] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-600}"
jobs="${2:-1}"
mkdir -p fuzz/logs
# Built once, then run as built: sources edited during a campaign do not change what it fuzzes.
cargo +nightly fuzz build --release >/dev/null
targets=$(cargo +nightly fuzz list)
bin="fuzz/target/$(rustc -vV | sed -n 's/^host: //p')/release"
run() {
  mkdir -p "fuzz/artifacts/$1" "fuzz/corpus/$1"
  "$bin/$1" -artifact_prefix="fuzz/artifacts/$1/" -max_total_time="$secs" -rss_limit_mb=4096 -timeout=10 \
    -print_final_stats=1 "fuzz/corpus/$1" >"fuzz/logs/$1.log" 2>&1 || true
}
export -f run
export secs bin
printf '%s\n' $targets | xargs -P "$jobs" -I{} bash -c 'run {}'
printf '%-14s %12s %10s %8s %8s %8s\n' target executions exec/s cov ft crashes
for t in $targets; do
  log="fuzz/logs/$t.log"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  crashes=$(find "fuzz/artifacts/$t" -type f 2>/dev/null | wc -l)
  printf '%-14s %12s %10s %8s %8s %8s\n' "$t" "$execs" "$rate" "$cov" "$ft" "$crashes"
done
