#include "tree/tree_builder.h"

#include <algorithm>
#include <random>
#include <set>

#include <opencv2/imgproc.hpp>

#include "tree/clustering.h"
#include "tree/test_tree.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;

namespace {

// Built once, before the tests fork (an unchecked fixture runs in the parent).
BuiltTree* small_tree = nullptr;
void buildOnce(void) {
  if (!small_tree) small_tree = new BuiltTree(test::buildSmallTree());
}

BitSilhouette silhouette(const BuiltTree& t, int level, std::uint32_t pose) {
  return t.silhouettes[static_cast<std::size_t>(level)].get(pose);
}

}  // namespace

START_TEST(test_every_pose_in_exactly_one_leaf) {
  const BuiltTree& t = *small_tree;
  const std::size_t poses = t.database.poses.size();
  ck_assert_uint_eq(t.database.size(), 3000u);
  std::vector<int> seen(poses, 0);
  const BuiltTree::LevelInfo& leaves = t.levels.back();
  for (std::uint32_t i = leaves.first; i < leaves.first + leaves.count; ++i)
    for (const std::uint32_t p : t.nodes[i].members) {
      ck_assert_uint_lt(p, poses);
      ++seen[p];
      ck_assert_uint_eq(t.leaf_of_pose[p], i);
    }
  for (std::size_t p = 0; p < poses; ++p) ck_assert_int_eq(seen[p], 1);
  // ... and so in exactly one node of every level: a node's members are its children's.
  for (std::size_t l = 0; l + 1 < t.levels.size(); ++l) {
    std::fill(seen.begin(), seen.end(), 0);
    for (std::uint32_t i = t.levels[l].first; i < t.levels[l].first + t.levels[l].count; ++i) {
      const BuiltTree::Node& n = t.nodes[i];
      ck_assert_uint_gt(n.child_count, 0);
      std::vector<std::uint32_t> below;
      for (std::uint32_t c = n.first_child; c < n.first_child + n.child_count; ++c) {
        ck_assert_uint_eq(t.nodes[c].parent, i);
        ck_assert_int_eq(t.nodes[c].level, static_cast<int>(l) + 1);
        below.insert(below.end(), t.nodes[c].members.begin(), t.nodes[c].members.end());
      }
      std::sort(below.begin(), below.end());
      ck_assert(below == n.members);
      for (const std::uint32_t p : n.members) ++seen[p];
    }
    for (std::size_t p = 0; p < poses; ++p) ck_assert_int_eq(seen[p], 1);
  }
}
END_TEST

START_TEST(test_children_and_members_within_the_radius) {
  const BuiltTree& t = *small_tree;
  int multi = 0;
  for (std::uint32_t i = 0; i < t.nodes.size(); ++i) {
    const BuiltTree::Node& n = t.nodes[i];
    const BuiltTree::LevelInfo& level = t.levels[static_cast<std::size_t>(n.level)];
    const BitSilhouette own = silhouette(t, n.level, n.pose);
    // The medoid is a member; every member's silhouette, hence every child's (a child's pose is
    // one of its members), is within the radius, which is within the clustering's threshold.
    ck_assert(std::binary_search(n.members.begin(), n.members.end(), n.pose));
    std::uint32_t largest = 0;
    for (const std::uint32_t p : n.members) largest = std::max(largest, xorDistance(own, silhouette(t, n.level, p)));
    ck_assert_uint_eq(largest, n.radius_pixels);
    ck_assert_uint_le(n.radius_pixels, level.threshold_pixels);
    ck_assert_float_eq(n.radius, static_cast<float>(n.radius_pixels / (static_cast<double>(level.options.width) *
                                                                       level.options.height)));
    for (std::uint32_t c = n.first_child; n.child_count && c < n.first_child + n.child_count; ++c)
      ck_assert_uint_le(xorDistance(own, silhouette(t, n.level, t.nodes[c].pose)), n.radius_pixels);
    if (n.members.size() > 1) ++multi;
  }
  // The test means something: clusters have several members at every level.
  ck_assert_int_gt(multi, static_cast<int>(t.nodes.size()) / 10);
  for (std::size_t l = 0; l + 1 < t.levels.size(); ++l) ck_assert_uint_lt(t.levels[l].count, t.levels[l + 1].count);
}
END_TEST

START_TEST(test_spreads_bound_the_members) {
  const BuiltTree& t = *small_tree;
  for (const BuiltTree::Node& n : t.nodes) {
    const Pose m = t.database.pose(n.pose);
    for (const std::uint32_t i : n.members) {
      const Pose p = t.database.pose(i);
      for (int j = 1; j < kNumJoints; ++j) {
        const float a = 2.0f * std::acos(std::min(1.0f, std::fabs(glm::dot(m.rotations[j], p.rotations[j]))));
        ck_assert_float_le(a, n.part_spread[static_cast<std::size_t>(index(kJointParts[j]))] + 1e-5f);
      }
      ck_assert_float_le(std::fabs(m.root.y - p.root.y), n.height_spread + 1e-3f);
    }
  }
}
END_TEST

START_TEST(test_mirror_images_are_flips) {
  // The body is symmetric: a flipped silhouette is its mirror pose's, to a pixel or so.
  ck_assert(small_tree->database.mirrored);
  ck_assert_double_lt(small_tree->mirror_asymmetry_pixels, 2.0);
}
END_TEST

START_TEST(test_neighbour_graph_is_exact) {
  // The pivot pruning drops no pair: the graph equals the brute-force one.
  std::mt19937 rng(9);
  SilhouetteStore store(80, 60);
  for (int k = 0; k < 300; ++k) {
    cv::Mat m = cv::Mat::zeros(60, 80, CV_8U);
    // Variations of a few shapes, so that there are close pairs.
    const int shape = k % 7;
    cv::ellipse(m, {40 + static_cast<int>(rng() % 5), 30}, {10 + shape, 20}, 0, 0, 360, 255, -1);
    cv::line(m, {40, 20}, {10 + shape * 8 + static_cast<int>(rng() % 4), 5 + static_cast<int>(rng() % 4)}, 255, 3);
    store.add(m);
  }
  std::vector<BitSilhouette> items;
  for (std::size_t i = 0; i < store.size(); ++i) items.push_back(store.get(i));
  for (const std::uint32_t limit : {0u, 20u, 60u, 150u}) {
    const auto graph = neighbourGraph(items, limit, 2);
    std::size_t edges = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      std::vector<std::uint32_t> want;
      for (std::size_t j = 0; j < items.size(); ++j)
        if (j != i && xorDistance(items[i], items[j]) <= limit) want.push_back(static_cast<std::uint32_t>(j));
      ck_assert_uint_eq(graph[i].size(), want.size());
      for (std::size_t k = 0; k < want.size(); ++k) {
        ck_assert_uint_eq(graph[i][k].item, want[k]);
        ck_assert_uint_eq(graph[i][k].distance, xorDistance(items[i], items[want[k]]));
      }
      edges += want.size();
    }
    if (limit >= 60) ck_assert_uint_gt(edges, items.size());
    // The cover: every item within the limit of its centre, centres their own.
    const std::vector<std::uint32_t> centre = coverClusters(graph);
    std::set<std::uint32_t> centres(centre.begin(), centre.end());
    for (std::size_t i = 0; i < items.size(); ++i) {
      ck_assert_uint_le(xorDistance(items[i], items[centre[i]]), limit);
      ck_assert_uint_eq(centre[centre[i]], centre[i]);
    }
    if (limit >= 60) ck_assert_uint_lt(centres.size(), items.size() / 2);
  }
}
END_TEST

START_TEST(test_options_are_checked) {
  TreeBuildOptions o;
  ck_assert(o.Check());
  std::string why;
  o.levels = {{160, 120, 0.01f}, {80, 60, 0.01f}};
  ck_assert(!o.Check(&why));
  ck_assert(why.find("coarse to fine") != std::string::npos);
  o = TreeBuildOptions();
  o.levels[0].cluster_distance = 1.5f;
  ck_assert(!o.Check());
  o = TreeBuildOptions();
  o.levels[1] = {100, 120, 0.01f};
  ck_assert(!o.Check(&why));
  o = TreeBuildOptions();
  o.database.poses = 0;
  ck_assert(!o.Check());
  bool threw = false;
  try {
    buildTree(o);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  ck_assert(threw);
}
END_TEST

static Suite* treeBuilderSuite(void) {
  Suite* s = suite_create("tree_builder");
  TCase* tc = tcase_create("core");
  tcase_add_unchecked_fixture(tc, buildOnce, nullptr);
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_every_pose_in_exactly_one_leaf);
  tcase_add_test(tc, test_children_and_members_within_the_radius);
  tcase_add_test(tc, test_spreads_bound_the_members);
  tcase_add_test(tc, test_mirror_images_are_flips);
  tcase_add_test(tc, test_neighbour_graph_is_exact);
  tcase_add_test(tc, test_options_are_checked);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(treeBuilderSuite)
