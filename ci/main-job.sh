#!/usr/bin/env bash
# The README's main job: build the FMU (glibc 2.17 baseline) as target/fmu/GearboxNVH.fmu and
# reproduce the seed benchmark table into target/benchmark.json (exit code 1 if a row fails).
set -euo pipefail
cd "$(dirname "$0")/.."
bash ci/setup-python.sh
bash ci/build-fmu.sh
target/release/gearbox-nvh benchmark --json target/benchmark.json
