#!/usr/bin/env bash
# Installs the web page's npm packages (web/: Chart.js, served; tests/web/: playwright-core, the
# end-to-end test's driver) with `npm ci` from the committed lock files, only when node_modules
# is missing or older than its lock file, and copies what the page loads into web/vendor/ (the
# service serves web/, so nothing is fetched from the internet when the page runs).
set -euo pipefail
cd "$(dirname "$0")/.."

# npm ci when the lock file changed since the last install (a stamp holds the lock's hash).
install_locked() {
    local dir=$1 stamp=$1/node_modules/.vsl-lock-sha256 want
    want=$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)
    if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then return 0; fi
    echo "build_web: npm ci in $dir"
    (cd "$dir" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
    echo "$want" > "$stamp"
}

install_locked web
install_locked tests/web
install_locked tests/service/openapi # redocly, the OpenAPI document's lint (ctest service:openapi_lint)
mkdir -p web/vendor
cp -u web/node_modules/chart.js/dist/chart.umd.min.js web/vendor/chart.umd.min.js
cp -u web/node_modules/chart.js/LICENSE.md web/vendor/chart.js.LICENSE.md
