#!/bin/sh
# A live camera through the whole chain, the estimated body drawn over the picture.
#
#   pipelines/camera.sh [DEVICE]            (default /dev/video0)
#
# Step out of view for the first seconds (bgsubtract learns the background), then in.
#   gst-launch-1.0 v4l2src device=/dev/video0 ! videoconvert ! videoscale ! \
#     video/x-raw,width=640,height=480 ! bgsubtract ! silpyramid ! queue ! treefilter ! gesture ! \
#     poseoverlay ! videoconvert ! autovideosink
set -eu
. "$(dirname "$0")/env.sh"
device="${1:-/dev/video0}"
exec gst-launch-1.0 -m v4l2src device="$device" ! videoconvert ! videoscale ! \
  video/x-raw,width=640,height=480 ! bgsubtract learn-frames=30 ! silpyramid ! \
  queue ! treefilter post-messages=false ! gesture ! poseoverlay ! videoconvert ! autovideosink
