// Synthetic clips of the game's moves (recogniser.h), keyframed on our skeleton: what
// models/motions/moves/ holds (written by make_move_clips), what the README's demo plays, and
// what the recogniser's tests are made of.
//
// A clip is a list of key poses at given times, described the way an animator would pose a
// figure rather than joint by joint: where the hips are, how the pelvis, spine and head turn,
// where each wrist is relative to its shoulder and which way its elbow points, and where each
// foot is. animate() interpolates them smoothly (a monotone cubic through every key, so a pose
// held by two equal keys is held without overshoot), adds a slight idle sway so that the
// figure never stands stock-still, and solves each frame's arms and legs with two-bone inverse
// kinematics on the rest skeleton: feet stay planted where the keys put them, elbows and knees
// bend the way they point.
//
// Frames are those of body/pose.h: mm, y up, the body facing +z with its left towards +x. The
// arms are keyed in their own side's terms (see ArmKey), so one key serves both arms.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "body/pose.h"
#include "gesture/recogniser.h"

namespace mocap {

/// @brief One arm's key, in the chest's frame mirrored to the arm's side: x out to the arm's own
/// side (the person's left for the left arm, their right for the right arm), y up, z forward.
struct ArmKey {
  glm::vec3 direction{0.18f, -0.97f, 0.12f};  ///< from the shoulder joint to the wrist
  float reach = 0.96f;                        ///< shoulder-to-wrist distance over the arm's length
  glm::vec3 elbow{0.15f, 0.0f, -1.0f};        ///< which way the elbow points (need not be unit)
};

/// @brief A key pose.
struct KeyPose {
  glm::vec3 hips{0.0f, -15.0f, 0.0f};  ///< the Hips joint's offset from its rest position, mm
  float pelvis_pitch = 0.0f;           ///< degrees forward (the pelvis tips the trunk over the thighs)
  float pelvis_yaw = 0.0f;             ///< degrees, turning to the person's left
  float pelvis_roll = 0.0f;            ///< degrees, leaning to the person's left
  float spine_pitch = 0.0f;            ///< bending forward above the pelvis, degrees, spread over the spine
  float spine_yaw = 0.0f;              ///< twisting to the left above the pelvis
  float spine_roll = 0.0f;             ///< leaning to the left above the pelvis
  float head_pitch = 0.0f;             ///< nodding down (negative: looking up)
  ArmKey arms[2];                      ///< [0] left, [1] right
  /// Each ankle's offset from where it stands in a relaxed stance (a little narrower than the
  /// rest skeleton's), mm, world frame; y lifts the foot.
  glm::vec3 feet[2] = {glm::vec3(0.0f), glm::vec3(0.0f)};
};

/// @brief A key pose at a time (seconds from the clip's start).
struct KeyFrame {
  double time = 0.0;
  KeyPose pose;
};

/// @brief The same pose mirrored left for right (a sidestep to the right from one to the left).
KeyPose mirrored(const KeyPose& pose);

/// @brief The poses of `keys` (times increasing) sampled at `fps` from the first key's time to
/// the last's, on `skeleton`, with the idle sway of the header. Throws std::invalid_argument
/// for fewer than two keys, times not increasing or fps not positive.
std::vector<Pose> animate(const RestSkeleton& skeleton, const std::vector<KeyFrame>& keys, double fps);

/// @brief The key frames of the clip of one move: about half a second of standing, the move
/// (with natural timing), and standing again; 2.4–3.3 s in all.
std::vector<KeyFrame> moveKeys(Move move);

/// @brief The moves one after the other, with pauses: transfigure, crouch, sidestep-left,
/// sidestep-right (back to where it began), swing-right-arm, raise-lower-arms.
std::vector<Move> allMovesSequence();

/// @brief Where each move's clip lies in allMovesKeys(pause): seconds from its start.
struct ScheduledMove {
  Move move;
  double start = 0.0;
  double end = 0.0;
};

/// @brief The clips of allMovesSequence() one after the other, `pause` seconds apart.
std::vector<ScheduledMove> allMovesSchedule(double pause = 1.0);

/// @brief The key frames of allMovesSequence() performed in order as allMovesSchedule() places
/// them, the sidesteps' displacements carried on, and `pause` seconds of standing at the end.
std::vector<KeyFrame> allMovesKeys(double pause = 1.0);

/// @brief Frames a second of the clips written to models/motions/moves.
inline constexpr double kMoveClipFps = 60.0;

/// @brief A clip of our skeleton as BVH text (bvh_writer.h, millimetres), which loadMotion and
/// mocapsrc read through the built-in joint map of our own skeleton ("gst-mocap").
std::string moveClipBvh(const RestSkeleton& skeleton, const std::vector<Pose>& poses, double fps);

}  // namespace mocap
