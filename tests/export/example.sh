#!/bin/sh
# The C++ example (examples/cpp/print-poses.cpp) on a short clip: every frame printed, with
# its 27 joints.
#   example.sh EXAMPLE MOTION.bvh
set -eu
example=$1
motion=$2
out=$("$example" mocapsrc "motion=$motion" num-buffers=3 ! \
  video/x-raw,width=160,height=120 ! appsink name=sink)
printf '%s\n' "$out"
frames=$(printf '%s\n' "$out" | grep -c '^frame [0-9]* .* truth  tracking')
joints=$(printf '%s\n' "$out" | grep -c ' mm .* px ')
if [ "$frames" -ne 3 ] || [ "$joints" -ne 81 ]; then
  echo "expected 3 frames of 27 joints, got $frames frames and $joints joint lines" >&2
  exit 1
fi
printf '%s\n' "$out" | grep -q '^3 frames, 3 with a pose$'
echo "example-cpp: 3 frames, 27 joints each"
