#!/bin/sh
# The bundled real street video (all four parts, 795 frames) through bgsubtract ! silpyramid:
# writes OUTDIR/foundation.webm, the frame with the silhouettes tinted (left) beside the nwXOR
# weight map of the person's window (right), and a PNG of both every 100 frames.
#
#   pipelines/foundation-demo.sh [OUTDIR]        (default: ./demo-output)
#
# The gst-launch-1.0 line it runs, for one part of the video:
#   gst-launch-1.0 filesrc location=models/scenes/vtest/vtest_part0.avi ! decodebin ! \
#     videoconvert ! bgsubtract min-area=30 output=tint ! tee name=t \
#     t. ! queue ! videoscale ! video/x-raw,width=512,height=384 ! comp.sink_0 \
#     t. ! queue ! silpyramid output=weight ! videoscale ! video/x-raw,width=512,height=384 ! comp.sink_1 \
#     compositor name=comp sink_1::xpos=512 ! videoconvert ! vp8enc deadline=1 ! webmmux ! \
#     filesink location=foundation.webm
set -eu
. "$(dirname "$0")/env.sh"
out="${1:-demo-output}"
mkdir -p "$out"
video="${MOCAP_DATA_DIR:-$top/models}/scenes/vtest"
rm -f "$out"/foundation-*.png

gst-launch-1.0 -q \
  concat name=parts ! videoconvert ! bgsubtract min-area=30 output=tint ! tee name=t \
  t. ! queue ! videoscale ! video/x-raw,width=512,height=384 ! comp.sink_0 \
  t. ! queue ! silpyramid output=weight ! videoscale ! video/x-raw,width=512,height=384 ! comp.sink_1 \
  compositor name=comp sink_1::xpos=512 ! tee name=o \
  o. ! queue ! videoconvert ! vp8enc deadline=1 cpu-used=8 target-bitrate=2000000 ! webmmux ! \
    filesink location="$out/foundation.webm" \
  o. ! queue ! videorate drop-only=true ! video/x-raw,framerate=1/10 ! videoconvert ! pngenc ! \
    multifilesink location="$out/foundation-%03d.png" \
  filesrc location="$video/vtest_part0.avi" ! decodebin ! videoconvert ! parts. \
  filesrc location="$video/vtest_part1.avi" ! decodebin ! videoconvert ! parts. \
  filesrc location="$video/vtest_part2.avi" ! decodebin ! videoconvert ! parts. \
  filesrc location="$video/vtest_part3.avi" ! decodebin ! videoconvert ! parts.

echo "Wrote $out/foundation.webm (left: the silhouettes bgsubtract finds, tinted magenta,"
echo "shadows blue; right: silpyramid's nwXOR weight map of the largest person's window)"
echo "and snapshots $out/foundation-*.png."
