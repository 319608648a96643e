#!/usr/bin/env bash
# Bit-exactness on the MCU: builds the firmware smoke image for thumbv7em-none-eabihf,
# runs it on QEMU mps2-an386 (Cortex-M4F: f32 on the FPU, f64 in soft float), and
# compares its self-test hashes with the host's `railsim selftest`. Exit 0 only on a
# bit-exact match of every line. With `-icount shift=0` QEMU's clock counts instructions,
# so the image also reports instructions per vehicle step (a proxy for cycles).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build -q -p railsim-firmware-smoke --target thumbv7em-none-eabihf --release
cargo build -q -p railsim-harness
elf=target/thumbv7em-none-eabihf/release/railsim-smoke
out=$(timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -icount shift=0 \
  -semihosting-config enable=on,target=native -kernel "$elf" | tr -d '\r')
mcu=$(echo "$out" | grep '^selftest')
cost=$(echo "$out" | grep -E '^(cost|stack|size)' || true)
host=$(./target/debug/railsim selftest)
echo "--- Cortex-M4F (QEMU mps2-an386)"; echo "$mcu"
echo "--- host ($(uname -m))"; echo "$host"
if [ -n "$mcu" ] && [ "$mcu" == "$host" ]; then
  echo "bit-exact: MCU and host hashes match"
  echo "$cost"
else
  echo "MISMATCH between MCU and host"; exit 1
fi
