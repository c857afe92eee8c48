// Recognising the moves of the paper's game in a stream of poses: "(1) raising both arms to the
// sides and bending them on the chest (transfiguration to ninja), (2) crouching (avoid hit 1),
// (3) stepping sideways (avoid hit 2), (4) swinging the right arm upright (hit 1), and (5)
// raising both arms and lowering them quickly (hit 2)" (reference/paper.txt, end of §3;
// DESIGN.md §1.8). The paper does not say how it recognised them; this is our own design.
//
// The moves, as the person performs them (their own left and right: a person facing the camera
// has their left on the *right* of the image):
//
//   transfigure       both arms raised out to the sides (about level), then both hands brought
//                     onto the chest
//   crouch            the hips go down, knees bent, and stay down a moment
//   sidestep-left     a step sideways towards the person's own left (image right): both feet
//                     down at one place, then both down again further to the left
//   sidestep-right    ... towards the person's own right (image left)
//   swing-right-arm   the right hand swung quickly from low to high, the left arm staying down
//   raise-lower-arms  both hands raised above the shoulders and lowered again quickly
//
// Each move is a small state machine over the size-free features of features.h, with thresholds
// and windows in GestureOptions (lengths in the person's own units, times in seconds, so neither
// the body's size nor the frame rate changes what is recognised). Hysteresis: a move fires once
// when it is complete, then not again until the person has left it (stood up, lowered the arm,
// taken a new stance...), so one performed move gives one Gesture.
//
// Frames that are not tracked (lost, initialising, or below GestureOptions::min_pose_confidence)
// and gaps in time longer than GestureOptions::max_frame_gap give no gesture and drop every move
// in progress (its start might have been anywhere in the gap); whether a move has fired and not
// yet been left is kept, so a move that was under way when the track was lost does not fire again
// when it comes back.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "body/skeleton.h"
#include "gesture/features.h"

namespace mocap {

/// @brief The moves.
enum class Move { kTransfigure, kCrouch, kSidestepLeft, kSidestepRight, kSwingRightArm, kRaiseLowerArms };

inline constexpr int kNumMoves = 6;

/// @brief The move's name: "transfigure", "crouch", "sidestep-left", "sidestep-right",
/// "swing-right-arm", "raise-lower-arms".
const char* moveName(Move move);

/// @brief The move called `name` (one of moveName's), if there is one.
std::optional<Move> moveFromName(std::string_view name);

/// @brief How far a pose can be trusted (the pose meta's tracking state).
enum class PoseState { kInitialising, kTracking, kLost };

/// @brief One pose of the stream.
struct PoseSample {
  double time = 0.0;                       ///< seconds (any origin; increasing)
  PoseState state = PoseState::kTracking;  ///< only kTracking poses are read
  float confidence = 1.0f;                 ///< 0..1
  /// Joint positions, mm, in the camera frame of the pose meta (x right, y down, z forward).
  std::array<glm::vec3, kNumJoints> joints{};
};

/// @brief A recognised move.
struct Gesture {
  Move move = Move::kCrouch;
  /// 0..1: the mean pose confidence over the move times how clearly it passed its thresholds
  /// (0.6 when it only just did, 1 when it went as far as GestureOptions' "full" values).
  float confidence = 0.0f;
  double start = 0.0;  ///< when the move began (seconds, the stream's times)
  double end = 0.0;    ///< when it was recognised: the time of the pose that completed it
};

/// @brief Thresholds and windows. Arm heights are of the wrist above the shoulder joint in arm
/// lengths (−1 hanging, 0 level, +1 straight up); lateral reach likewise; hand-to-chest distances
/// in trunk lengths; hip heights and distances in leg lengths (see features.h); times in seconds.
struct GestureOptions {
  /// Up in the camera frame (need not be unit length). The default suits a roughly level camera.
  glm::vec3 up{0.0f, -1.0f, 0.0f};
  /// Tracked poses less confident than this are treated as lost.
  float min_pose_confidence = 0.0f;
  /// A longer gap between two poses drops the moves in progress, as a lost frame does.
  double max_frame_gap = 0.5;
  /// A move's start (the arms leaving their rest, the hips leaving standing) is looked for at most
  /// this long before its first key pose.
  double max_lead_time = 2.0;
  /// A move is reported when its key pose has settled (the hands stopped closing in on the chest,
  /// the swinging hand stopped rising) or this long after the pose was reached, whichever comes
  /// first: late enough that its confidence does not depend on the frame rate, soon enough for
  /// a game.
  double settle_max_time = 0.3;

  /// Both wrists at least this far below the shoulders: the arms are down. Where
  /// raise-lower-arms and transfigure start and raise-lower-arms ends.
  float arms_down_height = -0.3f;

  // transfigure
  float spread_min_lateral = 0.7f;      ///< each wrist at least this far out to its side,
  float spread_max_height = 0.4f;       ///< and within this of shoulder height (about ±24°),
  double spread_min_hold = 0.15;        ///< for at least this long: the arms are spread;
  float chest_max_distance = 0.45f;     ///< then both wrists this close to the chest point,
  double spread_to_chest_max = 1.5;     ///< at most this long after the arms were last spread.
  float chest_release_distance = 0.6f;  ///< After firing, a wrist this far off the chest re-arms.
  float chest_full_distance = 0.25f;    ///< full confidence: both wrists this close

  // crouch
  float crouch_max_hip_height = 0.6f;  ///< hips this low above the lower ankle,
  float crouch_min_drop = 0.2f;         ///< and this much lower than when last standing,
  double crouch_min_hold = 0.35;        ///< for this long (a jump's run-up squat is shorter).
  float stand_min_hip_height = 0.85f;   ///< Standing: re-arms, and where a crouch starts.
  float crouch_full_hip_height = 0.4f;  ///< full confidence

  // sidestep: from one stance (both feet down) to another, measured at the feet
  float stance_max_feet_height = 0.05f;  ///< Both feet down: the ankles' heights within this.
  float step_min_distance = 0.3f;        ///< The feet's midpoint moves sideways at least this far,
  float step_min_foot_distance = 0.15f;  ///< each foot at least this far the same way (not a lunge),
  double step_max_duration = 1.0;        ///< from the last stance at the old place within this long,
  /// and no quicker than this to the first stance at the new place: feet that get there sooner
  /// jumped (an estimate switching between poses), they did not step.
  double step_min_duration = 0.25;
  float step_max_forward_ratio = 0.6f;   ///< forward or back at most this much per sideways,
  float step_max_turn_degrees = 30.0f;   ///< turning at most this much (a curve is not a step),
  float step_min_hips_share = 0.5f;      ///< the hips moving along by at least this share of it,
  float step_min_hip_height = 0.75f;     ///< standing up at both stances.
  float step_full_distance = 0.5f;       ///< full confidence

  // swing-right-arm
  float swing_low_height = -0.3f;        ///< the right wrist from below this
  float swing_high_height = 0.7f;        ///< to above this
  double swing_max_rise = 0.7;           ///< within this long (quickly: a swing, not a raise),
  float swing_other_max_height = -0.2f;  ///< the left wrist below this all the while.
  float swing_full_height = 0.9f;        ///< full confidence

  // raise-lower-arms
  float raised_min_height = 0.3f;         ///< both wrists above this: the arms are raised,
  float raised_min_lateral = -0.15f;      ///< each on its own side (a golf swing's cross over);
  double raised_max_hold = 1.0;           ///< then down (arms_down_height) within this long,
  double raise_lower_max_duration = 2.0;  ///< the whole move, down to down, at most this long,
  double raise_lower_min_duration = 0.3;  ///< and at least this long (quicker is an estimate's flicker).
  float raised_full_height = 0.7f;        ///< full confidence

  /// @brief Every threshold finite and in its range, lows below highs, every window positive.
  bool Check() const;
};

/// @brief The recogniser: feed it the poses of one person in time order.
class GestureRecogniser {
 public:
  /// @brief Throws std::invalid_argument when `options` fail Check().
  explicit GestureRecogniser(const GestureOptions& options = {});
  ~GestureRecogniser();
  GestureRecogniser(GestureRecogniser&&) noexcept;
  GestureRecogniser& operator=(GestureRecogniser&&) noexcept;

  /// @brief Reads one pose; returns the moves it completed (usually none, at most one per move).
  /// A pose earlier than the previous one (a seek) starts afresh, as after reset(), but keeps
  /// the body's dimensions.
  std::vector<Gesture> update(const PoseSample& pose);

  /// @brief Forgets everything: moves in progress, fired moves, the body's dimensions.
  void reset();

  const GestureOptions& options() const;
  /// @brief The body's dimensions measured so far (frames = 0 before the first tracked pose).
  const BodyDimensions& dimensions() const;
  /// @brief The features of the last tracked pose, if the last pose was tracked.
  const std::optional<PoseFeatures>& lastFeatures() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace mocap
