#!/bin/sh
# The held-out accuracy over several builds of the default tree (docs/benchmarks.md, "The
# tree's headings"): a benchmark, not a test; it prints numbers.
#
#   tests/bench/accuracy-over-trees.sh [--seeds N] [--tree-seeds 1,2,3] [--treefilter "PROP=VALUE ..."]
#
# The default tree places each configuration at 8 or 9 headings from a random phase of its own
# (`mocap-tree build --seed`, 1 by default). Another seed is as good a tree, and the tracker
# ends in other basins on it: a change judged on one tree may only suit that tree. This builds
# the default tree with each heading seed (into build/trees/, once; seed 1 is the default tree
# itself) and runs `bench-tracking accuracy --seeds N` on each: the per-clip mean 2D error over
# N mocapsrc seeds, per tree, and the mean over all the runs.
#
# Run from a built source tree (./scripts/build.sh, `build/libcore/mocap-tree build`).
set -eu
cd "$(dirname "$0")/../.."
seeds=5
tree_seeds=1,2,3
extra=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=$2; shift 2 ;;
    --tree-seeds) tree_seeds=$2; shift 2 ;;
    --treefilter) extra=$2; shift 2 ;;
    *) echo "usage: $0 [--seeds N] [--tree-seeds 1,2,3] [--treefilter \"PROP=VALUE ...\"]" >&2; exit 2 ;;
  esac
done
tree_tool=build/libcore/mocap-tree
bench=build/tests/bench/bench-tracking
for f in "$tree_tool" "$bench"; do
  [ -x "$f" ] || { echo "$0: $f is missing: run ./scripts/build.sh first" >&2; exit 1; }
done
. pipelines/env.sh
mkdir -p build/trees

printf '%-10s %8s %8s %8s %8s %8s\n' "tree seed" 01_01 cmuGolf 12_03 13_42 mean
sum=0
count=0
for s in $(echo "$tree_seeds" | tr ',' ' '); do
  tree=build/trees/A5-seed$s.mtree
  if [ "$s" = 1 ]; then
    tree=$("$tree_tool" path)
    [ -f "$tree" ] || "$tree_tool" build --quiet
  elif [ ! -f "$tree" ]; then
    "$tree_tool" build --quiet --seed "$s" --output "$tree"
  fi
  if [ -n "$extra" ]; then
    out=$("$bench" accuracy --seeds "$seeds" --tree "$tree" --treefilter "$extra")
  else
    out=$("$bench" accuracy --seeds "$seeds" --tree "$tree")
  fi
  # with --seeds above 1 the last table is the seeds' (clip, runs, err2d mean, ...)
  row=$(echo "$out" | awk -v n="$seeds" '
    /^The same clips/ { multi = 1 }
    /^(01_01|cmuGolf|12_03|13_42) / { v[$1] = (n > 1) ? (multi ? $3 : v[$1]) : $5 }
    /^mean/ { m = (n > 1) ? (multi ? $2 : m) : $2 }
    END { printf "%8s %8s %8s %8s %8s", v["01_01"], v["cmuGolf"], v["12_03"], v["13_42"], m }')
  printf '%-10s %s\n' "$s" "$row"
  m=$(echo "$row" | awk '{ print $5 }')
  sum=$(awk -v a="$sum" -v b="$m" 'BEGIN { print a + b }')
  count=$((count + 1))
done
awk -v a="$sum" -v n="$count" 'BEGIN { printf "mean over %d trees: %.2f px\n", n, a / n }'
