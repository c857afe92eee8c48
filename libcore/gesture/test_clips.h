// Shared by the gesture tests and gesture_eval (not part of libcore): the clips the recogniser is
// tested and measured on, with the moves each contains, and how a clip becomes the pose stream
// mocapsrc would attach as its ground truth.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "body/pose.h"
#include "gesture/evaluation.h"
#include "gesture/move_clips.h"
#include "gesture/recogniser.h"
#include "mocap/motion.h"
#include "render/camera.h"
#include "util/data_path.h"

namespace mocap::test {

/// A clip and the moves it contains.
struct AnnotatedClip {
  std::string name;  ///< the file's name without .bvh
  std::string path;
  std::vector<ExpectedMove> moves;
};

/// models/motions/moves: each move's clip (the move, once, anywhere in it) and all-moves.bvh.
inline std::vector<AnnotatedClip> moveClips() {
  std::vector<AnnotatedClip> clips;
  for (int m = 0; m < kNumMoves; ++m) {
    const Move move = static_cast<Move>(m);
    const std::string name = moveName(move);
    clips.push_back({name, dataPath("motions/moves/" + name + ".bvh"), {{move, 0.0, 1e9}}});
  }
  AnnotatedClip all{"all-moves", dataPath("motions/moves/all-moves.bvh"), {}};
  for (const ScheduledMove& s : allMovesSchedule()) all.moves.push_back({s.move, s.start, s.end});
  clips.push_back(all);
  return clips;
}

/// Every CMU clip in models/motions/cmu. Two of them contain moves of the game, seen in their
/// frames (docs/elements/gesture.md):
///  - 13_29 (jumping jacks, twists, bends, squats): the first three jumping jacks are
///    raise-lower-arms (a fourth ends with the arms out level, going into the twists, and is not
///    lowered); at 13 and 14 s the arms are raised in a V and lowered, twice (a third time they
///    stay up, into a side bend); at 32 and 35 s two squats, crouches.
///  - 131_01 (Michael Jackson style start, walk, stop): at 2.7–3.7 s a lunge down into a deep
///    crouch.
/// None contains the others; the jumps' run-up squats are not crouches (too short), the golf
/// swing's hands go up together across the body (not raise-lower-arms), the dances' and the
/// kick's steps move one foot at a time (no sidestep).
inline std::vector<AnnotatedClip> cmuClips() {
  std::vector<AnnotatedClip> clips;
  for (const char* name : {"01_01", "01_03", "02_02_daz", "03_03_daz", "10_01", "12_03", "131_01", "131_02",
                           "131_03", "13_29", "13_32", "13_39", "13_40", "13_41", "13_42", "cmuGolf"})
    clips.push_back({name, dataPath(std::string("motions/cmu/") + name + ".bvh"), {}});
  for (AnnotatedClip& c : clips) {
    if (c.name == "13_29")
      c.moves = {{Move::kRaiseLowerArms, 0.0, 1.15},   {Move::kRaiseLowerArms, 1.15, 2.3},
                 {Move::kRaiseLowerArms, 2.3, 3.4},    {Move::kRaiseLowerArms, 12.9, 13.95},
                 {Move::kRaiseLowerArms, 13.95, 15.0}, {Move::kCrouch, 31.5, 34.0},
                 {Move::kCrouch, 34.5, 37.0}};
    if (c.name == "131_01") c.moves = {{Move::kCrouch, 2.5, 3.8}};
  }
  return clips;
}

/// The poses of `motion` on `skeleton` at `fps` from its start to its end, as mocapsrc's ground
/// truth has them: forward kinematics, then the camera frame of `camera`.
inline std::vector<PoseSample> poseStream(const Motion& motion, const RestSkeleton& skeleton, double fps,
                                          const Camera& camera = Camera::standard()) {
  std::vector<PoseSample> stream;
  for (int i = 0; i / fps <= motion.duration() + 1e-9; ++i) {
    PoseSample s;
    s.time = i / fps;
    const JointTransforms world = forwardKinematics(skeleton, samplePose(motion, s.time));
    for (int j = 0; j < kNumJoints; ++j) s.joints[j] = camera.toCamera(world.positions[j]);
    stream.push_back(s);
  }
  return stream;
}

/// Everything a fresh recogniser finds in `stream`.
inline std::vector<Gesture> recognise(const std::vector<PoseSample>& stream,
                                      const GestureOptions& options = {}) {
  GestureRecogniser recogniser(options);
  std::vector<Gesture> found;
  for (const PoseSample& s : stream)
    for (const Gesture& g : recogniser.update(s)) found.push_back(g);
  return found;
}

/// "crouch 0.57–1.20 (0.91), ..." for messages.
inline std::string describe(const std::vector<Gesture>& gestures) {
  std::string text;
  char buffer[128];
  for (const Gesture& g : gestures) {
    std::snprintf(buffer, sizeof buffer, "%s%s %.2f-%.2f (%.2f)", text.empty() ? "" : ", ", moveName(g.move),
                  g.start, g.end, g.confidence);
    text += buffer;
  }
  return text.empty() ? "nothing" : text;
}

}  // namespace mocap::test
