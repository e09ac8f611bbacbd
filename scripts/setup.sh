#!/usr/bin/env bash
# Installs every Debian package canopy needs to build, test, benchmark and plot.
# Idempotent: safe to run again; it only installs what is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libtbb-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libspdlog-dev libfmt-dev
  libpng-dev libbz2-dev liblz4-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  python3 python3-matplotlib python3-numpy
  python3-dev python3-pytest pybind11-dev
  clang libclang-rt-14-dev
  # the ROS 1 node (ros/): roscpp and the message headers; roscore, roslaunch and rosbag for its
  # test and for replaying bags
  libroscpp-dev libstd-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libtrajectory-msgs-dev
  libvisualization-msgs-dev python3-roslaunch rosout python3-rosbag
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" </dev/null
