#!/usr/bin/env bash
# Memcheck (valgrind) on the host: the C ABI program of tests/c (both precisions, every
# garbage-argument check) and `railsim run` of a fixture, each with zero errors.
# Issue 17, item 6: Model::evaluate_impl read the point count of a `None` damper
# characteristic (an uninitialised payload) in a clamp the optimiser hoisted above the
# `None` check: ~32 600 "conditional jump depends on uninitialised value" per run; the
# kernel now stores absent characteristics initialised (OptionalCharacteristic), so no
# suppression file is needed and any new report fails this script.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/valgrind
mkdir -p "$out"
command -v valgrind >/dev/null || { echo "valgrind not installed: bash scripts/setup.sh apt"; exit 1; }
cargo build -q -p railsim-ffi -p railsim-harness --lib --bins
gcc -std=c99 -Wall -Wextra -pedantic -Werror -O2 -g -Iffi/include tests/c/example.c \
  target/debug/librailsim_ffi.a -lpthread -ldl -lm -o "$out/example-host"
vg=(valgrind -q --error-exitcode=99 --track-origins=yes)
"${vg[@]}" "$out/example-host" >"$out/example.txt"
echo "memcheck: tests/c/example.c (f32 and f64 through the C ABI): 0 errors"
# The run that reproduced item 6 (f64, with the start equilibrium's Newton solve).
"${vg[@]}" ./target/debug/railsim run fixtures/scenarios/s2-manchester-t11.toml \
  --precision f64 --out "$out/s2-manchester-t11.csv" >/dev/null
echo "memcheck: railsim run s2-manchester-t11 (f64): 0 errors"
