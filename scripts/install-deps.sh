#!/bin/sh
# Installs the Debian 12 packages gst-mocap needs to build, test and run, if they are missing.
# Uses sudo when not run as root. Safe to run again: it installs only what is missing.
set -eu

PACKAGES="
  build-essential pkg-config meson ninja-build
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev
  gstreamer1.0-tools gstreamer1.0-plugins-base gstreamer1.0-plugins-good
  gstreamer1.0-libav gstreamer1.0-opencv
  libopencv-dev libglm-dev libosmesa6-dev nlohmann-json3-dev check
  python3-gi gir1.2-gstreamer-1.0 gir1.2-gst-plugins-base-1.0
"

missing=""
for p in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  echo "install-deps: all packages are installed"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  SUDO=""
elif command -v sudo >/dev/null 2>&1; then
  SUDO="sudo"
else
  echo "install-deps: these packages are missing and I am not root (and there is no sudo):" >&2
  echo "  $missing" >&2
  echo "install them with: apt-get install$missing" >&2
  exit 1
fi

echo "install-deps: installing$missing"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
# shellcheck disable=SC2086
$SUDO apt-get install -y -q --no-install-recommends $missing
