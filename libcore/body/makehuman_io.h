// Readers for the MakeHuman files the body model is built from (models/body/makehuman/):
// Wavefront OBJ meshes, .target morphs, the .proxy fit of proxy741, .mhskel rigs, .mhw skinning
// weights, and our targets.tsv catalog. The formats are described in
// models/body/makehuman/BODY-MODELS.md §2, §6 and §7 (the "BODY-MODELS.md" cited in libcore/body).
//
// Every reader throws BodyDataError on a file that is missing or malformed, with a message of the
// form "<path>:<line>: <what is wrong>", so a bad install is reported, never crashed on.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace mocap {

/// A body data file is missing or malformed, or a body is asked for that does not exist.
class BodyDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A polygon mesh as read from an OBJ file (positions and faces only; texture coordinates and
/// normals are skipped, as the body model needs neither).
struct ObjMesh {
  std::vector<glm::vec3> vertices;       ///< file units (MakeHuman: decimetres)
  std::vector<std::vector<int>> faces;   ///< 0-based vertex indices, ≥ 3 per face
  std::vector<int> face_groups;          ///< per face, an index into group_names (-1: none)
  std::vector<std::string> group_names;  ///< the `g` names, in order of first use
};

/// @brief Reads an OBJ file: `v`, `f` (v, v/t, v/t/n, v//n; negative indices allowed) and `g`;
/// other statements are ignored.
ObjMesh readObj(const std::string& path);

/// One vertex displacement of a morph target.
struct TargetOffset {
  std::int32_t vertex;
  glm::vec3 delta;  ///< mesh units (dm)
};

/// @brief Reads a MakeHuman .target (BODY-MODELS.md §2): `index dx dy dz` lines, `#` comments.
/// Stricter than MakeHuman, which skips lines of other lengths: here a data line that is not
/// four numbers is an error, so that a truncated file is caught. Indices must be below
/// `vertex_count`.
std::vector<TargetOffset> readTarget(const std::string& path, int vertex_count);

/// How proxy741 hangs on the base mesh (BODY-MODELS.md §6).
struct ProxyFit {
  struct Vertex {
    std::array<int, 3> refs{};          ///< base-mesh vertices
    glm::vec3 weights{0.0f};            ///< barycentric weights of refs (sum 1)
    glm::vec3 offset{0.0f};             ///< dm, scaled per axis by the body's size
  };
  std::vector<Vertex> vertices;         ///< in the order of the proxy OBJ's `v` lines
  /// Per axis (x, y, z): the base vertices whose distance along that axis, divided by
  /// `scale_distance`, scales the offsets.
  std::array<std::array<int, 2>, 3> scale_refs{};
  glm::vec3 scale_distance{1.0f};
};

/// @brief Reads a .proxy file: its scale lines and the `verts` section; sections after it
/// (`delete_verts`, `weights`, …) are not used by proxy741 and are rejected. Reference indices
/// must be below `base_vertex_count`.
ProxyFit readProxy(const std::string& path, int base_vertex_count);

/// A MakeHuman skeleton (.mhskel, BODY-MODELS.md §7).
struct MhSkeleton {
  struct Bone {
    std::string name;
    std::string head, tail;                    ///< joint names
    std::string parent;                        ///< empty for a root
    std::vector<std::string> reference;        ///< bones of the default rig it stands for
    std::vector<std::string> weights_reference;  ///< if not empty, used for weights instead
  };
  std::vector<Bone> bones;
  std::map<std::string, std::vector<int>> joints;  ///< joint name → base-mesh vertices

  /// The bone called `name`, or nullptr.
  const Bone* bone(const std::string& name) const;
};

/// @brief Reads a .mhskel; every bone's head and tail must name a joint, every joint's vertices
/// must be below `base_vertex_count`.
MhSkeleton readSkeleton(const std::string& path, int base_vertex_count);

/// Skinning weights per bone of the default rig (.mhw): bone → (vertex, weight) pairs, as in the
/// file (not normalised).
using MhWeights = std::map<std::string, std::vector<std::pair<int, float>>>;

/// @brief Reads a .mhw weights file; vertices must be below `base_vertex_count`.
MhWeights readWeights(const std::string& path, int base_vertex_count);

/// One row of targets.tsv: a target as MakeHuman names it, and the file holding its content.
/// Identical targets (MakeHuman has many: BODY-MODELS.md §1) are shipped once and named by
/// several rows.
struct TargetEntry {
  std::string logical_path;  ///< e.g. targets/macrodetails/height/male-young-…-maxheight.target
  std::string stored_path;   ///< relative to the catalog's directory
  std::int64_t bytes = 0;    ///< size of the stored file, checked before reading it
};

/// @brief Reads targets.tsv (columns: logical_path, bytes, git_blob_sha1, stored_path).
std::vector<TargetEntry> readTargetCatalog(const std::string& path);

}  // namespace mocap
