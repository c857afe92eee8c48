#!/bin/sh
# The whole test suite: installs what is missing, builds, and runs every test.
# Extra arguments go to `meson test` (e.g. --suite gst, or a test name).
set -eu
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
meson test -C build --print-errorlogs --num-processes 2 "$@"
