#!/usr/bin/env bash
# The host's determinism checks on a second architecture: builds `railsim` for
# aarch64-unknown-linux-gnu, runs it under qemu-user, compares `railsim selftest` with the
# x86-64 host's, and runs `railsim golden check` (the command CI runs on the host). Exit 0
# only if the aarch64 build reproduces the self-test hashes and every committed golden
# (both precisions, every built-in scenario) bit for bit.
#
# Usage: tests/aarch64/run.sh [all|selftest|goldens] (default all). `selftest` builds both
# binaries and compares the self-tests; `goldens` runs the golden check with the binary
# `selftest` built. CI runs the goldens in the background while later steps build (under
# qemu-user they take about two minutes of both cores, and those steps leave cores idle).
# Needs: rustup target aarch64-unknown-linux-gnu, apt gcc-aarch64-linux-gnu qemu-user.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER=qemu-aarch64
export QEMU_LD_PREFIX=/usr/aarch64-linux-gnu
t=aarch64-unknown-linux-gnu
what=${1:-all}
case "$what" in all|selftest|goldens) ;; *) echo "usage: $0 [all|selftest|goldens]"; exit 2;; esac
if [ "$what" != goldens ]; then
  cargo build -q -p railsim-harness
  # No debug info at all for the cross build (not even line tables): it only runs.
  CARGO_PROFILE_DEV_DEBUG=0 cargo build -q -p railsim-harness --target $t
  host=$(./target/debug/railsim selftest)
  arm=$(qemu-aarch64 ./target/$t/debug/railsim selftest)
  echo "--- host ($(uname -m))"; echo "$host"
  echo "--- aarch64 (qemu-user)"; echo "$arm"
  [ "$host" == "$arm" ] || { echo "MISMATCH: aarch64 self-test differs from the host"; exit 1; }
  echo "bit-exact: aarch64 and host self-test hashes match"
fi
if [ "$what" != selftest ]; then
  [ -x ./target/$t/debug/railsim ] || { echo "no aarch64 railsim: run $0 selftest first"; exit 1; }
  # The same check CI runs on the host, by the aarch64 binary: every golden, both precisions.
  CI=true qemu-aarch64 ./target/$t/debug/railsim golden check | tail -n 3
  echo "aarch64: every golden (both precisions, every built-in scenario) reproduced under qemu-user"
fi
