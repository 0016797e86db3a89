#!/usr/bin/env bash
# The dashboard's browser test (ctest label `browser`): installs playwright-core from the npm
# registry with `npm ci` (the version pinned in package-lock.json; no browser is downloaded, the
# test drives Debian's chromium) into <build>/browser-test, once per lock-file change, then runs
# dashboard_test.mjs against the daemon of that build.
#   tests/browser/run_dashboard_test.sh BUILD_DIR SOURCE_DIR [--screenshot PATH]
set -euo pipefail
build="$(cd "$1" && pwd)"
source="$(cd "$2" && pwd)"
shift 2
here="$source/tests/browser"
work="$build/browser-test"
mkdir -p "$work"
if ! cmp -s "$here/package-lock.json" "$work/package-lock.json" || [ ! -d "$work/node_modules/playwright-core" ]; then
  cp "$here/package.json" "$here/package-lock.json" "$work/"
  (cd "$work" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --ignore-scripts --loglevel=error)
fi
# Beside its node_modules, so that `import "playwright-core"` resolves.
cp "$here/dashboard_test.mjs" "$work/"
exec node "$work/dashboard_test.mjs" --robotd "$build/daemon/robotd" \
  --build-map "$build/tools/build_sim_map/robotd-build-map" --source-dir "$source" "$@"
