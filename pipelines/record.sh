#!/bin/sh
# Records the overlay of a video file (or of the camera, with INPUT=camera) to a WebM file, and
# the captured motion to OUTPUT.bvh and OUTPUT.ndjson beside it.
#
#   pipelines/record.sh INPUT OUTPUT.webm
#
#   gst-launch-1.0 filesrc location=INPUT ! decodebin ! videoconvert ! bgsubtract ! silpyramid ! \
#     treefilter ! gesture ! tee name=t \
#     t. ! queue ! posefilesink location=OUTPUT.ndjson \
#     t. ! queue ! posefilesink format=bvh location=OUTPUT.bvh \
#     t. ! queue ! poseoverlay ! videoconvert ! vp8enc deadline=1 ! webmmux ! filesink location=OUTPUT.webm
set -eu
. "$(dirname "$0")/env.sh"
[ $# -eq 2 ] || { echo "usage: $0 INPUT|camera OUTPUT.webm" >&2; exit 2; }
input="$1"; out="$2"; base="${out%.webm}"
if [ "$input" = camera ]; then
  source="v4l2src ! videoconvert ! videoscale ! video/x-raw,width=640,height=480"
else
  source="filesrc location=\"$input\" ! decodebin ! videoconvert"
fi
eval gst-launch-1.0 -q "$source" ! bgsubtract learn-frames=30 ! silpyramid ! \
  treefilter post-messages=false ! gesture post-messages=false ! tee name=t \
  t. ! queue ! posefilesink location="\"$base.ndjson\"" \
  t. ! queue ! posefilesink format=bvh location="\"$base.bvh\"" \
  t. ! queue ! poseoverlay ! videoconvert ! vp8enc deadline=1 cpu-used=8 ! webmmux ! \
  filesink location="\"$out\""
echo "Wrote $out, $base.ndjson and $base.bvh."
