// Writing motions of our 27-joint skeleton as Biovision Hierarchy (BVH), the reader's
// counterpart (bvh.h): what posefilesink exports, and what animation tools (Blender, three.js,
// MotionBuilder) import.
//
// The layout:
//   - HIERARCHY: ROOT Hips, then every joint of skeleton.h as a JOINT under its parent, children in
//     the order of the skeleton table. OFFSETs are the rest skeleton's (RestSkeleton, body frame:
//     y up, the body facing +z, its left towards +x) in the chosen unit. The root's OFFSET is
//     (0, 0, 0): its position channels hold the whole root position, so readers that add the
//     OFFSET to them (three.js) and readers that replace it (Blender, ours) agree.
//   - Each leaf (Head, the two HandFinger1s and ToeBases) ends in an End Site that continues its
//     bone by half its length: the leaves' display length in animation tools; no joint depends
//     on it.
//   - Channels: the root "Xposition Yposition Zposition Zrotation Xrotation Yrotation", every other
//     joint "Zrotation Xrotation Yrotation". Rotations are in degrees and compose in the listed
//     order, R = Rz(z)·Rx(x)·Ry(y), the order of the CMU files (see bvh.h).
//   - MOTION: "Frames:" with the count right-aligned in a field of kBvhFramesFieldWidth characters,
//     so that a writer that streams can rewrite it in place as frames are added (posefilesink does
//     after every frame); then "Frame Time:" and one line of 6 + 26·3 = 84 numbers a frame.
//
// A joint's channels are its local rotation of mocap::Pose (relative to its parent and to the
// rest pose, in the parent's frame; the root's in the world frame), decomposed exactly (in double
// precision, see eulerZXYDegrees), and the root position in the chosen unit. Reading a written
// file with readBvh + bvhForwardKinematics gives the joint positions and rotations of
// forwardKinematics (pose.h), to the digits written: lengths with 7 significant decimals of a
// metre (0.1 µm) and angles to 1e-6 degree.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "body/pose.h"
#include "mocap/bvh.h"

namespace mocap {

/// Characters of the frame count after "Frames: ": enough for kMaxBvhFrames.
inline constexpr int kBvhFramesFieldWidth = 10;

/// @brief How a motion is written.
struct BvhWriteOptions {
  /// Seconds between frames ("Frame Time").
  double frame_time = 1.0 / 30.0;
  /// Unit of the OFFSETs and root positions: millimetre, centimetre, metre or inch.
  LengthUnit unit = LengthUnit::kMillimetre;

  /// @brief frame_time within what readBvh accepts (1e-6 to 60 s), unit neither kAuto nor kCmuAsf.
  bool Check() const;
};

/// @brief The start of a BVH file: the hierarchy and the MOTION header.
struct BvhHeader {
  std::string text;
  /// Where, in `text`, the kBvhFramesFieldWidth characters of the frame count start.
  std::size_t frames_field = 0;
};

/// @brief The hierarchy of `skeleton` and a MOTION header saying `frames` frames.
/// Throws std::invalid_argument when the options fail Check() or frames is not in 0..kMaxBvhFrames.
BvhHeader bvhHeader(const RestSkeleton& skeleton, const BvhWriteOptions& options, int frames);

/// @brief The frame count as it stands in the header's field: right-aligned, kBvhFramesFieldWidth
/// characters. Throws std::invalid_argument when frames is not in 0..kMaxBvhFrames.
std::string bvhFramesField(int frames);

/// @brief One line of MOTION data (ending in '\n') for `pose`.
std::string bvhFrameLine(const Pose& pose, const BvhWriteOptions& options);

/// @brief Angles (degrees) (z, x, y) such that Rz(z)·Rx(x)·Ry(y) = the rotation `q`, with
/// x in [−90°, 90°] and z, y in [−180°, 180°]. At x = ±90° (gimbal lock) y is 0 and z carries
/// the whole rotation about the remaining axis. `q` need not be normalised.
/// Composed back, the angles give `q` to double precision (~1e-15 rad), near gimbal lock too.
glm::dvec3 eulerZXYDegrees(const glm::dquat& q);

/// @brief A whole clip as BVH text: header and one line per pose.
std::string formatBvh(const RestSkeleton& skeleton, const std::vector<Pose>& poses,
                      const BvhWriteOptions& options);

/// @brief Writes formatBvh to `path` (replacing the file). Throws std::invalid_argument on bad
/// options or no poses (readers reject a motion without frames), MotionError when the file
/// cannot be written.
void writeBvh(const std::string& path, const RestSkeleton& skeleton, const std::vector<Pose>& poses,
              const BvhWriteOptions& options);

}  // namespace mocap
