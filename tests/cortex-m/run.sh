#!/usr/bin/env bash
# Bit-exactness on microcontrollers: builds the firmware smoke image for
#   thumbv7em-none-eabihf → QEMU mps2-an386 (Cortex-M4F: f32 on the FPU, f64 in software)
#   thumbv7m-none-eabi    → QEMU mps2-an385 (Cortex-M3: no FPU, f32 and f64 in software)
# and compares each image's self-test hashes (track stream, full vehicle, reduced lateral
# model; f32 and f64) with the host's `railsim selftest`. Exit 0 only on a bit-exact match
# of every line on both cores. With `-icount shift=0` QEMU's clock counts instructions,
# so the images also report instructions per step (a proxy for cycles), stack use and
# sizes; those are printed on the last lines.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build -q -p railsim-harness
host=$(./target/debug/railsim selftest)
echo "--- host ($(uname -m))"; echo "$host"
fail=0
report=""
for cfg in "thumbv7em-none-eabihf mps2-an386 cortex-m4 Cortex-M4F" \
           "thumbv7m-none-eabi mps2-an385 cortex-m3 Cortex-M3"; do
  set -- $cfg
  target=$1 machine=$2 cpu=$3 name=$4
  cargo build -q --manifest-path firmware/smoke/Cargo.toml --target "$target" --release
  elf=target/$target/release/railsim-smoke
  out=$(timeout 600 qemu-system-arm -M "$machine" -cpu "$cpu" -nographic -icount shift=0 \
    -semihosting-config enable=on,target=native -kernel "$elf" | tr -d '\r')
  mcu=$(echo "$out" | grep '^selftest' || true)
  echo "--- $name (QEMU $machine)"; echo "$mcu"
  if [ -n "$mcu" ] && [ "$mcu" == "$host" ]; then
    echo "bit-exact: $name and host hashes match"
  else
    echo "MISMATCH between $name and host"; fail=1
  fi
  sizes=$(size "$elf" 2>/dev/null | tail -1 | awk '{printf "flash (text+data) %d B, static RAM (data+bss) %d B", $1+$2, $2+$3}' || true)
  report+=$'\n'"--- $name: $sizes"$'\n'"$(echo "$out" | grep -E '^(cost|stack|size)' || true)"
done
echo "$report"
exit $fail
