#!/usr/bin/env bash
# Build the FMU's shared library against the glibc 2.17 baseline with cargo-zigbuild (zig from
# the `ziglang` PyPI package in .venv, see ci/setup-python.sh) and package the default model
# as target/fmu/GearboxNVH.fmu. Run from anywhere; needs .venv (cargo-zigbuild, ziglang).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
# cargo-zigbuild finds zig through `python -m ziglang` when no `zig` is on PATH.
cargo zigbuild --release --lib --target x86_64-unknown-linux-gnu.2.17
cargo build --release --bin gearbox-nvh
target/release/gearbox-nvh package \
  --library target/x86_64-unknown-linux-gnu/release/libgearbox_nvh.so \
  -o target/fmu/GearboxNVH.fmu
