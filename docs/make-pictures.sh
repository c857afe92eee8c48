#!/bin/sh
# Regenerates the pictures in docs/images from the build tree: ./docs/make-pictures.sh
set -eu
cd "$(dirname "$0")/.."
. pipelines/env.sh
img=docs/images
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
video=models/scenes/vtest/vtest_part1.avi

# One frame (15 s into the second part) of the bundled video through `chain`, as a PNG.
snapshot () {
  gst-launch-1.0 -q filesrc location="$video" ! decodebin ! videoconvert ! $1 ! \
    videorate drop-only=true ! video/x-raw,framerate=1/15 ! videoconvert ! pngenc ! \
    multifilesink location="$tmp/frame-%d.png"
  cp "$tmp/frame-1.png" "$2"
}

snapshot "bgsubtract min-area=30 output=tint" "$img/bgsubtract-tint.png"
snapshot "bgsubtract min-area=30 output=mask" "$img/bgsubtract-mask.png"
snapshot "bgsubtract min-area=30 ! silpyramid output=weight distance=nwxor ! videoscale ! video/x-raw,width=384,height=288" "$img/silpyramid-nwxor.png"
snapshot "bgsubtract min-area=30 ! silpyramid output=weight distance=wxor ! videoscale ! video/x-raw,width=384,height=288" "$img/silpyramid-wxor.png"
snapshot "bgsubtract min-area=30 ! silpyramid output=skeleton ! videoscale ! video/x-raw,width=384,height=288" "$img/silpyramid-skeleton.png"
for level in 0 1 2; do
  snapshot "bgsubtract min-area=30 ! silpyramid output=weight output-level=$level ! videoscale ! video/x-raw,width=256,height=192" "$img/silpyramid-level$level.png"
done

./pipelines/foundation-demo.sh "$tmp/demo" >/dev/null
cp "$tmp/demo/foundation-004.png" "$img/foundation-demo.png"
echo "pictures written to $img"
