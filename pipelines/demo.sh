#!/bin/sh
# The full demo: a person (the default body) performs the game's five moves over the bundled
# street (models/motions/moves/all-moves.bvh, 22 s), seen by mocapsrc at 640x480; the chain
# bgsubtract ! silpyramid ! treefilter ! gesture ! poseoverlay estimates the pose, recognises
# the moves and draws the estimated body over the frame. Writes OUTDIR/demo.webm and a PNG every
# 2 s, prints each move recognised with its time, and poseeval's accuracy against the truth.
# Builds the default tree first if there is none (mocap-tree build, ~15 s).
#
#   pipelines/demo.sh [OUTDIR]        (default: ./demo-output)
#
# The gst-launch-1.0 line it runs:
#   gst-launch-1.0 -m mocapsrc motion=models/motions/moves/all-moves.bvh lead-in=1.5 \
#     background=scene ! video/x-raw,width=640,height=480,framerate=30/1 ! bgsubtract ! \
#     silpyramid ! treefilter ! gesture name=performed pose=truth ! gesture ! poseeval ! \
#     poseoverlay ! videoconvert ! \
#     vp8enc deadline=1 ! webmmux ! filesink location=demo.webm
set -eu
. "$(dirname "$0")/env.sh"
out="${1:-demo-output}"
mkdir -p "$out"
data="${MOCAP_DATA_DIR:-$top/models}"

tree_tool="$top/build/libcore/mocap-tree"
[ -x "$tree_tool" ] || tree_tool="mocap-tree"
tree="$("$tree_tool" path 2>/dev/null || true)"
if [ -z "$tree" ] || [ ! -f "$tree" ]; then
  echo "demo: building the default tree (once; mocap-tree build)"
  "$tree_tool" build
fi

rm -f "$out"/demo-*.png
log="$out/demo-messages.txt"
gst-launch-1.0 -m \
  mocapsrc motion="$data/motions/moves/all-moves.bvh" lead-in=1.5 background=scene noise=2 ! \
  video/x-raw,width=640,height=480,framerate=30/1 ! bgsubtract ! silpyramid ! treefilter ! \
  gesture name=performed pose=truth ! gesture name=recognised ! poseeval ! poseoverlay ! \
  tee name=o \
  o. ! queue ! videoconvert ! vp8enc deadline=1 cpu-used=8 target-bitrate=2000000 ! webmmux ! \
    filesink location="$out/demo.webm" \
  o. ! queue ! videorate drop-only=true ! video/x-raw,framerate=1/2 ! videoconvert ! pngenc ! \
    multifilesink location="$out/demo-%02d.png" > "$log"

# gst-launch-1.0 -m prints: Got message #N from element "recognised" (element): gesture, name=...
moves() {
  sed -n 's/.*from element "'"$1"'" (element): gesture, name=(string)\([a-z-]*\), confidence=(double)\([0-9.]*\),.*, timestamp=(guint64)\([0-9]*\).*/\1 \2 \3/p' "$log" |
    awk '{ printf "  %6.2f s  %-16s %.2f\n", $3 / 1e9, $1, $2; n++ } END { if (!n) print "  none" }'
}
echo "Moves performed (recognised in mocapsrc's ground truth; stream time, confidence):"
moves performed
echo "Moves recognised in the tracker's estimate (what an application sees):"
moves recognised
echo "Accuracy against mocapsrc's ground truth:"
# the clip's mean 2D error (", err2d-px", not max-err2d-px), MPJPE, PCK and verdict
sed -n 's/.*poseeval, frames=(uint)\([0-9]*\).*, err2d-px=(double)\([0-9.]*\).*, mpjpe-mm=(double)\([0-9.]*\), pck=(double)\([0-9.]*\), verdict=(string)\([a-z]*\).*/\1 \2 \3 \4 \5/p' "$log" |
  awk '{ printf "  %d frames: mean 2D error %.2f px (at 320x240), MPJPE %.1f mm, PCK %.3f: %s\n", $1, $2, $3, $4, $5 }'
echo "Wrote $out/demo.webm and $out/demo-*.png"
