#include "skeleton.h"

namespace mocap {

std::optional<Joint> jointFromName(std::string_view name) {
  for (int i = 0; i < kNumJoints; ++i)
    if (kJointNames[i] == name) return static_cast<Joint>(i);
  return std::nullopt;
}

}  // namespace mocap
