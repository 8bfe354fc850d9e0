#!/usr/bin/env bash
# Installs every Debian package Vantage needs, and the extra packages named as arguments
# (scripts/fuzz.sh passes clang-14 and libfuzzer-14-dev; the normal build needs no
# clang). Idempotent: when all packages are present it does nothing (no apt-get update,
# no network).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libtbb-dev libeigen3-dev libboost-dev
  libsqlite3-dev libzstd-dev
  libpcl-dev libnanoflann-dev
  libceres-dev
  libopenvdb-dev libopenvdb-tools libpng-dev
  libembree-dev
  libproj-dev libpugixml-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev
  liboctomap-dev
  libopenmpi-dev openmpi-bin
  # ROS 1 for the real-robot bridge (ros/, issue 18). Debian builds rosbag's pluginlib for
  # ROS 2, whose headers need rcpputils, rcutils and ament_index_cpp too.
  ros-core-dev libroscpp-dev librosbag-dev libtf2-ros-dev libactionlib-dev
  libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libstd-srvs-dev libmove-base-msgs-dev
  libvisualization-msgs-dev libtf2-msgs-dev libpcl-conversions-dev
  pluginlib-dev librcpputils-dev librcutils-dev libament-index-cpp-dev
  python3-gencpp python3-genmsg  # the WiFi message's header (ros/msg/WifiScan.msg)
  libgtest-dev libgmock-dev libbenchmark-dev
  "$@"
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present" >&2
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
