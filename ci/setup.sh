#!/usr/bin/env bash
# Install everything the full test suite needs, skipping what is already there:
# Debian packages (libclang for the `fmi` importer's bindgen, objdump), the Python masters in
# .venv (ci/setup-python.sh) and the glibc-2.17 FMU target/fmu/GearboxNVH.fmu (ci/build-fmu.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
need=()
for pkg in libclang-dev binutils; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
python3 -c "import venv, ensurepip" 2>/dev/null || need+=(python3-venv)
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
  else
    echo "ci/setup.sh: please install the Debian packages: ${need[*]}" >&2
    exit 1
  fi
fi
bash ci/setup-python.sh
bash ci/build-fmu.sh
