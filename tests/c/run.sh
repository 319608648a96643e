#!/usr/bin/env bash
# The C ABI from C: builds the railsim-ffi static library for the host and for the
# Cortex-M4F, links the same C99 program (tests/c/example.c) against each with gcc and
# arm-none-eabi-gcc, runs it natively and on QEMU mps2-an386, and compares the printed
# hashes with the Rust run of the same scenario on the kernel directly. Exit 0 only if
# all three agree bit for bit and both C programs passed their robustness checks.
# Also checks ffi/include/railsim.h for drift when cbindgen (>= 0.28) is on PATH.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/c-test
mkdir -p "$out"

if command -v cbindgen >/dev/null && cbindgen --version | awk '{split($2,v,"."); exit !(v[1]>0 || v[2]>=28)}'; then
  cbindgen -q --config ffi/cbindgen.toml --crate railsim-ffi -o "$out/railsim.h"
  if ! diff -u ffi/include/railsim.h "$out/railsim.h"; then
    echo "ffi/include/railsim.h is stale: cbindgen --config ffi/cbindgen.toml --crate railsim-ffi -o ffi/include/railsim.h"
    exit 1
  fi
  echo "header: ffi/include/railsim.h matches cbindgen"
else
  echo "header: cbindgen >= 0.28 not on PATH, drift check skipped"
fi

# Host: the debug profile is optimised (workspace Cargo.toml); std needs these system libs.
# Built with the harness (and its reference example) in one resolution, so the kernel is
# the one every other step and `cargo test --workspace` build, not a second copy.
cargo build -q -p railsim-ffi -p railsim-harness --examples --lib --bins
gcc -std=c99 -Wall -Wextra -pedantic -Werror -O2 -Iffi/include tests/c/example.c \
  target/debug/librailsim_ffi.a -lpthread -ldl -lm -o "$out/example-host"
host=$("$out/example-host")

# A vehicle written from scratch (fixtures/vehicles/regional-coach.toml) reaches a rig
# through its scenario's blob: the C ABI run of the blob hashes like `railsim run`.
gcc -std=c99 -Wall -Wextra -pedantic -Werror -O2 -Iffi/include tests/c/blob_run.c \
  target/debug/librailsim_ffi.a -lpthread -ldl -lm -o "$out/blob_run"
# S3 starts inside a 600 m curve: the C program's railsim_settle reproduces `railsim run`'s
# start equilibrium (a run without it would start with a transient and another hash).
for sc in fixtures/scenarios/regional-coach-curve-fra6.toml fixtures/scenarios/s3-uicz-r600-cat2.toml; do
  ./target/debug/railsim blob "$sc" -o "$out/sc.blob" >/dev/null
  read -r want speed steps every < <(./target/debug/railsim run "$sc" --precision f64 --json |
    python3 -c 'import json,sys; d=json.load(sys.stdin); s=d["summary"]; print(s["hash"], repr(d["speed_m_s"]), s["steps"], d["output_every"])')
  got=$("$out/blob_run" "$out/sc.blob" "$speed" "$steps" "$every")
  echo "$(basename "$sc" .toml) through its blob: C ABI $got, railsim run hash $want"
  [ "$got" == "hash $want" ] || { echo "MISMATCH: $sc through the blob and the C ABI vs railsim run"; exit 1; }
done

# Cortex-M4F: hard-float ABI for the FPU (a mismatch with the Rust library is a link error).
cargo rustc -q -p railsim-ffi --target thumbv7em-none-eabihf --release --crate-type staticlib
arm-none-eabi-gcc -std=c99 -Wall -Wextra -Werror -O2 -mcpu=cortex-m4 -mthumb -mfloat-abi=hard \
  -mfpu=fpv4-sp-d16 --specs=rdimon.specs -Iffi/include -T tests/c/m4f/link.ld \
  tests/c/example.c tests/c/m4f/startup.c target/thumbv7em-none-eabihf/release/librailsim_ffi.a \
  -lm -Wl,--gc-sections -Wl,--no-warn-execstack -o "$out/example-m4f.elf"
mcu=$(timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic \
  -semihosting-config enable=on,target=native -kernel "$out/example-m4f.elf" | tr -d '\r')

rust=$(./target/debug/examples/reference)

echo "--- C on the host ($(uname -m), gcc)"; echo "$host"
echo "--- C on the Cortex-M4F (QEMU mps2-an386, arm-none-eabi-gcc)"; echo "$mcu"
echo "--- Rust, kernel directly (host)"; echo "$rust"
h=$(echo "$host" | grep '^hash'); m=$(echo "$mcu" | grep '^hash' || true)
ok=1
echo "$host" | grep -q '^robustness ok$' || { echo "host C robustness checks failed"; ok=0; }
echo "$mcu" | grep -q '^robustness ok$' || { echo "MCU C robustness checks failed"; ok=0; }
[ "$h" == "$rust" ] || { echo "MISMATCH: host C vs Rust"; ok=0; }
[ "$m" == "$rust" ] || { echo "MISMATCH: MCU C vs Rust"; ok=0; }
[ "$ok" = 1 ] || exit 1
echo "bit-exact: C host, C Cortex-M4F and Rust agree"
echo "$rust"
