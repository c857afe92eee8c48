/* gst-mocap — the pose meta as the move recogniser reads it: one conversion, for the gesture
 * element and for programs that feed the recogniser from buffers (tests/bench/bench-gesture).
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>

#include "gesture/recogniser.h"
#include "gst/mocap/mocapmeta.h"

namespace mocap::gst {

inline mocap::PoseState
poseState (GstMocapTrackingState state)
{
  switch (state) {
    case GST_MOCAP_TRACKING_TRACKING:
      return mocap::PoseState::kTracking;
    case GST_MOCAP_TRACKING_LOST:
      return mocap::PoseState::kLost;
    default:
      return mocap::PoseState::kInitialising;
  }
}

/* `meta` at `time` (seconds, any origin). */
inline mocap::PoseSample
poseSample (const GstMocapPoseMeta & meta, double time)
{
  mocap::PoseSample s;
  s.time = time;
  s.state = poseState (meta.state);
  s.confidence = meta.confidence;
  for (int j = 0; j < GST_MOCAP_N_JOINTS; j++)
    s.joints[j] = glm::vec3 (meta.joints_3d[j][0], meta.joints_3d[j][1], meta.joints_3d[j][2]);
  return s;
}

}  // namespace mocap::gst
