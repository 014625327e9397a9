#!/usr/bin/env bash
# Builds everything and runs the whole test suite. VSL_LONG=1 also runs the long physics tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build
if [ "${VSL_LONG:-0}" = "1" ]; then
    ctest --output-on-failure -j2
else
    ctest --output-on-failure -j2 -LE long
fi
