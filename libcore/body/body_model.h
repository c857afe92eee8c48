// The body model: a skinned low-poly human mesh of one of the 30 body sizes (DESIGN.md §1.3),
// built from MakeHuman's CC0 assets in models/body/ (see models/body/README.md).
//
// Units and frames are those of pose.h: millimetres, the body frame (y up, ground at y = 0 under
// the feet, facing +z, the body's left towards +x); the rest pose is MakeHuman's A-pose (arms
// about 45° down), and every joint's rest frame is the body frame. The Hips joint is at x = z = 0.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "body_shape.h"
#include "makehuman_io.h"
#include "pose.h"
#include "skeleton.h"

namespace mocap {

/// @brief The size the project uses when none is chosen: "A5", the JIS men's A body type at
/// 170 cm (chest 92, waist 80), the most common adult men's size and close to the mean height of
/// Japanese men; one of the few rows of the table a source confirms (models/body/README.md).
inline constexpr const char* kDefaultBodyName = "A5";

/// A body at rest, ready to be posed and rendered.
struct BodyModel {
  BodySize size;                             ///< the size it was built for
  std::vector<glm::vec3> vertices;           ///< rest positions (mm, body frame)
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< counter-clockwise seen from outside
  std::vector<BodyPart> triangle_parts;      ///< per triangle, from its dominant joint
  /// Per vertex, up to 4 joints (index into the 27) and their weights, heaviest first; the
  /// weights sum to 1 and unused slots have weight 0 (and joint 0).
  std::vector<std::array<std::uint8_t, 4>> skin_joints;
  std::vector<glm::vec4> skin_weights;
  RestSkeleton skeleton;                     ///< joint positions (mm, body frame)
  /// Height as MakeHuman measures it (Y extent of the base mesh's `body` group, mm); the
  /// rendered mesh is within a few mm of it.
  float measured_height_mm = 0.0f;
  /// Volume inside the shaped MakeHuman body (the base mesh's closed `body` surface, litres);
  /// the sizes' weight_kg is this at 1 kg/L. proxy741 encloses about 7 % less.
  float body_volume_litres = 0.0f;
};

/// A posed body: what a renderer draws.
struct PosedBody {
  std::vector<glm::vec3> vertices;  ///< mm, world frame
  std::vector<glm::vec3> normals;   ///< unit, area-weighted averages of the triangle normals
  JointTransforms joints;           ///< forward kinematics of the pose
};

/// @brief Loads body models from a body data directory (models/body), keeping what all sizes share
/// (base mesh, proxy fit, rig, skinning, triangles and parts) so that building several sizes
/// reads it once. Loading is safe from several threads at once (load() is const).
class BodyModelLoader {
 public:
  /// @brief Reads the shared assets and the size table of `directory` (default:
  /// dataPath("body")). Throws BodyDataError when a file is missing or malformed.
  explicit BodyModelLoader(const std::string& directory = std::string());
  ~BodyModelLoader();
  /// A moved-from loader can only be assigned to or destroyed.
  BodyModelLoader(BodyModelLoader&&) noexcept;
  BodyModelLoader& operator=(BodyModelLoader&&) noexcept;

  /// The body sizes of the table, in its order.
  const std::vector<BodySize>& sizes() const;
  /// Their names.
  std::vector<std::string> names() const;
  /// @brief The size called `name`; throws BodyDataError listing the valid names if there is none.
  const BodySize& size(const std::string& name) const;

  /// @brief Builds the body of size `name` (throws BodyDataError on an unknown name or bad data).
  BodyModel load(const std::string& name) const;
  /// @brief Builds a body of any shape (BodyShape::Check() must hold); `size` is copied into the
  /// model as it is, its shape is the one used.
  BodyModel build(const BodySize& size) const;

 private:
  struct Assets;
  std::unique_ptr<const Assets> assets_;
};

/// @brief The names of the body sizes in dataPath("body/sizes.tsv").
std::vector<std::string> bodySizeNames();

/// @brief Loads one body from dataPath("body") (a convenience over BodyModelLoader: building
/// several bodies is cheaper through one loader).
BodyModel loadBodyModel(const std::string& name = kDefaultBodyName);

/// @brief Poses a body: linear blend skinning of the rest vertices by the joints' skinning
/// matrices (pose.h), then vertex normals (so the renderer need not compute them). Reuses
/// `out`'s buffers; 10–20 µs for proxy741's 741 vertices.
void poseBody(const BodyModel& body, const Pose& pose, PosedBody& out);

/// @brief Linear blend skinning with given skinning matrices (world_from_rest per joint).
void skinVertices(const BodyModel& body, const std::array<glm::mat4, kNumJoints>& skinning,
                  std::vector<glm::vec3>& vertices);
/// @brief The same for the vertices of `which` only; the others of `vertices` (sized to the
/// body's) keep their values.
void skinVertices(const BodyModel& body, const std::array<glm::mat4, kNumJoints>& skinning,
                  const std::vector<std::uint32_t>& which, std::vector<glm::vec3>& vertices);

/// @brief Area-weighted vertex normals of a triangle mesh (outward for counter-clockwise
/// triangles); a vertex with no area gets (0, 1, 0).
void vertexNormals(const std::vector<glm::vec3>& vertices,
                   const std::vector<std::array<std::uint32_t, 3>>& triangles, std::vector<glm::vec3>& normals);

/// @brief Volume enclosed by a closed triangle mesh (divergence theorem; mm³ for mm vertices).
/// proxy741 has small holes at the eyes and mouth; they change the result by well under 0.1 %.
double meshVolume(const std::vector<glm::vec3>& vertices, const std::vector<std::array<std::uint32_t, 3>>& triangles);

}  // namespace mocap
