// The 27-joint skeleton and the 14 body parts, as C++ constants over skeleton_table.h.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "skeleton_table.h"

namespace mocap {

enum class Joint : int {
#define MOCAP_X(e, name, parent, part) e,
  MOCAP_SKELETON_JOINTS(MOCAP_X)
#undef MOCAP_X
};

enum class BodyPart : int {
#define MOCAP_X(e, name) e,
  MOCAP_BODY_PARTS(MOCAP_X)
#undef MOCAP_X
};

inline constexpr int kNumJoints = MOCAP_N_JOINTS;
inline constexpr int kNumBodyParts = MOCAP_N_BODY_PARTS;

inline constexpr std::array<std::string_view, kNumJoints> kJointNames = {
#define MOCAP_X(e, name, parent, part) name,
    MOCAP_SKELETON_JOINTS(MOCAP_X)
#undef MOCAP_X
};

/// Parent of each joint (-1 for the root); parents always come first.
inline constexpr std::array<int, kNumJoints> kJointParents = {
#define MOCAP_X(e, name, parent, part) parent,
    MOCAP_SKELETON_JOINTS(MOCAP_X)
#undef MOCAP_X
};

/// The body part each joint's bone belongs to.
inline constexpr std::array<BodyPart, kNumJoints> kJointParts = {
#define MOCAP_X(e, name, parent, part) BodyPart::part,
    MOCAP_SKELETON_JOINTS(MOCAP_X)
#undef MOCAP_X
};

inline constexpr std::array<std::string_view, kNumBodyParts> kBodyPartNames = {
#define MOCAP_X(e, name) name,
    MOCAP_BODY_PARTS(MOCAP_X)
#undef MOCAP_X
};

inline constexpr int index(Joint j) { return static_cast<int>(j); }
inline constexpr int index(BodyPart p) { return static_cast<int>(p); }

/// The joint called `name` (exact, case-sensitive), if there is one.
std::optional<Joint> jointFromName(std::string_view name);

}  // namespace mocap
