#!/bin/sh
# The tracker's work counted in instructions (callgrind), a frame at a time: a benchmark, not a
# test; it prints numbers (docs/benchmarks.md, "Speed").
#
#   tests/bench/instructions.sh [--frames N] [--against DIR]
#
# This machine's clock moves by up to 3x within minutes, with the code unchanged; the count of
# instructions does not move at all. It does not tell the time either — a loop that loses its
# vector instructions takes longer for the same count, or a little more — but a change in the
# code's work shows in it to the unit, whatever the machine is doing. It runs
# libcore/tree_filter_bench (01_01, one run) under valgrind's callgrind, once with the default
# tracking and once with --fit-limbs, and prints the instructions a frame of the step and of its
# parts. With --against DIR (another build tree, e.g. a `git worktree` of the commit before,
# configured with `meson setup DIR/build --buildtype=release`) the same for that build, side by
# side.
#
# Run from a built source tree (./scripts/build.sh, `build/libcore/mocap-tree build`); needs
# valgrind (`apt-get install valgrind`).
set -eu
cd "$(dirname "$0")/../.."
frames=80
against=""
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) frames=$2; shift 2 ;;
    --against) against=$2; shift 2 ;;
    *) echo "usage: $0 [--frames N] [--against DIR]" >&2; exit 2 ;;
  esac
done
if ! command -v valgrind >/dev/null 2>&1 || ! command -v callgrind_annotate >/dev/null 2>&1; then
  echo "valgrind is not installed: apt-get install valgrind" >&2
  exit 1
fi
tree=models/trees/A5.mtree
if [ ! -f "$tree" ]; then
  echo "There is no default tree at $tree: build it with build/libcore/mocap-tree build" >&2
  exit 1
fi
builds="build"
[ -n "$against" ] && builds="$against/build build"
for b in $builds; do
  if [ ! -x "$b/libcore/tree_filter_bench" ]; then
    echo "$b/libcore/tree_filter_bench is not built: meson compile -C $b" >&2
    exit 1
  fi
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# count BUILD NAME ARGS...: callgrind over the bench; prints "function instructions" lines
count() {
  b=$1; name=$2; shift 2
  valgrind --tool=callgrind --callgrind-out-file="$out/$name.cg" \
    "$b/libcore/tree_filter_bench" --tree "$tree" --repeat 1 --frames "$frames" "$@" >"$out/$name.log" 2>&1
  callgrind_annotate --inclusive=yes --threshold=100 "$out/$name.cg" 2>/dev/null |
    sed -n 's/^ *\([0-9,]*\) ([^)]*) *[^:]*:mocap::\(TreeFilter::step\|TreeFilter::evaluate\|TreeFilter::logPrior\|TreeFilter::rootTerms\|LimbFit::fit\|LimbFit::carryLimbs\)(.*/\2 \1/p' |
    tr -d , | awk '!seen[$1]++'
}

echo "instructions a frame (millions), $frames frames of 01_01, inclusive of what each calls"
[ -n "$against" ] && echo "A: $against/build, B: build (this tree)"
printf "%-24s" "function"
for b in $builds; do
  tag=""
  [ -n "$against" ] && { [ "$b" = build ] && tag="B " || tag="A "; }
  for mode in default fit-limbs; do printf "%14s" "$tag$mode"; done
done
echo
for b in $builds; do
  count "$b" "$(echo "$b" | tr / _)-default" >"$out/$(echo "$b" | tr / _)-default.txt"
  count "$b" "$(echo "$b" | tr / _)-fit" --fit-limbs >"$out/$(echo "$b" | tr / _)-fit.txt"
done
for f in TreeFilter::step TreeFilter::evaluate TreeFilter::logPrior TreeFilter::rootTerms LimbFit::fit LimbFit::carryLimbs; do
  printf "%-24s" "$f"
  for b in $builds; do
    for mode in default fit; do
      n=$(awk -v f="$f" '$1 == f {print $2}' "$out/$(echo "$b" | tr / _)-$mode.txt")
      if [ -n "$n" ]; then
        awk -v n="$n" -v k="$frames" 'BEGIN { printf "%14.2f", n / k / 1e6 }'
      else
        printf "%14s" "-"
      fi
    done
  done
  echo
done
for b in $builds; do
  for mode in default fit; do
    printf "%s %s: %s\n" "$b" "$mode" "$(grep '^posed' "$out/$(echo "$b" | tr / _)-$mode.log")"
  done
done
