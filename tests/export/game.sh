#!/bin/sh
# The game (examples/game/mocap-game) end to end, with --truth (the moves recognised in mocapsrc's
# ground truth: on the tracker's estimates they are not yet, docs/game.md):
#  - the swing-right-arm clip at 320x240: the slash is played and hits the opponent;
#  - the demo clip at 160x120, cut at 345 frames by --frames: the shuriken ducked under with the
#    crouch, the bolt dodged with the sidestep, exactly 345 frames written;
#  - errors: a source without the truth, a motion that is not there: a message and exit status 1.
# Each video must exist, be non-empty and decode.
#   game.sh MOCAP-GAME TREE    (TREE: a small tree for treefilter, so no default tree is needed)
set -eu
game=$1
tree=$2
moves=$MOCAP_DATA_DIR/motions/moves
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

fail () { echo "game: $*" >&2; exit 1; }

expect () {  # OUTPUT LINE...: every LINE appears in OUTPUT as a whole line after the time
  out=$1
  shift
  for line in "$@"; do
    printf '%s\n' "$out" | grep -q "^ *[0-9.]* s  $line\$" || fail "no \"$line\" in the output"
  done
}

decodes () {  # FILE
  [ -s "$1" ] || fail "$1 was not written or is empty"
  "$GST_LAUNCH" -q filesrc location="$1" ! decodebin ! fakesink || fail "$1 does not decode"
}

out=$("$game" --truth --size 320x240 --tree "$tree" --motion "$moves/swing-right-arm.bvh" \
  --output "$work/swing.webm")
printf '%s\n' "$out"
expect "$out" "swing-right-arm -> slash" "slash hits the opponent: 10 damage, opponent 90"
printf '%s\n' "$out" | grep -q "^Wrote $work/swing.webm: [1-9][0-9]* frames" ||
  fail "the swing's summary does not say what was written"
decodes "$work/swing.webm"

out=$("$game" --truth --size 160x120 --tree "$tree" --frames 345 --motion "$moves/all-moves.bvh" \
  --output "$work/moves.webm")
printf '%s\n' "$out"
expect "$out" "transfigure -> transform" "the opponent readies a shuriken: duck!" \
  "crouch -> duck" "the shuriken misses: you ducked" "sidestep-left -> dodge-left" \
  "the bolt misses: you dodged sideways"
printf '%s\n' "$out" | grep -q "^Score 20: dealt 0 damage, dodged 2 of 2 attacks" ||
  fail "the score is not 20 for two dodges"
printf '%s\n' "$out" | grep -q "^Wrote $work/moves.webm: 345 frames" || fail "not 345 frames"
decodes "$work/moves.webm"

# videotestsrc has no ground truth: gesture pose=truth stops the stream with its error.
status=0
err=$("$game" --truth --tree "$tree" --output "$work/none.webm" videotestsrc num-buffers=5 2>&1) ||
  status=$?
printf '%s\n' "$err"
[ "$status" -eq 1 ] || fail "a source without the truth: exit status $status, not 1"
printf '%s\n' "$err" | grep -q "^Error from gesture" || fail "no error from gesture"

status=0
err=$("$game" --truth --motion "$work/missing.bvh" 2>&1) || status=$?
printf '%s\n' "$err"
[ "$status" -eq 1 ] || fail "a missing motion: exit status $status, not 1"
printf '%s\n' "$err" | grep -q "there is no motion" || fail "no message for a missing motion"

echo "game: slash, duck and dodge played, videos decode, errors reported"
