#!/usr/bin/env bash
# FMU check: builds `railsim fmu` of a scenario, validates it with fmpy (PyPI), simulates
# it, and compares all channels bit for bit (f64) with `railsim run` of the same
# scenario (its CSV prints every value with the shortest round-trip representation).
# Exit 0 only on a valid FMU and a bit-exact match. Needs `pip install fmpy`.
set -euo pipefail
cd "$(dirname "$0")/../.."
# Default: a preset scenario and one whose vehicle is a vehicle file written from scratch
# (the FMU carries a custom vehicle).
scenarios=("$@")
# S3 starts inside a curve: the FMU settles at fmi2ExitInitializationMode as `railsim run`
# does before its first step.
[ ${#scenarios[@]} -gt 0 ] || scenarios=(fixtures/scenarios/s2-manchester-t43.toml
  fixtures/scenarios/regional-coach-curve-fra6.toml fixtures/scenarios/s3-uicz-r600-cat2.toml)
out=target/fmu-test
mkdir -p "$out"
# `railsim fmu` builds the stripped release FMU library itself (profile fmu): the FMU
# checked is what a user gets in one command, against `railsim run` in the dev profile.
cargo build -q -p railsim-harness
for scenario in "${scenarios[@]}"; do
  echo "--- $scenario"
  ./target/debug/railsim fmu "$scenario" -o "$out/railsim.fmu"
  ./target/debug/railsim run "$scenario" --precision f64 --out "$out/native.csv" >/dev/null
  # The first 0.8 s of the run through fmpy (Python drives every step), all of it natively.
  python3 tests/fmu/check.py "$out/railsim.fmu" "$out/native.csv" "${FMU_STOP_TIME:-0.8}"
done
