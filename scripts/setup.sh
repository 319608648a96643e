#!/usr/bin/env bash
# Installs the tools railsim's optional checks need on a fresh Debian/Ubuntu machine, and
# nothing that is already there (safe to run again). `.ci/run` calls it as its first step,
# without the fuzz group (CI replays the fuzz corpus on stable: tests/tests/fuzz_corpus.rs).
#
#   bash scripts/setup.sh [GROUP...]        default: all groups
#
# Groups:
#   rust    rustup targets thumbv7em-none-eabihf, thumbv7m-none-eabi (Cortex-M4F/M3
#           firmware, tests/cortex-m/run.sh, tests/c/run.sh) and aarch64-unknown-linux-gnu
#           (tests/aarch64/run.sh); the rustfmt and clippy components
#   python  numpy, scipy (tests/spectrum_check.py) and fmpy (tests/fmu/run.sh), via pip
#   apt     qemu-system-arm; gcc, gcc-arm-none-eabi, libnewlib-arm-none-eabi (C ABI test);
#           gcc-aarch64-linux-gnu, libc6-dev-arm64-cross, qemu-user (aarch64 test);
#           valgrind (tests/valgrind/run.sh)
#   fuzz    the nightly toolchain and cargo-fuzz (fuzz/run.sh); skipped with a message
#           when nightly cannot be downloaded here, as fuzz/run.sh does
#
# The Rust toolchain itself (1.95 or newer, `rust-version` in Cargo.toml) comes from
# https://rustup.rs and is not installed by this script. apt runs as root, or through
# sudo when the script runs as another user.
set -euo pipefail
cd "$(dirname "$0")/.."

groups=("$@")
[ ${#groups[@]} -gt 0 ] || groups=(rust python apt fuzz)
for g in "${groups[@]}"; do
  case "$g" in
    rust|python|apt|fuzz) ;;
    *) echo "setup: unknown group '$g' (allowed: rust python apt fuzz)" >&2; exit 2 ;;
  esac
done
want() { local g; for g in "${groups[@]}"; do [ "$g" = "$1" ] && return 0; done; return 1; }

if want rust || want fuzz; then
  command -v rustup >/dev/null || {
    echo "setup: rustup not found: install Rust 1.95 or newer from https://rustup.rs first" >&2
    exit 1
  }
fi

if want rust; then
  need=$(sed -n 's/^rust-version = "\(.*\)"/\1/p' Cargo.toml)
  have=$(rustc --version 2>/dev/null | awk '{print $2}' || true)
  if [ -n "$need" ] && [ "$(printf '%s\n%s\n' "$need" "${have:-0}" | sort -V | head -n 1)" != "$need" ]; then
    echo "setup: rustc ${have:-missing} is older than rust-version $need (rustup update stable)" >&2
  fi
  rustup target add thumbv7em-none-eabihf thumbv7m-none-eabi aarch64-unknown-linux-gnu
  rustup component add rustfmt clippy 2>/dev/null || true
fi

if want python; then
  # pip leaves installed packages alone; the import check only saves its start-up.
  python3 -c 'import numpy, scipy' 2>/dev/null \
    || python3 -m pip install --quiet --disable-pip-version-check numpy scipy
  # fmpy validates and simulates the FMU (tests/fmu/run.sh).
  python3 -c 'import fmpy' 2>/dev/null \
    || python3 -m pip install --quiet --disable-pip-version-check fmpy
fi

if want apt; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  # QEMU system emulator for the Cortex-M4F / M3 images (tests/cortex-m/run.sh).
  if ! command -v qemu-system-arm >/dev/null; then
    ($SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends qemu-system-arm) >/dev/null
  fi
  # C compilers for the C ABI test (tests/c/run.sh): host gcc, arm-none-eabi-gcc + newlib.
  if ! command -v gcc >/dev/null || ! command -v arm-none-eabi-gcc >/dev/null \
    || [ ! -d /usr/lib/arm-none-eabi/newlib ]; then
    ($SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends \
      gcc gcc-arm-none-eabi libnewlib-arm-none-eabi) >/dev/null
  fi
  # aarch64 cross linker and user-mode emulator (tests/aarch64/run.sh).
  if ! command -v aarch64-linux-gnu-gcc >/dev/null || ! command -v qemu-aarch64 >/dev/null; then
    ($SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends \
      gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user) >/dev/null
  fi
  # Memcheck of the C ABI program and of railsim run (tests/valgrind/run.sh).
  if ! command -v valgrind >/dev/null; then
    ($SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends valgrind) >/dev/null
  fi
fi

if want fuzz; then
  # cargo-fuzz runs on nightly (fuzz/ is its own workspace). Without a nightly that can be
  # downloaded, fuzz/run.sh reports SKIPPED and exits 0; so does this step.
  if rustup toolchain list | grep '^nightly' >/dev/null \
    || rustup toolchain install nightly --profile minimal; then
    command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
  else
    echo "setup: no nightly toolchain and it cannot be installed here: fuzz/run.sh will skip"
  fi
fi

echo "setup: done (${groups[*]})"
