// Which joint of a BVH skeleton drives which of our 27 joints (for retarget.h).
//
// Built-in maps cover the skeletons of the CMU clips in models/motions/cmu; they are chosen by
// the joint names a file has (builtinJointMap). Any other skeleton takes a joint-map file:
//
//     # comment; blank lines are fine
//     pelvis      Hips        # source joint (as named in the BVH), then ours
//     thigh_l     LeftUpLeg
//
// one `source target` pair a line. A target is one of our joints (skeleton_table.h), at most
// once; a source may drive several targets. Joints of ours that no line names keep their rest
// pose. Hips must be mapped: it carries the root's orientation and path.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "body/skeleton.h"
#include "mocap/bvh.h"

namespace mocap {

/// @brief One `source target` pair.
struct JointMapEntry {
  std::string source;  ///< joint name in the BVH
  Joint target;
  int line = 0;  ///< line in the map file (0 for built-in maps)
};

/// @brief A joint map: from a file, or one of the built-in ones.
struct JointMap {
  std::string name;  ///< the file's path, or the built-in map's name
  std::vector<JointMapEntry> entries;
  /// Built-in maps list alternative source names (LFingers / LeftHandIndex1); their entries for
  /// joints a file lacks are skipped. A file's entries must all exist in the BVH.
  bool builtin = false;
};

/// @brief Reads a joint-map file. Throws MotionError (file:line) for a line that is not one
/// `source target` pair, a target that is not one of our joints, a target named twice, or a
/// map without Hips.
JointMap readJointMap(const std::string& path);

/// @brief Parses joint-map text; `name` stands for the file in messages.
JointMap parseJointMap(std::string_view text, const std::string& name);

/// @brief Names of the built-in maps, in the order builtinJointMap tries them.
std::vector<std::string> builtinJointMapNames();

/// @brief The built-in map called `name` (one of builtinJointMapNames()); throws
/// std::invalid_argument for another name.
JointMap builtinJointMap(const std::string& name);

/// @brief The first built-in map whose key joints the BVH has:
///  - "gst-mocap": our own 27-joint skeleton, as bvh_writer.h writes it (posefilesink's BVH
///    export, the move clips of models/motions/moves): every joint by its own name;
///  - "cgspeed-3dsmax": B. Hahne's cgspeed conversion, 3ds Max flavour (131_*.bvh: LeftCollar,
///    LeftShoulder = upper arm, LeftElbow, lowerback, Chest, Chest2; rest pose arms down);
///  - "cgspeed-motionbuilder": the cgspeed MotionBuilder flavour, most CMU files (LHipJoint,
///    LeftUpLeg, LowerBack, Spine, Spine1, LeftShoulder = collar, LFingers or LeftHandIndex1);
///  - "cgspeed-daz": the DAZ/Poser flavour (02_02_daz, 03_03_daz: hip, abdomen, chest, lCollar,
///    lShldr, lThigh, lShin, fingers);
///  - "biovision": the classic 19-joint naming (10_01.bvh: LeftHip, LeftKnee, LeftAnkle, Chest,
///    LeftCollar, LeftShoulder = upper arm, LeftElbow, LeftWrist; rest pose arms down);
///  - "humanik": MotionBuilder HumanIK names (cmuGolf.bvh: Spine..Spine3, LeftInHandMiddle).
/// Throws MotionError naming the file when none fits.
JointMap detectJointMap(const Bvh& bvh);

/// @brief For each of our joints, the index of the BVH joint that drives it, or −1.
/// Throws MotionError with the map file and line when a file's entry names a joint the BVH
/// does not have, and when Hips ends up unmapped.
std::array<int, kNumJoints> resolveJointMap(const JointMap& map, const Bvh& bvh);

}  // namespace mocap
