#!/usr/bin/env bash
# Builds everything and runs the main job: a small demo drained triaxial test printing its curve.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec ./build/vsl demo "$@"
