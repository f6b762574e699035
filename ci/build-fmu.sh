#!/usr/bin/env bash
# Build the FMU's shared library against the glibc 2.17 baseline with cargo-zigbuild (zig from
# the `ziglang` PyPI package in .venv, see ci/setup-python.sh) and package the default model as
# target/fmu/GearboxNVH.fmu (crates/gearbox-nvh-cli/tests/fmi_glibc.rs checks it). Honours CARGO_TARGET_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
target_dir="${CARGO_TARGET_DIR:-target}"
# cargo-zigbuild runs `python -m ziglang` when no `zig` is on PATH.
cargo zigbuild --release -p gearbox-nvh-fmu --lib --target x86_64-unknown-linux-gnu.2.17
cargo build --release --bin gearbox-nvh
"$target_dir/release/gearbox-nvh" package \
  --library "$target_dir/x86_64-unknown-linux-gnu/release/libgearbox_nvh_fmu.so" \
  -o target/fmu/GearboxNVH.fmu
