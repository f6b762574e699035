#!/usr/bin/env bash
# The README's test command: install what the tests need (ci/setup.sh), then run every test,
# with CI=true so that a missing Python master or FMU fails instead of being skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
bash ci/setup.sh
CI=true cargo test --release
