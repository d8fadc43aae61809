#!/usr/bin/env bash
# Installs the Debian 12 packages this package needs, only those that are missing.
# Runs as root (or with sudo available); `apt-get update` runs once, only if something is missing.
#   install_deps.sh [PACKAGE ...]   also the packages given (e.g. run_fuzz.sh's clang toolchain)
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libnlopt-cxx-dev libnlopt-dev nlohmann-json3-dev
  libgtest-dev python3-numpy
  libpcl-dev libyaml-cpp-dev
  # ROS 1 from Debian (no catkin): the node, its messages, tf2, diagnostics, rostest
  ros-core-dev libroscpp-dev libtf2-ros-dev tf2-tools rosout
  libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libvisualization-msgs-dev
  libros-rosgraph-msgs-dev libstd-msgs-dev
  libdiagnostic-updater-dev libdiagnostic-msgs-dev
  python3-rostest python3-roslaunch python3-rospy python3-geometry-msgs python3-sensor-msgs
  python3-tf2-ros
  # the protocol analysis (issue 5), under Debian's /usr/bin/python3
  python3-scipy python3-matplotlib python3-statsmodels python3-pandas
  "$@"
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} Debian packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
