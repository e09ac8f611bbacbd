#!/usr/bin/env bash
# The whole test suite on a fresh machine (what CI runs): installs packages, builds the Release
# and the sanitizer (clang, ASan + UBSan) presets, runs every test in Release and all but the
# heavy ones under the sanitizers (ctest prints a summary for each), then runs every libFuzzer
# target briefly on its seed corpus (scripts/fuzz.sh, which reuses the asan tree: its libraries
# carry the fuzzer coverage too; fails on any finding). docs/architecture.md, "Build and tests".
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
ctest --preset release
bash scripts/build.sh asan
ctest --preset asan
bash scripts/fuzz.sh 5
