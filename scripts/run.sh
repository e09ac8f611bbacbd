#!/usr/bin/env bash
# The main job on a fresh machine: installs packages, builds the Release preset and runs a
# demonstration. (Until the forest-flight simulator lands this solves and prints a boundary
# value problem.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
exec build/release/apps/canopy/canopy bvp --from "0,0" --to "3,1,1,0" --vmax 5 --amax 3 --rho 10
