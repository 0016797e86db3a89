#!/usr/bin/env bash
# Builds the `fuzz` preset (clang, libFuzzer + ASan + UBSan) and runs every fuzzer of fuzz/ on its
# seed corpus (fuzz/corpus/<name>/) for a bounded time; fails on any crash, leak, timeout or
# out-of-memory. Usage: scripts/fuzz.sh [seconds per fuzzer, default 10] [name ...]
# New inputs the fuzzers find go to build/fuzz/corpus/<name>/ (not into the repo); a crashing input
# is written to build/fuzz/artifacts/<name>/ and the script names it. ROBOTD_FUZZ_PARALLEL=2 runs
# two fuzzers at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-10}"
shift || true
export CMAKE_C_COMPILER_LAUNCHER="${CMAKE_C_COMPILER_LAUNCHER:-$(command -v ccache || true)}"
export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-$(command -v ccache || true)}"
cmake --preset fuzz >/dev/null
cmake --build build/fuzz -j"${ROBOTD_FUZZ_JOBS:-2}" --target robotd_fuzzers
names=("$@")
if ((${#names[@]} == 0)); then
  for dir in fuzz/corpus/*/; do names+=("$(basename "$dir")"); done
fi
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# One fuzzer: its summary line on stdout; exit status 1 on a finding.
run_one() {
  local name="$1"
  local fuzzer="build/fuzz/fuzz/${name}_fuzzer"
  local work="build/fuzz/corpus/$name"
  local artifacts="build/fuzz/artifacts/$name"
  mkdir -p "$work" "$artifacts"
  local start
  start=$(date +%s)
  # -timeout: one input over 25 s is a hang (a world file with photographs takes seconds under
  # ASan on a loaded machine); -rss_limit_mb: a parser that allocates what the file says without
  # checking it against the file's size fails here.
  if "$fuzzer" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "$work" "fuzz/corpus/$name" \
      >"build/fuzz/$name.log" 2>&1; then
    local runs
    runs=$(grep -oE '^stat::number_of_executed_units: *[0-9]+' "build/fuzz/$name.log" | grep -oE '[0-9]+$' || echo "?")
    echo "fuzz: $name: ok ($runs inputs in $(( $(date +%s) - start )) s, corpus $(ls "$work" | wc -l) found + $(ls "fuzz/corpus/$name" | wc -l) seeds)"
  else
    echo "fuzz: $name: FAILED (log build/fuzz/$name.log; input in $artifacts/)" >&2
    # What a CI log needs to reproduce the finding without the machine: the report with its stack,
    # and the input itself (base64; decode it into a file and run the fuzzer on that file).
    sed -n '/ERROR: \|runtime error/,/Test unit written/p' "build/fuzz/$name.log" | head -60 >&2 || true
    local crash
    crash=$(ls -t "$artifacts"/* 2>/dev/null | head -1 || true)
    if [ -n "$crash" ] && (($(stat -c %s "$crash") <= 16384)); then
      echo "fuzz: $name: the input, base64 ($(stat -c %s "$crash") bytes):" >&2
      base64 -w 0 "$crash" >&2
      echo >&2
    fi
    return 1
  fi
}
# ROBOTD_FUZZ_PARALLEL fuzzers at a time (default 1: long runs share the machine politely; CI on
# its own 2 cores may run 2).
parallel="${ROBOTD_FUZZ_PARALLEL:-1}"
for name in "${names[@]}"; do
  rm -f "build/fuzz/$name.status"
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || true; done
  ( if run_one "$name"; then echo 0 >"build/fuzz/$name.status"; else echo 1 >"build/fuzz/$name.status"; fi ) &
done
wait
failed=()
for name in "${names[@]}"; do
  [ "$(cat "build/fuzz/$name.status" 2>/dev/null)" = 0 ] || failed+=("$name")
done
if ((${#failed[@]} > 0)); then
  echo "fuzz: failed: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: all ${#names[@]} fuzzers ran ${seconds} s each without a finding"
