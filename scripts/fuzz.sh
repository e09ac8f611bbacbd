#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ in the asan preset's tree (build/asan: clang, libraries
# instrumented with ASan + UBSan + libFuzzer coverage, the same tree that runs the sanitizer
# tests, so scripts/test.sh compiles the libraries twice, not three times) and runs each target
# for SECONDS on a scratch copy of its seed corpus (fuzz/corpus/<target>/). Fails when any
# target finds a crash, a leak, undefined behaviour, a timeout or an out-of-memory input; the
# reproducer is kept in <build>/artifacts/<target>/. Needs no standard input.
#   scripts/fuzz.sh [SECONDS_PER_TARGET (default 10)] [TARGET ...]
# Environment: CANOPY_FUZZ_BUILD_DIR (default build/asan), CANOPY_FUZZ_JOBS (build jobs, 2).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-10}"
shift || true
build="${CANOPY_FUZZ_BUILD_DIR:-$root/build/asan}"
jobs="${CANOPY_FUZZ_JOBS:-2}"

if ! [[ "$seconds" =~ ^[0-9]+$ ]]; then
  echo "fuzz.sh: SECONDS_PER_TARGET must be a whole number, got '$seconds'" >&2
  exit 2
fi
for tool in clang clang++ cmake ninja; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool not found (scripts/setup.sh installs it)" >&2; exit 2; }
done

# Only the fuzz targets (and the libraries below them) are built here; scripts/build.sh asan
# builds the same tree's tests.
(cd "$root" && cmake --preset asan -B "$build" >/dev/null)
cmake --build "$build" --target canopy_fuzzers -- -j"$jobs"

if [[ $# -gt 0 ]]; then
  targets=("$@")
else
  targets=()
  for src in "$root"/fuzz/*_fuzz.cpp; do targets+=("$(basename "$src" .cpp)"); done
fi

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
for t in "${targets[@]}"; do
  name="${t%_fuzz}"
  seeds="$root/fuzz/corpus/$name"
  work="$build/corpus/$name"
  artifacts="$build/artifacts/$t"
  rm -rf "$work"
  mkdir -p "$work" "$artifacts"
  [[ -d "$seeds" ]] && cp -r "$seeds"/. "$work"/
  log="$build/logs/$t.log"
  mkdir -p "$(dirname "$log")"
  echo "== $t: ${seconds}s on $(ls "$work" | wc -l) seeds"
  if "$build/fuzz/$t" "$work" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/" </dev/null >"$log" 2>&1; then
    grep -E '^#[0-9]+.*(DONE|pulse)' "$log" | tail -n 1 || true
    grep -E 'stat::number_of_executed_units' "$log" || true
  else
    echo "!! $t FAILED; log: $log; reproducers:" >&2
    ls "$artifacts" >&2 || true
    grep -E 'ERROR|SUMMARY|runtime error|property violated|deadly signal|timeout|out-of-memory' "$log" | head -n 20 >&2 || true
    failed+=("$t")
  fi
done

if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz.sh: ${#failed[@]} target(s) failed: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz.sh: ${#targets[@]} target(s) ran ${seconds}s each without a finding"
