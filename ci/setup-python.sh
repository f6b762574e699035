#!/usr/bin/env bash
# Create .venv at the repository root with the Python masters the FMU tests drive (fmpy,
# libcosimpy, fmu-manipulation-toolbox, pytest, numpy, scipy) and the glibc-2.17 toolchain for
# the FMU library (ziglang + cargo-zigbuild). Needs python3 with venv (Debian: python3-venv).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r ci/requirements-python.txt
.venv/bin/python -c "import fmpy, libcosimpy, fmu_manipulation_toolbox, pytest, numpy, scipy, matplotlib, ziglang; print('python masters ready')"
