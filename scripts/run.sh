#!/usr/bin/env bash
# Builds everything and runs the service with its demo: `vsl demo` starts the REST API and the
# workers on ./vsl.db (http://127.0.0.1:8080), submits a small drained triaxial test through the
# API, prints its q-eps1 curve and keeps serving until Ctrl-C. Extra arguments go to `vsl demo`
# (e.g. --port 8081, --workers 2, --db PATH).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec ./build/vsl demo "$@"
