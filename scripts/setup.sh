#!/usr/bin/env bash
# Installs every Debian package ropetrack needs to build, test and run. Idempotent.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libopencv-dev libceres-dev
  libbullet-dev libbullet-extras-dev dpkg-dev
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev libjchart2d-java
  libyaml-cpp-dev libcli11-dev catch2 libzstd-dev
  libopenni2-dev libfreenect-dev libusb-1.0-0-dev systemd
  default-jdk-headless python3 python3-venv
  clang libclang-rt-14-dev clang-format
  iproute2 util-linux valgrind procps time libfaketime
  help2man xvfb xauth default-jre gnuplot-nox
)
$SUDO apt-get update -qq   # always first: the package lists of a new machine may be stale
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
# The LCM Python bindings for the Python client example and its test: Debian has none, and its
# python3 refuses a system-wide pip (PEP 668), so they go into a private venv of Debian's own
# python3 (build/venv; the tests and the README use build/venv/bin/python3). The venv sees Debian's
# own packages too (--system-site-packages), so python3-matplotlib serves the example's --plot.
VENV="$(cd "$(dirname "$0")/.." && pwd)/build/venv"
if ! "$VENV/bin/python3" -c 'import lcm' 2>/dev/null; then
  rm -rf "$VENV"
  /usr/bin/python3 -m venv --system-site-packages "$VENV"
  "$VENV/bin/python3" -m pip install --quiet --disable-pip-version-check 'lcm==1.5.3'
fi
echo "setup: all ${#PACKAGES[@]} packages installed, and PyPI lcm in $VENV"
