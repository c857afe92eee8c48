#!/bin/sh
# A video file through the whole chain, shown with the estimated body drawn over it.
#
#   pipelines/video-file.sh FILE
#
#   gst-launch-1.0 filesrc location=FILE ! decodebin ! videoconvert ! bgsubtract ! silpyramid ! \
#     queue ! treefilter ! gesture ! poseoverlay ! videoconvert ! autovideosink
set -eu
. "$(dirname "$0")/env.sh"
[ $# -eq 1 ] || { echo "usage: $0 FILE" >&2; exit 2; }
exec gst-launch-1.0 -m filesrc location="$1" ! decodebin ! videoconvert ! \
  bgsubtract learn-frames=30 ! silpyramid ! queue ! treefilter post-messages=false ! gesture ! \
  poseoverlay ! videoconvert ! autovideosink
