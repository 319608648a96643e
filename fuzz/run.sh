#!/usr/bin/env bash
# Runs every cargo-fuzz target for a bounded time on the committed corpus and prints the
# executions (README "Hardening"). Usage: fuzz/run.sh [SECONDS_PER_TARGET] (default 40).
# Installs the nightly toolchain and cargo-fuzz if they are missing. New inputs go to a
# scratch corpus under fuzz/target (fuzz/corpus/ is only read); a crash fails the script
# and leaves its input in fuzz/artifacts/TARGET/.
set -euo pipefail
cd "$(dirname "$0")"
# Its own target directory (the sanitizer/nightly builds share nothing with the host build;
# .cargo/config.toml would otherwise put them in ../target).
export CARGO_TARGET_DIR="$PWD/target"
secs="${1:-40}"
if ! rustup toolchain list | grep -q '^nightly'; then
  # A machine without registry-external downloads cannot fetch a toolchain: say so loudly
  # rather than fail the whole CI on the environment.
  rustup toolchain install nightly --profile minimal || {
    echo "fuzz: SKIPPED: no nightly toolchain and it cannot be installed here"; exit 0; }
fi
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
# -s none: the kernel and harness are safe Rust (bounds checks are on anyway), and ASan
# doubles the build; -a: overflow checks and debug assertions; 16 codegen units: build time.
flags=(-O -a -s none --codegen-units 16)
t0=$(date +%s)
cargo +nightly fuzz build "${flags[@]}"
echo "fuzz build: $(( $(date +%s) - t0 )) s"
targets=(scenario blob step snapshot)
# One libFuzzer process per core at a time (each is single-threaded): the four targets
# take two rounds of SECONDS on a 2-core machine instead of four.
jobs=$(nproc 2>/dev/null || echo 1)
run_target() {
  local t=$1 scratch="target/corpus-run/$1" log="target/fuzz-$1.log"
  rm -rf "$scratch" && mkdir -p "$scratch"
  cargo +nightly fuzz run "${flags[@]}" "$t" "$scratch" "corpus/$t" -- \
    -max_total_time="$secs" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1 >"$log" 2>&1
}
declare -A pid_of
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  run_target "$t" &
  pid_of[$t]=$!
done
total=0; failed=0
for t in "${targets[@]}"; do
  log="target/fuzz-$t.log"
  if ! wait "${pid_of[$t]}"; then
    tail -n 40 "$log"
    echo "FAIL: fuzz target $t (input in fuzz/artifacts/$t/)"
    failed=1
    continue
  fi
  n=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  echo "fuzz $t: ${n:-?} executions in ${secs} s, no crash"
  total=$(( total + ${n:-0} ))
done
[ "$failed" = 0 ] || exit 1
echo "fuzz: $total executions, $(( $(date +%s) - t0 )) s (build + runs)"
