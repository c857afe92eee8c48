#include "tree/tree.h"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <random>

#include <opencv2/imgproc.hpp>

#include "silhouette/pyramid.h"
#include "tree/test_tree.h"
#include "tree/tree_format.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;

namespace {

// Built and written once, before the tests fork (an unchecked fixture runs in the parent).
BuiltTree* built = nullptr;
std::string tree_path;
std::vector<std::uint8_t> file_bytes;
std::string scratch;

void buildOnce(void) {
  if (built) return;
  built = new BuiltTree(test::buildSmallTree());
  scratch = (std::filesystem::temp_directory_path() / ("tree_test." + std::to_string(getpid()))).string();
  std::filesystem::create_directories(scratch);
  tree_path = scratch + "/small.mtree";
  writeTree(*built, tree_path);
  std::ifstream in(tree_path, std::ios::binary);
  file_bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void removeOnce(void) {
  std::error_code ec;
  std::filesystem::remove_all(scratch, ec);
}

std::string writeBytes(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  const std::string path = scratch + "/" + name + "." + std::to_string(getpid());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

// Rewrites the checksum so that a deliberately changed file gets past it to the other checks.
void fixChecksum(std::vector<std::uint8_t>& bytes) {
  const std::size_t at = offsetof(treefile::Header, checksum);
  const std::uint64_t sum = treefile::checksum(bytes.data(), bytes.size(), at, 8);
  std::memcpy(bytes.data() + at, &sum, 8);
}

// Loads, expecting a TreeError whose message names the file and contains `what`.
bool rejected(const std::string& path, const std::string& what = "", const std::string& body = "") {
  try {
    Tree::load(path, body);
  } catch (const TreeError& e) {
    const std::string message = e.what();
    if (message.find(path) == std::string::npos) return false;
    return what.empty() || message.find(what) != std::string::npos;
  }
  return false;
}

// Everything a tracker would touch, so that a tree that loads is proven safe to use.
std::uint64_t useEverything(const Tree& t) {
  // (Check's assertions write to a pipe each time: one per run would take minutes.)
  std::uint64_t s = 0;
  bool inside = true;
  for (std::uint32_t n = 0; n < t.nodeCount(); ++n) {
    const int l = t.nodeLevel(n);
    const int width = t.level(l).width, height = t.level(l).height;
    t.forEachSpan(n, [&](int y, int x0, int x1) {
      inside = inside && y >= 0 && y < height && x0 >= 0 && x0 < x1 && x1 <= width;
      s += static_cast<std::uint64_t>(x1 - x0);
    });
    const std::uint32_t parent = t.parent(n), child = t.firstChild(n);
    inside = inside && (parent == kNoTreeNode || parent < t.nodeCount()) &&
             (child == kNoTreeNode || child + t.childCount(n) <= t.nodeCount());
    s += parent + child;
    if (n % 5 == 0) s += static_cast<std::uint64_t>(std::max(0.0f, t.pose(n).root.y));
    const std::uint32_t members = t.memberCount(n);
    inside = inside && (members == 0) == (l + 1 < t.levelCount());
    for (std::uint32_t i = 0; i < members; i += 3)
      s += static_cast<std::uint64_t>(std::max(0.0f, t.memberPose(n, i).root.y) + t.memberHeading(n, i));
  }
  ck_assert(inside);
  return s;
}

cv::Mat randomObserved(std::mt19937& rng, int width, int height) {
  cv::Mat m = cv::Mat::zeros(height, width, CV_8U);
  const int s = width / 40;
  cv::ellipse(m, {width / 2 + static_cast<int>(rng() % (4 * s)) - 2 * s, height / 2}, {5 * s, 18 * s}, 0, 0, 360, 255, -1);
  cv::circle(m, {width / 2, height / 2 - 22 * s}, 3 * s + static_cast<int>(rng() % s), 255, -1);
  cv::line(m, {width / 2, height / 2 - 12 * s},
           {static_cast<int>(rng() % width), static_cast<int>(rng() % height)}, 255, 1 + 2 * s);
  return m;
}

}  // namespace

START_TEST(test_round_trip) {
  const Tree t = Tree::load(tree_path, "A5");
  const BuiltTree& b = *built;
  ck_assert(t.body() == "A5");
  ck_assert(t.mirrored());
  ck_assert_int_eq(t.levelCount(), 3);
  ck_assert_uint_eq(t.poseCount(), 3000u);
  ck_assert_int_eq(t.camera().intrinsics.width, 320);
  ck_assert_float_eq(t.camera().intrinsics.fx, Camera::standard().intrinsics.fx);
  ck_assert_float_eq(t.camera().placement.distance, Camera::standard().placement.distance);
  ck_assert_uint_eq(t.nodeCount(), 2 * b.nodes.size());
  ck_assert(t.motions() == b.database.motions);
  ck_assert(t.note("poses") == "3000");
  ck_assert(t.note("held-out") == "none (motions given)");
  const double quantum = 2.0 * 3.14159265 / 255.0 / 2.0 + 1e-6;
  std::uint32_t members = 0, medoid_found = 0;
  for (int l = 0; l < 3; ++l) {
    const TreeLevel& lv = t.level(l);
    const BuiltTree::LevelInfo& bl = b.levels[static_cast<std::size_t>(l)];
    ck_assert_int_eq(lv.width, bl.options.width);
    ck_assert_uint_eq(lv.node_count, 2 * bl.count);
    ck_assert_float_eq(lv.cluster_distance, bl.options.cluster_distance);
    for (std::uint32_t k = 0; k < lv.node_count; ++k) {
      const std::uint32_t n = lv.first_node + k;
      const bool mirror = k >= bl.count;
      const BuiltTree::Node& bn = b.nodes[bl.first + (mirror ? k - bl.count : k)];
      ck_assert_int_eq(t.nodeLevel(n), l);
      ck_assert_uint_eq(t.mirrorOf(t.mirrorOf(n)), n);
      ck_assert_uint_eq(t.mirrorOf(n), mirror ? n - bl.count : n + bl.count);
      ck_assert_float_eq(t.radius(n), bn.radius);
      ck_assert_uint_eq(t.childCount(n), bn.child_count);
      // Relations: children contiguous in the next level and pointing back.
      if (l == 0) ck_assert_uint_eq(t.parent(n), kNoTreeNode);
      if (t.childCount(n) == 0) {
        ck_assert_int_eq(l, 2);
        ck_assert_uint_eq(t.firstChild(n), kNoTreeNode);
      }
      for (std::uint32_t c = 0; c < t.childCount(n); ++c) {
        ck_assert_int_eq(t.nodeLevel(t.firstChild(n) + c), l + 1);
        ck_assert_uint_eq(t.parent(t.firstChild(n) + c), n);
      }
      // The silhouette: the built one, flipped for a mirror image.
      const cv::Mat want = b.silhouettes[static_cast<std::size_t>(l)].mask(bn.pose, mirror);
      ck_assert_int_eq(cv::countNonZero(t.silhouetteMask(n) != want), 0);
      ck_assert_uint_eq(t.silhouetteArea(n), static_cast<std::uint32_t>(cv::countNonZero(want)));
      // The pose: the medoid's (mirrored), to the quantisation.
      const Pose p = b.database.pose(bn.pose), want_pose = mirror ? mirrorPose(p) : p;
      const Pose got = t.pose(n);
      ck_assert_float_eq(got.root.x, 0.0f);
      ck_assert_float_lt(std::fabs(got.root.y - want_pose.root.y), 0.01f);
      for (int j = 0; j < kNumJoints; ++j)
        ck_assert_float_lt(2.0f * std::acos(std::min(1.0f, std::fabs(glm::dot(got.rotations[j], want_pose.rotations[j])))),
                           glm::radians(0.3f));
      ck_assert_float_lt(std::fabs(std::remainder(t.heading(n) - headingOf(got.rotations[0]), 6.2831853f)), 1e-2f);
      // Spreads: never below the built ones, at most one unit above.
      for (int part = 0; part < kNumBodyParts; ++part) {
        const BodyPart bp = mirror ? mirrorPart(static_cast<BodyPart>(part)) : static_cast<BodyPart>(part);
        const float s = t.poseSpread(n, static_cast<BodyPart>(part)), want_s = bn.part_spread[static_cast<std::size_t>(index(bp))];
        ck_assert(s >= want_s - 1e-6f && s <= want_s + 2 * quantum);
      }
      ck_assert(t.rootHeightSpread(n) >= bn.height_spread - 1e-3f);
      ck_assert(t.rootRotationSpread(n) >= bn.root_spread - 1e-6f);
      // Members: a leaf's are its cluster's, mirrored with it, in the built order; inner nodes
      // have none.
      ck_assert_uint_eq(t.memberCount(n), l == 2 ? bn.members.size() : 0u);
      for (std::uint32_t i = 0; i < t.memberCount(n); ++i) {
        const Pose m = b.database.pose(bn.members[i]), want_m = mirror ? mirrorPose(m) : m;
        const Pose got_m = t.memberPose(n, i);
        for (int j = 0; j < kNumJoints; ++j)
          ck_assert_float_lt(2.0f * std::acos(std::min(1.0f, std::fabs(glm::dot(got_m.rotations[j], want_m.rotations[j])))),
                             glm::radians(0.3f));
        // the heading it was turned to (for a body upside down, headingOf its rotation is
        // another matter: the twist about the vertical is then ill-defined)
        const float entry = b.database.poses[bn.members[i]].heading, want_h = mirror ? -entry : entry;
        ck_assert_float_lt(std::fabs(std::remainder(t.memberHeading(n, i) - want_h, 6.2831853f)), 1e-3f);
        const glm::vec3 up = glm::mat3_cast(got_m.rotations[0]) * glm::vec3(0, 1, 0);
        if (up.y > 0.7f)  // upright: the pose faces where it was turned
          ck_assert_float_lt(std::fabs(std::remainder(t.memberHeading(n, i) - headingOf(got_m.rotations[0]), 6.2831853f)), 2e-2f);
        members += 1;
        medoid_found += bn.members[i] == bn.pose;
      }
    }
  }
  // every pose of the database in exactly one leaf, and each leaf's medoid among its members
  ck_assert_uint_eq(members, t.poseCount());
  ck_assert_uint_eq(medoid_found, t.level(2).node_count);
  ck_assert_int_eq(t.memberCount(0), 0);
}
END_TEST

START_TEST(test_span_distance_equals_dense_weighted_xor) {
  // Eq. 5–7 through the spans (d·|W| = Σ_{S_obs} w + Σ_{S_node} V) against the dense sum, on
  // random observed silhouettes with their nwXOR and wXOR weight maps, for nodes (mirror
  // images included) at every level.
  const Tree t = Tree::load(tree_path);
  std::mt19937 rng(4);
  int compared = 0;
  for (const SilhouetteDistance distance : {SilhouetteDistance::kNwXor, SilhouetteDistance::kWXor}) {
    for (int l = 0; l < t.levelCount(); ++l) {
      const TreeLevel& lv = t.level(l);
      for (int trial = 0; trial < 8; ++trial) {
        PyramidLevel obs;
        obs.allocate({lv.width, lv.height});
        randomObserved(rng, lv.width, lv.height).copyTo(obs.mask);
        PyramidOptions po;
        po.distance = distance;
        computeLevel(obs, po);
        const RowPrefixSums sums(signedWeightMap(obs.weight, obs.mask));
        for (int k = 0; k < 25; ++k) {
          const std::uint32_t n = lv.first_node + static_cast<std::uint32_t>(rng() % lv.node_count);
          const double dense = denseWeightedXor(t.silhouetteMask(n), obs.mask, obs.weight);
          const double spans = spanWeightedXor(t, n, sums, obs.inside_weight_sum);
          ck_assert_double_lt(std::fabs(spans - dense), 1e-4 * (1.0 + dense));
          ck_assert_double_gt(dense, 0.0);
          ++compared;
        }
      }
    }
  }
  ck_assert_int_eq(compared, 2 * 3 * 8 * 25);
}
END_TEST

START_TEST(test_truncation_is_rejected) {
  const std::size_t size = file_bytes.size();
  std::vector<std::size_t> cuts = {0, 1, 8, 399, 400, 401, size - 1, size - 8};
  for (std::size_t k = 1; k < 120; ++k) cuts.push_back(k * size / 120);
  for (const std::size_t cut : cuts) {
    const std::vector<std::uint8_t> part(file_bytes.begin(), file_bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    ck_assert_msg(rejected(writeBytes(part, "cut"), "truncated"), "a file cut at %zu loads", cut);
  }
}
END_TEST

START_TEST(test_flipped_bytes_are_rejected) {
  // Any changed byte fails the checksum.
  std::mt19937 rng(8);
  for (int k = 0; k < 150; ++k) {
    std::vector<std::uint8_t> bad = file_bytes;
    const std::size_t at = rng() % bad.size();
    bad[at] = static_cast<std::uint8_t>(bad[at] ^ (1u << (rng() % 8)));
    if (at >= offsetof(treefile::Header, checksum) && at < offsetof(treefile::Header, checksum) + 8) continue;
    ck_assert_msg(rejected(writeBytes(bad, "flip"), "corrupt"), "a flip at %zu loads", at);
  }
}
END_TEST

START_TEST(test_corruption_behind_a_valid_checksum) {
  // Damage with the checksum rewritten, so that the structural checks must catch it: each file
  // is rejected with a TreeError, or loads and is then safe to use from end to end — never a
  // crash, never an out-of-range node or run.
  std::mt19937 rng(12);
  int rejected_count = 0, tried = 0;
  const treefile::Header* h = reinterpret_cast<const treefile::Header*>(file_bytes.data());
  // Targets: the header, then the start of every section, then anywhere.
  std::vector<std::size_t> targets;
  for (std::size_t i = 0; i < sizeof(treefile::Header); i += 2) targets.push_back(i);
  for (const treefile::Section& s : {h->nodes, h->spreads, h->configs, h->silhouettes, h->strings, h->members, h->member_index})
    for (std::size_t i = 0; i < 40 && i < s.bytes; ++i) targets.push_back(s.offset + i);
  for (int k = 0; k < 100; ++k) targets.push_back(rng() % file_bytes.size());
  for (const std::size_t at : targets) {
    if (at >= offsetof(treefile::Header, checksum) && at < offsetof(treefile::Header, checksum) + 8) continue;
    std::vector<std::uint8_t> bad = file_bytes;
    bad[at] = static_cast<std::uint8_t>(rng() % 2 ? bad[at] ^ (1u << (rng() % 8)) : rng());
    if (bad[at] == file_bytes[at]) continue;
    fixChecksum(bad);
    const std::string path = writeBytes(bad, "struct");
    ++tried;
    try {
      const Tree t = Tree::load(path);
      useEverything(t);
    } catch (const TreeError& e) {
      ck_assert(std::string(e.what()).find(path) != std::string::npos);
      ++rejected_count;
    }
  }
  // Most of these changes break a checked invariant (the rest change a radius, a spread or a
  // pose within its range, which no check can tell from the truth).
  ck_assert_int_gt(rejected_count, tried / 3);
}
END_TEST

START_TEST(test_wrong_magic_version_and_body) {
  std::vector<std::uint8_t> bad = file_bytes;
  bad[0] = 'X';
  fixChecksum(bad);
  ck_assert(rejected(writeBytes(bad, "magic"), "not a tree file"));
  bad = file_bytes;
  const std::uint32_t version = treefile::kVersion + 1;
  std::memcpy(bad.data() + offsetof(treefile::Header, version), &version, 4);
  fixChecksum(bad);
  ck_assert(rejected(writeBytes(bad, "version"), "version " + std::to_string(treefile::kVersion + 1)));
  ck_assert(rejected(tree_path, "not 'B3'", "B3"));
  ck_assert(rejected(scratch + "/missing.mtree", "cannot open"));
  ck_assert(rejected(writeBytes({}, "empty"), "truncated"));
  ck_assert(rejected(scratch, "not a regular file"));
  // A renamed body (checksum fixed) is that body's tree.
  bad = file_bytes;
  std::memcpy(bad.data() + offsetof(treefile::Header, body), "B3\0", 3);
  fixChecksum(bad);
  const std::string b3 = writeBytes(bad, "b3");
  ck_assert(rejected(b3, "is for body 'B3', not 'A5'", "A5"));
  ck_assert(Tree::load(b3, "B3").body() == "B3");
}
END_TEST

// Sets environment variables for one test and puts them back (the tests may run in one process).
class ScopedEnvironment {
 public:
  ScopedEnvironment(std::initializer_list<const char*> names) {
    for (const char* n : names) {
      const char* v = std::getenv(n);
      saved_.push_back({n, v ? std::optional<std::string>(v) : std::nullopt});
    }
  }
  ~ScopedEnvironment() {
    for (const auto& [name, value] : saved_) {
      if (value)
        setenv(name.c_str(), value->c_str(), 1);
      else
        unsetenv(name.c_str());
    }
  }

 private:
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

START_TEST(test_default_tree_path) {
  const ScopedEnvironment restore({"MOCAP_TREE_DIR", "MOCAP_DATA_DIR", "XDG_CACHE_HOME", "HOME"});
  setenv("MOCAP_TREE_DIR", "/some/dir", 1);
  ck_assert(defaultTreePath("A5") == "/some/dir/A5.mtree");
  unsetenv("MOCAP_TREE_DIR");
  // With another data directory than the source tree's: the user's cache.
  setenv("MOCAP_DATA_DIR", scratch.c_str(), 1);
  setenv("XDG_CACHE_HOME", "/cache", 1);
  ck_assert(defaultTreePath("B3") == "/cache/gst-mocap/trees/B3.mtree");
  unsetenv("XDG_CACHE_HOME");
  setenv("HOME", "/home/u", 1);
  ck_assert(defaultTreePath("B3") == "/home/u/.cache/gst-mocap/trees/B3.mtree");
  // A tree installed with the data is found when the cache has none; the cache's comes first.
  std::filesystem::create_directories(scratch + "/trees");
  std::ofstream(scratch + "/trees/B3.mtree") << "x";
  ck_assert(defaultTreePath("B3") == scratch + "/trees/B3.mtree");
  const std::string cache = scratch + "/cache";
  setenv("XDG_CACHE_HOME", cache.c_str(), 1);
  std::filesystem::create_directories(cache + "/gst-mocap/trees");
  std::ofstream(cache + "/gst-mocap/trees/B3.mtree") << "x";
  ck_assert(defaultTreePath("B3") == cache + "/gst-mocap/trees/B3.mtree");
  std::filesystem::remove_all(cache);
  std::filesystem::remove_all(scratch + "/trees");
  unsetenv("XDG_CACHE_HOME");
  unsetenv("MOCAP_DATA_DIR");
  // From the build tree, with models/ writable: models/trees/.
  const std::string source = defaultTreePath("A5");
  if (access(MOCAP_SOURCE_DATA_DIR, W_OK) == 0)
    ck_assert(source == std::string(MOCAP_SOURCE_DATA_DIR) + "/trees/A5.mtree");
}
END_TEST

START_TEST(test_a_tree_is_shared_by_copies) {
  const Tree a = Tree::load(tree_path);
  const std::uint64_t before = useEverything(a);
  Tree b = a;
  { const Tree gone = a; }
  ck_assert_uint_eq(useEverything(b), before);
  Tree empty;
  ck_assert_uint_eq(empty.nodeCount(), 0u);
  ck_assert_int_eq(empty.levelCount(), 0);
}
END_TEST

START_TEST(test_unmirrored_two_level_tree) {
  // The other shapes a tree may have: no mirror images, two levels.
  TreeBuildOptions o = test::smallTreeOptions();
  o.database.mirror = false;
  o.database.sweeps = false;
  o.database.motions = {bundledMotionPath("13_39")};
  o.database.poses = 300;
  o.levels = {{160, 120, 0.02f}, {320, 240, 0.01f}};
  BuiltTree b = test::buildSmallTree(o);
  const std::string path = scratch + "/plain." + std::to_string(getpid()) + ".mtree";
  writeTree(b, path);
  const Tree t = Tree::load(path);
  ck_assert(!t.mirrored());
  ck_assert_int_eq(t.levelCount(), 2);
  ck_assert_uint_eq(t.nodeCount(), b.nodes.size());
  ck_assert_uint_eq(t.poseCount(), 300u);
  for (std::uint32_t n = 0; n < t.nodeCount(); ++n) {
    ck_assert_uint_eq(t.mirrorOf(n), kNoTreeNode);
    const BuiltTree::Node& bn = b.nodes[n];
    ck_assert_int_eq(t.nodeLevel(n), bn.level);
    ck_assert_uint_eq(t.childCount(n), bn.child_count);
    ck_assert_uint_eq(t.parent(n), bn.parent);
    const cv::Mat want = b.silhouettes[static_cast<std::size_t>(bn.level)].mask(bn.pose);
    ck_assert_int_eq(cv::countNonZero(t.silhouetteMask(n) != want), 0);
  }
  useEverything(t);
}
END_TEST

static Suite* treeSuite(void) {
  Suite* s = suite_create("tree");
  TCase* tc = tcase_create("core");
  tcase_add_unchecked_fixture(tc, buildOnce, removeOnce);
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_round_trip);
  tcase_add_test(tc, test_span_distance_equals_dense_weighted_xor);
  tcase_add_test(tc, test_truncation_is_rejected);
  tcase_add_test(tc, test_flipped_bytes_are_rejected);
  tcase_add_test(tc, test_corruption_behind_a_valid_checksum);
  tcase_add_test(tc, test_wrong_magic_version_and_body);
  tcase_add_test(tc, test_default_tree_path);
  tcase_add_test(tc, test_a_tree_is_shared_by_copies);
  tcase_add_test(tc, test_unmirrored_two_level_tree);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(treeSuite)
