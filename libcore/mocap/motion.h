// A motion on our skeleton: a sequence of poses at a fixed frame rate, sampled at any time.
#pragma once

#include <string>
#include <vector>

#include "body/pose.h"

namespace mocap {

/// @brief A clip retargeted onto our skeleton (retarget.h): one Pose per source frame, in the
/// body frame of pose.h (mm, y up, the ground at y = 0).
struct Motion {
  std::string name;         ///< the clip's name: the BVH file's name without ".bvh"
  std::string source;       ///< the BVH file it came from
  std::string joint_map;    ///< the joint map used: a built-in map's name or a map file's path
  double frame_time = 0.0;  ///< seconds between poses
  /// Millimetres of our root path per source unit: the leg-length ratio, or the file's unit.
  double root_scale = 0.0;
  /// The source frame of poses[0]: 1 when a calibration frame was dropped (retarget.h), else 0.
  int first_source_frame = 0;
  std::vector<Pose> poses;

  /// Time of the last pose, (poses − 1) · frame_time: sampling covers [0, duration()].
  double duration() const;
};

/// @brief The pose at time `t` (seconds from the first frame): the root interpolated linearly
/// and every rotation by slerp between the two poses around t.
///
/// Without `loop`, t is clamped to [0, duration()]. With `loop`, t wraps with period
/// duration(), so the last pose is followed at once by the first; a clip that travels jumps
/// back to its start, as the clip itself would. Mocapsrc resamples with this to its output
/// rate and a speed factor (t = running time × speed). The motion must have a pose.
Pose samplePose(const Motion& motion, double t, bool loop = false);

}  // namespace mocap
