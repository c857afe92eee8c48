#!/bin/sh
# The main job on the bundled defaults: installs what is missing, builds, and runs the demo
# pipelines: the bundled real video through bgsubtract ! silpyramid (pipelines/foundation-demo.sh),
# then the full demo, the five moves tracked, recognised and drawn (pipelines/demo.sh).
set -eu
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
./pipelines/foundation-demo.sh build/demo
exec ./pipelines/demo.sh build/demo
