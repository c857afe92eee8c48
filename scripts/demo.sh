#!/bin/sh
# The main job on the bundled defaults: installs what is missing, builds, and runs the demo
# pipeline (pipelines/foundation-demo.sh) on the bundled real video.
set -eu
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
exec ./pipelines/foundation-demo.sh build/demo
