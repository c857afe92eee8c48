// Building a tree (DESIGN.md §1.3; docs/tree.md): the pose database, its silhouettes at every
// level, hierarchical clustering from the finest level up, and the tree file.
//
//  1. Poses (pose_database.h), in the canonical frame of tree.h.
//  2. Render: the stored half of the database (with mirroring, the other half is its mirror
//     image) posed on the body and rendered by the tree camera at the finest level's size, on
//     every thread with a Renderer each; the coarser levels shrunk from it as the silhouette
//     pyramid shrinks the observed mask.
//  3. Cluster, finest level first: the poses into clusters of silhouettes at most that level's
//     cluster distance from their centre (clustering.h), then those clusters, by their medoids'
//     silhouettes at the next coarser level, into that level's clusters, and so on. A node's
//     representative is the medoid of its members (every pose below it): the member whose
//     silhouette's largest distance to the others' is least; its radius that largest distance.
//  4. Write (tree_format.h): nodes ordered level by level, each node's children contiguous.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "render/camera.h"
#include "tree/bit_silhouette.h"
#include "tree/pose_database.h"
#include "tree/tree.h"

namespace mocap {

/// @brief One level to build: its silhouette size and the clustering's largest within-cluster
/// distance (d_XOR, eq. 4: the fraction of the level's pixels that differ).
struct TreeLevelOptions {
  int width = 0, height = 0;
  float cluster_distance = 0.0f;
};

/// @brief The default levels: the paper's 80×60, 160×120 and 320×240, with cluster distances
/// that give the default 57,000-pose database about the paper's node counts (docs/tree.md).
std::vector<TreeLevelOptions> defaultTreeLevels();

/// @brief The height of the body the default cluster distances are for: the default body, A5.
inline constexpr double kReferenceHeightCm = 170.0;

/// @brief What to build.
struct TreeBuildOptions {
  std::string body = kDefaultBodyName;  ///< a body size name (body_model.h)
  PoseDatabaseOptions database;
  /// Coarse to fine, 1 to 4 levels; the last is rendered (the tree camera's size, at most
  /// 1024 wide), the others must be smaller, of the same aspect ratio.
  std::vector<TreeLevelOptions> levels = defaultTreeLevels();
  /// The levels' cluster distances are for a body of kReferenceHeightCm; a body of height h
  /// uses them × (h / kReferenceHeightCm)², since a silhouette's area — and so the XOR that a
  /// given change of pose makes — grows with the square of the body's size. Without this a
  /// child's tree would have a tenth of the nodes. The file records the distances used.
  bool scale_distances_to_body = true;
  int threads = 0;  ///< 0: one per processor

  /// @brief Valid values; on failure `why` says what is wrong.
  bool Check(std::string* why = nullptr) const;
};

/// @brief Progress: the phase ("poses", "render", "cluster 320x240", ..., "write"), work done,
/// total work (0 when unknown). Called from the building thread.
using TreeProgress = std::function<void(const std::string& phase, std::size_t done, std::size_t total)>;

/// @brief A tree in memory, as built: everything the file holds, plus every pose's silhouettes
/// and the clusters' members (for tests and statistics).
///
/// Node numbering here is the file's order of the stored nodes (level 0 first, children
/// contiguous); with mirroring, the file adds each level's mirror images after its stored nodes.
struct BuiltTree {
  struct Node {
    int level = 0;
    std::uint32_t parent = kNoTreeNode;       ///< index into nodes
    std::uint32_t first_child = kNoTreeNode;  ///< index into nodes
    std::uint32_t child_count = 0;
    std::uint32_t pose = 0;                   ///< the medoid: index into database.poses
    std::uint32_t radius_pixels = 0;          ///< largest XOR to a member's silhouette
    float radius = 0.0f;                      ///< the same as d_XOR
    std::array<float, kNumBodyParts> part_spread{};  ///< radians
    float root_spread = 0.0f;                 ///< radians
    float height_spread = 0.0f;               ///< mm
    std::vector<std::uint32_t> members;       ///< every pose below, indices into database.poses
  };
  struct LevelInfo {
    TreeLevelOptions options;
    std::uint32_t first = 0, count = 0;  ///< stored nodes
    std::uint32_t threshold_pixels = 0;
  };
  struct Seconds {
    double poses = 0, render = 0, cluster = 0, write = 0;
  };

  std::string body;
  Camera camera;  ///< the finest level's
  PoseDatabase database;
  std::vector<SilhouetteStore> silhouettes;  ///< per level, per stored pose
  std::vector<LevelInfo> levels;
  std::vector<Node> nodes;
  std::vector<std::uint32_t> leaf_of_pose;   ///< per stored pose: its leaf (index into nodes)
  /// Mean XOR (pixels, finest level) between sample poses' flipped silhouettes and their
  /// mirror images' rendered ones: how far the body is from symmetric (0 when not mirrored).
  double mirror_asymmetry_pixels = 0.0;
  Seconds seconds;
  std::vector<std::pair<std::string, std::string>> notes;  ///< written with the file
};

/// @brief Builds a tree. Throws std::invalid_argument on bad options, BodyDataError or
/// MotionError on bad data, std::runtime_error when rendering fails.
BuiltTree buildTree(const TreeBuildOptions& options, const TreeProgress& progress = {});

/// @brief Writes the tree file (atomically: a temporary file renamed; parent directories
/// created) and returns its size in bytes. Records the time taken in tree.seconds.write.
/// Throws TreeError when the file cannot be written.
std::size_t writeTree(BuiltTree& tree, const std::string& path);

}  // namespace mocap
