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

# The kernel's fast-math feature (VSQRT.F32, micromath exp) on the Cortex-M4F: the image
# checks VSQRT against libm's sqrtf bit for bit (it fails itself on a difference), and its
# hashes must equal the host kernel's built with the same feature (the host's sqrtf is
# libm's: correctly rounded like VSQRT). Its costs are printed beside the libm image's.
target=thumbv7em-none-eabihf
cargo build -q --manifest-path firmware/smoke/Cargo.toml --target $target --release --features fast-math
elf=target/$target/release/railsim-smoke
host_fast=$(cargo run -q -p railsim-kernel --example selftest --features fast-math)
out=$(timeout 600 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -icount shift=0 \
  -semihosting-config enable=on,target=native -kernel "$elf" | tr -d '\r')
mcu=$(echo "$out" | grep '^selftest' || true)
echo "--- Cortex-M4F fast-math (QEMU mps2-an386) against the host kernel with fast-math"; echo "$mcu"
if [ -n "$mcu" ] && [ "$mcu" == "$host_fast" ] && echo "$out" | grep -q '^vsqrt .* 0 differ'; then
  echo "bit-exact: Cortex-M4F fast-math and host fast-math hashes match; $(echo "$out" | grep '^vsqrt')"
else
  echo "MISMATCH between the Cortex-M4F fast-math image and the host"; echo "$host_fast"; fail=1
fi
report+=$'\n'"--- Cortex-M4F fast-math"$'\n'"$(echo "$out" | grep -E '^(cost|math)' || true)"
echo "$report"
exit $fail
