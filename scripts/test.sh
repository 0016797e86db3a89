#!/usr/bin/env bash
# Installs dependencies, builds and runs the whole test suite: the optimized build, then the
# AddressSanitizer+UBSan build, then the threaded parts under ThreadSanitizer.
# Exits non-zero when any test fails. ROBOTD_TEST_PRESETS="release" limits the runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
presets="${ROBOTD_TEST_PRESETS:-release asan tsan}"
for preset in $presets; do
  echo "=== $preset: build ===" >&2
  scripts/build.sh "$preset"
  echo "=== $preset: test ===" >&2
  ctest --preset "$preset"
done
