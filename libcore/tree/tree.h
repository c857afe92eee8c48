// The shape hierarchy of DESIGN.md §1.3 as the tracker reads it: a tree file, mmapped and
// checked once, then read in place (docs/tree.md describes the file and how it is built).
//
// Canonical frame. Every node's silhouette is what the tree camera (camera(), the default
// Camera::standard(320, 240)) sees of the body in the node's pose with the root's horizontal
// position removed (Hips at x = z = 0; its height and whole orientation, turn about the
// vertical included, kept). Level l's silhouettes are that whole frame at the level's size
// (80×60, 160×120, 320×240 by default: the camera scaled with Camera::scaled, the finest
// render shrunk by area averaging as silhouette/pyramid.h shrinks the observed mask). The
// tracker maps canonical pixels into its observed window with a scale and shift of its own.
//
// Nodes. Global indices, level 0 (coarsest) first; each level's nodes are contiguous, and so
// are each node's children, in the next level. A node holds a representative pose (the medoid
// of its cluster), its silhouette at its level, the radius of its cluster and the spread of its
// members' joint angles. Every pose of the database is a member of exactly one leaf; a node's
// members are those of the leaves below it.
//
// Mirror images. A tree built with mirroring (the default) stores the first half of each level
// and derives the second half by mirroring: node first + s + i (s = half the level) is node
// first + i with left and right swapped — its pose mirrorPose'd, its silhouette flipped left to
// right, its parent and children the mirrors of the original's. Nothing in this interface
// depends on it; mirrorOf() tells.
//
// Threads. A Tree is read-only; any number of threads may use one at once. Copies share the
// mapping.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "body/pose.h"
#include "render/camera.h"
#include "tree/span_code.h"
#include "tree/tree_format.h"

namespace mocap {

/// @brief A tree file that cannot be used; the message names the file and says what is wrong.
class TreeError : public std::runtime_error {
  using runtime_error::runtime_error;
};

inline constexpr std::uint32_t kNoTreeNode = 0xffffffffu;

/// @brief One level of the tree.
struct TreeLevel {
  int width = 0, height = 0;         ///< silhouette size (pixels)
  std::uint32_t first_node = 0;      ///< global index of its first node
  std::uint32_t node_count = 0;      ///< mirror images included
  /// The largest within-cluster distance given to the clustering at this level: d_XOR of
  /// eq. 4, the fraction of the level's width·height pixels that differ. The pruning
  /// threshold source (DESIGN.md §1.2): every member of a node lies within it of the node's
  /// silhouette, so radius() ≤ cluster_distance (docs/tree.md, "Clustering") — but for a finer
  /// cluster already wider than it at this level, which is left a cluster of its own.
  float cluster_distance = 0.0f;
};

/// @brief A loaded (mmapped) tree file; read-only; cheap to share between threads.
class Tree {
 public:
  /// An empty tree (no levels, no nodes), to be assigned a loaded one.
  Tree() = default;

  /// @brief Maps and checks a tree file: header, sizes, checksum, every record and every
  /// silhouette's code. With a non-empty `expected_body` the tree must be that body's.
  /// @throws TreeError with the path and what is wrong (missing, truncated, corrupt, another
  /// version or body).
  static Tree load(const std::string& path, const std::string& expected_body = "");

  const std::string& path() const { return path_; }
  /// @brief The body model (size name, body_model.h) the tree was built for.
  const std::string& body() const { return body_; }
  /// @brief The tree camera: the finest level's (Camera::standard(320, 240) by default).
  const Camera& camera() const { return camera_; }

  int levelCount() const { return static_cast<int>(levels_.size()); }
  /// @brief Level l = 0 (coarsest) .. levelCount() − 1.
  const TreeLevel& level(int l) const { return levels_[static_cast<std::size_t>(l)]; }
  std::uint32_t nodeCount() const { return node_count_; }

  int nodeLevel(std::uint32_t n) const { return ref(n).level; }
  /// @brief kNoTreeNode for level-0 nodes.
  std::uint32_t parent(std::uint32_t n) const {
    const Ref r = ref(n);
    return r.level == 0 ? kNoTreeNode : mirrorIn(r.rec->parent, r.level - 1, r.mirrored);
  }
  /// @brief The first of the node's childCount() children (contiguous, in level l + 1);
  /// kNoTreeNode for a leaf.
  std::uint32_t firstChild(std::uint32_t n) const {
    const Ref r = ref(n);
    return r.rec->child_count == 0 ? kNoTreeNode : mirrorIn(r.rec->first_child, r.level + 1, r.mirrored);
  }
  std::uint32_t childCount(std::uint32_t n) const { return ref(n).rec->child_count; }
  /// @brief The largest silhouette distance (d_XOR, eq. 4, at the node's level) from the node's
  /// silhouette to any member pose's.
  float radius(std::uint32_t n) const { return ref(n).rec->radius; }

  /// @brief The node's representative (medoid) pose, decoded (about 0.1° of quantisation per
  /// joint); root at x = z = 0.
  Pose pose(std::uint32_t n) const;
  /// @brief The heading (turn about the vertical, radians in [0, 2π)) of pose(n)'s root.
  float heading(std::uint32_t n) const;
  /// @brief The largest angle (radians) between the node's and any member pose's local joint
  /// rotation, over the joints of part p (the root's excluded: see rootRotationSpread).
  /// Rounded up to π/255.
  float poseSpread(std::uint32_t n, BodyPart p) const;
  /// @brief The same for the root's whole rotation (heading included), radians.
  float rootRotationSpread(std::uint32_t n) const;
  /// @brief The largest difference of the root's height, mm (rounded up to 4 mm).
  float rootHeightSpread(std::uint32_t n) const;

  /// @brief The poses of the database that a leaf stands for (its cluster's members, the
  /// medoid among them): their silhouettes are all within radius() of the leaf's. 0 for an
  /// inner node. Poses whose silhouettes match can still differ where a silhouette cannot
  /// tell — a body seen from behind looks like its mirror image from the front — which is what
  /// the tracker's prior chooses between.
  std::uint32_t memberCount(std::uint32_t n) const {
    const Ref r = ref(n);
    if (r.level + 1 != levelCount()) return 0;
    const std::uint32_t leaf = r.stored - records_.back().stored_first;
    return member_index_[leaf + 1] - member_index_[leaf];
  }
  /// @brief Member i (< memberCount(n)) of leaf n, decoded as pose(n) is.
  Pose memberPose(std::uint32_t n, std::uint32_t i) const;
  /// @brief Its heading, radians in [0, 2π).
  float memberHeading(std::uint32_t n, std::uint32_t i) const;

  /// @brief The node's silhouette at its level's resolution, row by row: calls
  /// f(row, x0, x1) for every run [x0, x1) of foreground, rows in increasing order, runs in
  /// increasing x within a row. A few nanoseconds a run (docs/tree.md). Always inlined, as the
  /// decoder is: what f accumulates then stays in the caller's registers.
  template <class F>
  MOCAP_SPANCODE_INLINE void forEachSpan(std::uint32_t n, F&& f) const {
    const Ref r = ref(n);
    const std::uint8_t* code = silhouettes_ + r.rec->silhouette_offset;
    const int width = levels_[static_cast<std::size_t>(r.level)].width;
    if (!r.mirrored)
      spancode::decode<false, false>(code, 0, r.rec->top, r.rec->bottom, width, f);
    else
      spancode::decode<false, true>(code, 0, r.rec->top, r.rec->bottom, width, f);
  }
  /// @brief Rows spanned by the silhouette: [top, bottom); top == bottom when it is empty.
  int silhouetteTop(std::uint32_t n) const { return ref(n).rec->top; }
  int silhouetteBottom(std::uint32_t n) const { return ref(n).rec->bottom; }
  /// @brief Foreground pixels.
  std::uint32_t silhouetteArea(std::uint32_t n) const { return ref(n).rec->area; }
  /// @brief The silhouette as a CV_8U mask of the level's size (255 = foreground), for tests
  /// and pictures.
  cv::Mat silhouetteMask(std::uint32_t n) const;

  /// @brief Whether the second half of each level mirrors the first (see the header).
  bool mirrored() const { return mirrored_; }
  /// @brief The node's mirror image (left and right swapped), kNoTreeNode in a tree built
  /// without mirroring.
  std::uint32_t mirrorOf(std::uint32_t n) const;

  /// @brief The source clips (names).
  const std::vector<std::string>& motions() const { return motions_; }
  /// @brief What the builder recorded ("key", "value"): options, held-out clips, counts, times.
  const std::vector<std::pair<std::string, std::string>>& notes() const { return notes_; }
  /// @brief A note's value, or "" when there is none.
  std::string note(const std::string& key) const;
  /// @brief The number of poses in the database the tree was built from.
  std::uint32_t poseCount() const { return pose_count_; }
  std::size_t fileBytes() const { return file_bytes_; }

 private:
  struct Mapping;
  struct Ref {
    const treefile::NodeRecord* rec;
    std::uint32_t stored;  // index of the record
    int level;
    bool mirrored;
  };
  Ref ref(std::uint32_t n) const {
    int l = 0;
    while (l + 1 < static_cast<int>(records_.size()) && n >= records_[static_cast<std::size_t>(l + 1)].first_node) ++l;
    const treefile::LevelRecord& lr = records_[static_cast<std::size_t>(l)];
    std::uint32_t local = n - lr.first_node;
    const bool mirrored = local >= lr.stored_count;
    if (mirrored) local -= lr.stored_count;
    const std::uint32_t stored = lr.stored_first + local;
    return {nodes_ + stored, stored, l, mirrored};
  }
  const treefile::MemberRecord& member(std::uint32_t n, std::uint32_t i, bool* mirrored) const;
  Pose decode(std::uint32_t config, std::uint16_t heading, bool mirrored) const;
  // A stored node's global index `g` of level l, or its mirror image's.
  std::uint32_t mirrorIn(std::uint32_t g, int l, bool mirrored) const {
    return mirrored ? g + records_[static_cast<std::size_t>(l)].stored_count : g;
  }

  std::shared_ptr<const Mapping> mapping_;
  std::string path_, body_;
  Camera camera_;
  std::vector<TreeLevel> levels_;
  std::vector<treefile::LevelRecord> records_;
  const treefile::NodeRecord* nodes_ = nullptr;
  const treefile::SpreadRecord* spreads_ = nullptr;
  const treefile::ConfigRecord* configs_ = nullptr;
  std::vector<std::array<glm::quat, kNumJoints>> rotations_;  // configs_' rotations, unpacked
  const treefile::MemberRecord* members_ = nullptr;
  const std::uint32_t* member_index_ = nullptr;  // per stored leaf, and the end
  const std::uint8_t* silhouettes_ = nullptr;
  std::uint32_t node_count_ = 0;
  std::uint32_t pose_count_ = 0;
  bool mirrored_ = false;
  std::size_t file_bytes_ = 0;
  std::vector<std::string> motions_;
  std::vector<std::pair<std::string, std::string>> notes_;
};

/// @brief Where `mocap-tree build` writes a body's tree by default and treefilter looks for it:
/// $MOCAP_TREE_DIR/<body>.mtree when that is set; else dataPath("trees/<body>.mtree") when the
/// data directory is the source tree's models/ and writable; else the user's cache,
/// $XDG_CACHE_HOME/gst-mocap/trees/<body>.mtree ($XDG_CACHE_HOME defaulting to ~/.cache), unless
/// only the data directory has one (a tree installed with the data: dataPath("trees/…")).
std::string defaultTreePath(const std::string& body);

/// @brief Prefix sums along each row of a CV_32F map: row(y)[x] = Σ_{x' < x} map(y, x'), so a
/// run [x0, x1) sums to row(y)[x1] − row(y)[x0].
class RowPrefixSums {
 public:
  RowPrefixSums() = default;
  explicit RowPrefixSums(const cv::Mat& map) { assign(map); }
  /// @brief Recomputes for `map` (CV_32F), reusing the memory.
  void assign(const cv::Mat& map);
  int width() const { return width_; }
  int height() const { return height_; }
  const float* row(int y) const { return sums_.data() + static_cast<std::size_t>(y) * (width_ + 1); }

 private:
  int width_ = 0, height_ = 0;
  std::vector<float> sums_;
};

/// @brief The signed weight map V of the span distance: w outside the observed silhouette, −w
/// inside (weight CV_32F, mask CV_8U of one size).
cv::Mat signedWeightMap(const cv::Mat& weight, const cv::Mat& observed_mask);

/// @brief Σ w(k) over the pixels where node n's silhouette and the observed one differ, i.e.
/// d·|W| of eq. 4–7: Σ_{k∈S_obs} w + Σ_{k∈S_node} V, the first sum given
/// (`observed_weight_sum`, PyramidLevel::inside_weight_sum) and the second summed over the
/// node's runs from `v_sums`, the row prefix sums of signedWeightMap at the node's level.
double spanWeightedXor(const Tree& tree, std::uint32_t n, const RowPrefixSums& v_sums,
                       double observed_weight_sum);

/// @brief The same distance computed densely, pixel by pixel (for tests and comparison).
double denseWeightedXor(const cv::Mat& node_mask, const cv::Mat& observed_mask, const cv::Mat& weight);

}  // namespace mocap
