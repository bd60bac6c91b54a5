#!/usr/bin/env bash
# Installs the Debian 12 packages omniguide needs to build and test, if any are missing.
# Idempotent and quiet when everything is there. Needs root (or sudo) only to install.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config clang-format
  libeigen3-dev libopencv-dev libopencv-contrib-dev libyaml-cpp-dev nlohmann-json3-dev
  libcli11-dev libfmt-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev ccache
  libceres-dev
  # The sanitizer build and the fuzz harnesses: Clang with libFuzzer's runtime.
  clang-14 libclang-rt-14-dev
  # The demo report's page test opens report.html in headless Chromium.
  chromium
  # The ROS 1 adapter (ros/): roscpp and the message packages, the master and the
  # command-line tools the integration test uses, rosbag for recording and replay.
  libroscpp-dev libtf2-ros-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libvisualization-msgs-dev libstd-msgs-dev libros-rosgraph-msgs-dev librosbag-storage-dev
  python3-rosmaster python3-rosparam python3-rostopic python3-rosbag
  # rosbag's bag.h includes pluginlib, which Debian 12 packages from ROS 2 (ros/CMakeLists.txt).
  pluginlib-dev libclass-loader-dev librcpputils-dev libament-index-cpp-dev
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
if [ "$(id -u)" -eq 0 ]; then
  sudo=()
elif command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
else
  echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done" >&2
