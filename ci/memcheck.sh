#!/usr/bin/env bash
# Memory-safety run of the FMU's C boundary: the C API test suites of crates/gearbox-nvh-fmu
# (fmi_api: every export, the illegal-call matrix, bad values, null pointers, states;
# fmi_state_methods; fmi_process: threads, instantiate/free cycles, reload) under valgrind
# memcheck. Fails on any memcheck error or definitely lost block. Child processes the tests
# start are not traced. Takes about ten minutes here; the result is kept in bench/MEMCHECK.md.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "memcheck: valgrind is not installed" >&2; exit 2; }
build=$(cargo test --release -p gearbox-nvh-fmu --no-run 2>&1)
status=0
for t in fmi_api fmi_state_methods fmi_process; do
  bin=$(printf '%s\n' "$build" | grep -o "target/release/deps/${t}-[0-9a-f]*" | head -1)
  [ -n "$bin" ] || { echo "memcheck: no test binary for $t" >&2; exit 2; }
  echo "== $t ($bin)"
  if valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
      "$bin" --test-threads=1; then
    echo "== $t: no memcheck error"
  else
    echo "== $t: FAILED (exit $?)"; status=1
  fi
done
exit $status
