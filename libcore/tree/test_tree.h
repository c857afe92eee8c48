// A small tree for the tests: a few thousand poses from two clips and the sweeps, built in a
// few seconds, with cluster distances larger than the default's so that the clusters have
// many members at every level.
#pragma once

#include <cstdlib>

#include "tree/tree_builder.h"

namespace mocap {
namespace test {

inline TreeBuildOptions smallTreeOptions() {
  TreeBuildOptions o;
  o.database.motions = {bundledMotionPath("13_29"), bundledMotionPath("131_02")};
  o.database.poses = 3000;
  o.database.dedup_angle_deg = 15.0f;
  o.levels = {{80, 60, 0.03f}, {160, 120, 0.015f}, {320, 240, 0.008f}};
  o.threads = 2;
  return o;
}

inline BuiltTree buildSmallTree(const TreeBuildOptions& options = smallTreeOptions()) {
  setenv("LP_NUM_THREADS", "0", 0);  // render/renderer.h: the fastest for many small renders
  // The tests build the tree before Check forks them; Mesa's shader-cache thread does not
  // survive a fork, and its exit handler then waits for it forever in every forked test.
  setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
  return buildTree(options);
}

}  // namespace test
}  // namespace mocap
