#!/usr/bin/env bash
# The host test suite's determinism checks on a second architecture: builds the harness
# and the golden test for aarch64-unknown-linux-gnu, runs them under
# qemu-user, and compares `railsim selftest` with the x86-64 host's. Exit 0 only if the
# aarch64 build reproduces the committed goldens (both precisions, every built-in
# scenario) and the self-test hashes bit for bit.
# Needs: rustup target aarch64-unknown-linux-gnu, apt gcc-aarch64-linux-gnu qemu-user.
set -euo pipefail
cd "$(dirname "$0")/../.."
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER=qemu-aarch64
export QEMU_LD_PREFIX=/usr/aarch64-linux-gnu
t=aarch64-unknown-linux-gnu
cargo build -q -p railsim-harness
cargo build -q -p railsim-harness --target $t
host=$(./target/debug/railsim selftest)
arm=$(qemu-aarch64 ./target/$t/debug/railsim selftest)
echo "--- host ($(uname -m))"; echo "$host"
echo "--- aarch64 (qemu-user)"; echo "$arm"
[ "$host" == "$arm" ] || { echo "MISMATCH: aarch64 self-test differs from the host"; exit 1; }
echo "bit-exact: aarch64 and host self-test hashes match"
cargo test -q --target $t -p railsim-tests --test golden
echo "aarch64: every golden (both precisions, every built-in scenario) reproduced under qemu-user"
