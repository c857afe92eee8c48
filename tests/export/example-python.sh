#!/bin/sh
# The Python example (examples/python/print-poses.py) on the swing of the right arm: poses from
# treefilter's `pose` messages, every array read, and the move from a `gesture` message (in
# mocapsrc's ground truth, so that the test is about the messages, not the tracker's accuracy);
# then a pipeline that cannot start, which must exit 1 with the element's error.
#   example-python.sh EXAMPLE.py MOTION.bvh [TREE]      (default tree: treefilter's)
set -eu
example=$1
motion=$2
tree=${3:+--tree=$3}

. "$(dirname "$0")/gi-python.sh"

# shellcheck disable=SC2086
out=$("$python" "$example" --motion "$motion" $tree --joints Head,RightHand \
  mocapsrc lead-in=1 background=scene ! video/x-raw,width=320,height=240 ! bgsubtract ! \
  silpyramid ! treefilter post-messages=true ! gesture pose=truth ! fakesink)
printf '%s\n' "$out" | grep -v '^    ' | head -3
printf '%s\n' "$out" | grep -v '^    ' | grep -m 3 ' tracking '
printf '%s\n' "$out" | grep -v '^  *[A-Z]' | tail -2

frames=$(printf '%s\n' "$out" | grep -c ' pose  *\(initialising\|tracking\|lost\)')
tracked=$(printf '%s\n' "$out" | grep -c ' pose  *tracking .* root .* mm$')
heads=$(printf '%s\n' "$out" | grep -c '^    Head  .* mm  .* px$')
if [ "$frames" -lt 100 ] || [ "$tracked" -lt 60 ] || [ "$heads" -lt "$tracked" ]; then
  echo "expected 100+ pose lines, 60+ tracked with a root and a Head line each;" \
    "got $frames, $tracked, $heads" >&2
  exit 1
fi
printf '%s\n' "$out" | grep -q ' gesture  swing-right-arm  *confidence [01]\.[0-9][0-9]  started 0:00:0'
printf '%s\n' "$out" | grep -q "^end of stream: $frames frames, [0-9]* with a pose, 1 moves$"

# --frames ends the stream early, as Ctrl-C does
# shellcheck disable=SC2086
short=$("$python" "$example" --motion "$motion" $tree --frames 5)
[ "$(printf '%s\n' "$short" | grep -c ' pose  ')" -eq 5 ]
printf '%s\n' "$short" | grep -q '^end of stream: 5 frames'

# a tree that is not there: the element's error, exit status 1
err=$(mktemp)
status=0
"$python" "$example" --motion "$motion" --tree /nonexistent/A5.mtree > /dev/null 2> "$err" ||
  status=$?
cat "$err"
grep -q 'error from treefilter.*no tree' "$err" || status=2
rm -f "$err"
[ "$status" -eq 1 ]
echo "example-python: $frames frames, $tracked tracked, the move seen; errors reported"
