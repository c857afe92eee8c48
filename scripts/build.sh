#!/bin/sh
# Configures (once) and builds gst-mocap in ./build. Used by demo.sh and test.sh.
set -eu
cd "$(dirname "$0")/.."
if [ ! -f build/build.ninja ]; then
  meson setup build --buildtype=release
fi
meson compile -C build
