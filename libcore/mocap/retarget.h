// Retargeting a BVH clip from any skeleton onto our 27 joints (DESIGN.md §4 "Retargeting").
//
// Skeletons from other studios differ from ours in rest pose (CMU's T-pose, arms-down 3ds Max
// and Biovision files, our MakeHuman A-pose), in axes, in bone lengths and in units. Copying
// local joint angles would carry all of that over, so we retarget what the motion looks like:
//
//  1. Source axes. The file's up axis and facing are found from its rest skeleton (up: hips to
//     head; left: right to left hip and shoulder), each snapped to the nearest file axis, and
//     identified with our body frame (y up, facing +z, left +x). Everything below is expressed
//     in it. y-up and z-up files, facing any axis, come out the same.
//  2. Rest alignment. For each mapped joint j with a mapped joint d further down our first-child
//     chain, A_j is the smallest rotation taking our rest bone j→d onto the source's rest bone
//     s(j)→s(d). Joints whose bone has no length on either side (CMU's LeftFingerBase sits on
//     LeftHand) take the next pair down the chain; leaves take their parent's A. A_Hips = I.
//     Where step 3 finds a bone direction A_j changes nothing for a rigid source bone (the
//     swing alone turns Q·u onto Q·v, giving Q·A_j too); it decides the joints without one:
//     leaves, and joints whose source bone has no length, like CMU's LeftHand, whose wrist
//     would otherwise bend by the difference between T-pose and A-pose.
//  3. Per frame, FK on the source gives each joint's world rotation Q (relative to the source's
//     rest) and position P. Our joint's world rotation starts as Q_s(j)·A_j, which carries the
//     source's twist about the bone and equals the source's bone direction whenever s(j)→s(d) is
//     one rigid source bone; then the smallest rotation that turns our bone onto the source's
//     world direction P_s(d) − P_s(j) is applied in front, so directions match exactly even
//     across source joints we skip. Our joints between two mapped ones keep their rest pose
//     relative to their parent (identity), as do all unmapped joints.
//  4. Root. Orientation: the source hips' rotation. Path: the midpoint of the two hip joints
//     (LeftUpLeg/RightUpLeg) — comparable across skeletons, where the "hips" joint sits
//     anywhere between pelvis and waist — scaled by our leg length over the source's
//     (hip→knee→ankle, both sides), our Hips placed relative to that midpoint as in our rest
//     skeleton. The source's floor is taken to be its height 0, as in the CMU files, so feet that
//     touch the floor there touch ours.
//  5. Placement (RetargetOptions): by default the body faces +z in the first frame (a turn
//     about the vertical applied to the whole clip) and the hip midpoint starts above the origin;
//     heights are never shifted.
//  6. Reference frames. Converters put a calibration pose before the motion: cgspeed's
//     MotionBuilder files start with a T-pose frame, the DAZ-style ones with a T-pose near their
//     rest pose. Such a first frame has the root's rotation channels exactly zero while the next
//     one has not; it is dropped by default (Motion::first_source_frame says so), and the first
//     frame of point 5 is the first one kept.
#pragma once

#include <string>

#include "body/pose.h"
#include "mocap/bvh.h"
#include "mocap/joint_map.h"
#include "mocap/motion.h"

namespace mocap {

/// @brief How a retargeted clip is placed in the world.
struct RetargetOptions {
  /// Turn the clip about the vertical so that the hips face +z in the first frame; otherwise
  /// the heading is the source's (its facing axis at rest becomes +z).
  bool face_forward = true;
  /// Shift the clip horizontally so that the hips start above the origin.
  bool start_at_origin = true;
  /// Scale the root path by our leg length over the source's, so steps fit our legs; otherwise
  /// use the file's unit (real distances). Without mapped legs the unit is used either way.
  bool scale_by_leg_length = true;
  /// Drop a converter's calibration pose in front of the motion (point 6 above).
  bool skip_reference_frame = true;
};

/// @brief Retargets every frame of `bvh` onto `skeleton` through `map` (see the header comment).
/// Throws MotionError when the map names joints the BVH lacks (resolveJointMap).
Motion retarget(const Bvh& bvh, const JointMap& map, const RestSkeleton& skeleton, const RetargetOptions& options = {});

/// @brief Options of loadMotion.
struct MotionLoadOptions {
  LengthUnit unit = LengthUnit::kAuto;  ///< the BVH's unit (used when the root is not leg-scaled)
  std::string joint_map;                ///< a joint-map file; empty: the built-in map by joint names
  RetargetOptions retarget;
};

/// @brief Reads a BVH file and retargets it: readBvh, then readJointMap or detectJointMap,
/// then retarget. Throws MotionError with file and line on bad input.
Motion loadMotion(const std::string& bvh_path, const RestSkeleton& skeleton, const MotionLoadOptions& options = {});

}  // namespace mocap
