// Reading Biovision Hierarchy (BVH) motion files, and forward kinematics on their skeleton.
//
// The motions the tree is built from (DESIGN.md §1.3) and that mocapsrc plays come as BVH from
// other studios' skeletons; this module reads any of them as written, and retarget.h maps them
// onto our 27 joints.
//
// What the reader accepts:
//   - HIERARCHY with one ROOT, JOINTs and End Sites in braces, nested to any sensible depth;
//     keywords in any case, tabs, CRLF or CR line ends and odd whitespace; braces may touch the
//     words next to them. A joint's name is the rest of its line (some tools write spaces).
//   - CHANNELS n followed by n distinct names out of X/Y/Z position and X/Y/Z rotation, in any
//     order (0 to 6 on any joint; 3 and 6 are what files use).
//   - MOTION, "Frames: n", "Frame Time: t", then one line of numbers per frame.
//
// How channels are read (one row of a frame, per joint):
//   - Rotation channels (degrees) compose in the order listed: "Zrotation Xrotation Yrotation"
//     is Rz·Rx·Ry, so the last one listed acts first on a vector in the joint's frame.
//   - A position channel gives that coordinate of the joint's position in its parent's frame and
//     replaces the OFFSET's coordinate, wherever it stands in the list. This is what exporters mean
//     by it: files with 6 channels on every joint repeat the OFFSETs in their position channels,
//     and root positions are absolute — 10_01.bvh and cmuGolf.bvh have a root OFFSET of
//     (−6, 38, 32) and (21, 89, −21) and position channels holding the full hip height.
//   - local = T(position) · R(rotations); world = world(parent) · local. With every rotation zero
//     and every joint at its OFFSET a file shows its rest pose, in which all joint frames are
//     parallel to the file's world axes.
//
// Frame counts. Fewer data rows than "Frames" is an error (a truncated file). Exactly one row
// more is accepted (some exporters write it: assimp's Boxing_Toes.bvh has 3070 rows for
// Frames: 3069, says models/motions/cmu/provenance/): it is checked like any row, then dropped, and a note is added to
// Bvh::warnings. More than one extra row is an error.
//
// Errors: every malformed input throws MotionError, whose message starts with "file:line: ".
// Limits that keep a hostile file from exhausting the stack or memory: the hierarchy is read
// with an explicit stack, nested at most kMaxBvhDepth deep, with at most kMaxBvhJoints joints;
// "Frames" is at most kMaxBvhFrames, and memory is reserved for the rows the rest of the file
// can hold (two bytes a value at least), not for the count it claims.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace mocap {

/// @brief The error of everything in mocap/ that reads a file: a BVH, a joint map.
/// what() is "file:line: what is wrong" (or "file: what is wrong" when no line applies).
class MotionError : public std::runtime_error {
 public:
  MotionError(const std::string& file, int line, const std::string& message);

  const std::string& file() const { return file_; }
  /// 1-based line of the problem, 0 when it concerns the whole file.
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

inline constexpr int kMaxBvhDepth = 128;
inline constexpr int kMaxBvhJoints = 4096;
inline constexpr int kMaxBvhFrames = 10'000'000;

/// @brief One channel of a BVH joint.
enum class BvhChannel : std::uint8_t { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

/// @brief The length unit of a BVH file's numbers.
enum class LengthUnit {
  kAuto,  ///< detect from the rest skeleton's size (see detectLengthUnit)
  kMillimetre,
  kCentimetre,
  kMetre,
  kInch,
  /// The CMU ASF length unit, 1/0.45 inch = 56.44 mm: CMU's skeletons say "length 0.45" (inches
  /// scaled by 0.45) and B. Hahne's cgspeed BVH conversion keeps those numbers.
  kCmuAsf,
};

/// Millimetres per unit (0 for kAuto).
double millimetresPerUnit(LengthUnit unit);
/// "mm", "cm", "m", "in", "cmu-asf" or "auto".
const char* lengthUnitName(LengthUnit unit);

/// @brief One joint of a BVH skeleton.
struct BvhJoint {
  std::string name;
  int parent = -1;            ///< index into Bvh::joints, −1 for the root
  std::vector<int> children;  ///< in file order
  glm::dvec3 offset{0.0};     ///< position in the parent's frame, file units
  std::vector<BvhChannel> channels;
  int first_channel = 0;  ///< column of channels[0] in a frame row
  bool has_end_site = false;
  glm::dvec3 end_site{0.0};  ///< End Site OFFSET in this joint's frame
  int line = 0;              ///< where the joint is declared, for messages
};

/// @brief A parsed BVH file.
struct Bvh {
  std::string path;              ///< as given to readBvh (or the name given to parseBvh)
  std::vector<BvhJoint> joints;  ///< in file order, so parents come before their children
  int num_channels = 0;          ///< values per frame row
  int num_frames = 0;
  double frame_time = 0.0;              ///< seconds
  std::vector<float> values;            ///< num_frames × num_channels, row after row
  LengthUnit unit = LengthUnit::kAuto;  ///< the file's unit: given, or detected (never kAuto)
  double rest_extent = 0.0;             ///< largest side of the rest skeleton's bounding box, file units
  std::vector<std::string> warnings;    ///< things accepted but worth telling (an extra data row)

  const float* frame(int f) const { return values.data() + static_cast<std::size_t>(f) * num_channels; }
  /// Index of the joint called `name`, or −1.
  int findJoint(std::string_view name) const;
  double millimetresPerUnit() const { return mocap::millimetresPerUnit(unit); }
};

/// @brief Options of readBvh / parseBvh.
struct BvhOptions {
  /// The file's unit; kAuto detects it with detectLengthUnit.
  LengthUnit unit = LengthUnit::kAuto;
};

/// @brief Reads a BVH file. Throws MotionError (with file and line) on anything malformed,
/// and when the file cannot be read.
Bvh readBvh(const std::string& path, const BvhOptions& options = {});

/// @brief Parses BVH text; `name` stands for the file in messages and in Bvh::path.
Bvh parseBvh(std::string_view text, const std::string& name, const BvhOptions& options = {});

/// @brief The unit in which a skeleton whose rest pose spans `rest_extent` (largest side of its
/// bounding box, which for a standing human is about the height or the arm span) is a human.
///
/// The rule: among m, CMU ASF units, in, cm and mm, the unit that brings the extent closest, on a
/// log scale, to 1.6 m (joint centres span a little less than a body's height). The boundaries
/// are at 6.7, 42, 100 and 506 file units, so any person from 1.0 to 2.1 m is found in m, cm and
/// mm; in inches and CMU units the ranges touch (a 1 m child in inches reads as CMU units).
/// The CMU files: cgspeed ones span 24–28 CMU units, 10_01.bvh 64 inches, the DAZ-style ones and
/// cmuGolf.bvh about 160 cm.
LengthUnit detectLengthUnit(double rest_extent);

/// @brief World transforms of every joint of a BVH skeleton in one frame (file units and axes).
struct BvhTransforms {
  std::vector<glm::dvec3> positions;  ///< joint origins
  std::vector<glm::dquat> rotations;  ///< world_from_joint; identity in the rest pose
  std::vector<glm::dvec3> end_sites;  ///< End Site positions (the joint's position if it has none)
};

/// @brief Forward kinematics of frame `frame` (0-based; must be in range).
BvhTransforms bvhForwardKinematics(const Bvh& bvh, int frame);

/// @brief The rest pose: every rotation zero, every joint at its OFFSET.
BvhTransforms bvhRestTransforms(const Bvh& bvh);

}  // namespace mocap
