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

# The camouflaged head: a frame of mocapsrc's arm swing, by colour alone and with the texture
# test (crops of the person, scaled 3x: frame, texture-threshold=0, the default).
swing=models/motions/moves/swing-right-arm.bvh
for t in frame 0 12; do
  case $t in
    frame) chain="identity" ;;
    *) chain="bgsubtract output=tint texture-threshold=$t" ;;
  esac
  gst-launch-1.0 -q mocapsrc motion="$swing" lead-in=1.5 noise=3 seed=1 background=scene \
    num-buffers=71 ! video/x-raw,width=320,height=240,framerate=30/1 ! $chain ! \
    videoconvert ! pngenc ! multifilesink location="$tmp/swing-$t-%03d.png"
  gst-launch-1.0 -q filesrc location="$tmp/swing-$t-070.png" ! pngdec ! videoconvert ! \
    videocrop left=120 top=55 right=120 bottom=85 ! videoscale method=nearest-neighbour ! \
    video/x-raw,width=240,height=300 ! pngenc ! filesink location="$tmp/crop-$t.png"
done
gst-launch-1.0 -q compositor name=c background=white sink_1::xpos=244 sink_2::xpos=488 ! \
  video/x-raw,width=728,height=300 ! videoconvert ! pngenc ! \
  filesink location="$img/bgsubtract-texture.png" \
  filesrc location="$tmp/crop-frame.png" ! pngdec ! videoconvert ! c. \
  filesrc location="$tmp/crop-0.png" ! pngdec ! videoconvert ! c. \
  filesrc location="$tmp/crop-12.png" ! pngdec ! videoconvert ! c.

# treefilter with a person the frame cuts: the held-out walk 12_03 coming towards the camera
# from 6 m, its frames 105, 120 and 135 (the feet out of the picture from about 2.9 m), with the
# estimate drawn over them.
gst-launch-1.0 -q mocapsrc motion=models/motions/cmu/12_03.bvh lead-in=1.5 noise=3 jitter=10 \
  seed=7 background=scene camera-distance=6000 ! video/x-raw,width=320,height=240,framerate=30/1 ! \
  bgsubtract learn-frames=30 ! silpyramid ! treefilter ! poseoverlay ! videoconvert ! pngenc ! \
  multifilesink location="$tmp/walk-%03d.png"
gst-launch-1.0 -q compositor name=w background=white sink_1::xpos=324 sink_2::xpos=648 ! \
  video/x-raw,width=968,height=240 ! videoconvert ! pngenc ! filesink location="$img/treefilter-cut.png" \
  filesrc location="$tmp/walk-150.png" ! pngdec ! videoconvert ! w. \
  filesrc location="$tmp/walk-165.png" ! pngdec ! videoconvert ! w. \
  filesrc location="$tmp/walk-180.png" ! pngdec ! videoconvert ! w.

# treefilter's fit-limbs: the held-out jump 13_42, frames 80, 100 and 120, with the observed
# silhouette against the estimate's (poseoverlay mode=silhouette) and the true skeleton drawn
# over it; the top row the tree's pose, the bottom row with fit-limbs=true (crops scaled 2x).
for fit in false true; do
  gst-launch-1.0 -q mocapsrc motion=models/motions/cmu/13_42.bvh lead-in=1.5 noise=3 jitter=10 \
    seed=7 background=scene ! video/x-raw,width=320,height=240,framerate=30/1 ! \
    bgsubtract learn-frames=30 ! silpyramid ! treefilter fit-limbs=$fit ! \
    poseoverlay mode=silhouette ! poseoverlay pose=truth mode=skeleton show-text=false ! \
    videoconvert ! pngenc ! multifilesink location="$tmp/jump-$fit-%03d.png"
  for n in 080 100 120; do
    gst-launch-1.0 -q filesrc location="$tmp/jump-$fit-$n.png" ! pngdec ! videoconvert ! \
      videocrop left=100 top=20 right=100 bottom=20 ! videoscale method=nearest-neighbour ! \
      video/x-raw,width=240,height=400 ! pngenc ! filesink location="$tmp/jump-$fit-crop-$n.png"
  done
done
gst-launch-1.0 -q compositor name=f background=white sink_1::xpos=244 sink_2::xpos=488 \
  sink_3::ypos=404 sink_4::xpos=244 sink_4::ypos=404 sink_5::xpos=488 sink_5::ypos=404 ! \
  video/x-raw,width=728,height=804 ! videoconvert ! pngenc ! \
  filesink location="$img/treefilter-fit-limbs.png" \
  filesrc location="$tmp/jump-false-crop-080.png" ! pngdec ! videoconvert ! f. \
  filesrc location="$tmp/jump-false-crop-100.png" ! pngdec ! videoconvert ! f. \
  filesrc location="$tmp/jump-false-crop-120.png" ! pngdec ! videoconvert ! f. \
  filesrc location="$tmp/jump-true-crop-080.png" ! pngdec ! videoconvert ! f. \
  filesrc location="$tmp/jump-true-crop-100.png" ! pngdec ! videoconvert ! f. \
  filesrc location="$tmp/jump-true-crop-120.png" ! pngdec ! videoconvert ! f.

./pipelines/foundation-demo.sh "$tmp/demo" >/dev/null
cp "$tmp/demo/foundation-004.png" "$img/foundation-demo.png"
echo "pictures written to $img"
