#include "recogniser.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

namespace mocap {

namespace {

constexpr double kNever = -std::numeric_limits<double>::infinity();
constexpr int kLeft = 0, kRight = 1;

// Hands closing in on the chest by less than this (trunk lengths) a frame have stopped: the
// sway of a person standing moves them by about this much.
constexpr float kChestSettleTolerance = 0.02f;

// A sidestep starts when the feet left the place they stepped from: the last stance within this
// many leg lengths of it (a few centimetres; it only places the start time).
constexpr float kStepStartTolerance = 0.05f;

constexpr std::array<const char*, kNumMoves> kMoveNames = {
    "transfigure", "crouch", "sidestep-left", "sidestep-right", "swing-right-arm", "raise-lower-arms"};

bool known(double t) { return t != kNever; }

// 0 at `threshold`, 1 at `full` and beyond (either direction).
float strength(float value, float threshold, float full) {
  if (threshold == full) return 1.0f;
  return std::clamp((value - threshold) / (full - threshold), 0.0f, 1.0f);
}

float higherArm(const PoseFeatures& f) { return std::max(f.arms[kLeft].height, f.arms[kRight].height); }
float lowerArm(const PoseFeatures& f) { return std::min(f.arms[kLeft].height, f.arms[kRight].height); }

struct Frame {
  double time;
  float confidence;
  PoseFeatures features;
};

}  // namespace

const char* moveName(Move move) { return kMoveNames[static_cast<int>(move)]; }

std::optional<Move> moveFromName(std::string_view name) {
  for (int m = 0; m < kNumMoves; ++m)
    if (name == kMoveNames[m]) return static_cast<Move>(m);
  return std::nullopt;
}

bool GestureOptions::Check() const {
  auto finite = [](std::initializer_list<double> values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  };
  auto positive = [](std::initializer_list<double> values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return v > 0.0; });
  };
  if (!finite({up.x, up.y, up.z}) || glm::length(up) < 1e-6f) return false;
  if (!finite({min_pose_confidence,      max_frame_gap,          max_lead_time,
               settle_max_time,          arms_down_height,       spread_min_lateral,
               spread_max_height,        spread_min_hold,        chest_max_distance,
               spread_to_chest_max,      chest_release_distance, chest_full_distance,
               crouch_max_hip_height,    crouch_min_drop,        crouch_min_hold,
               stand_min_hip_height,     crouch_full_hip_height, step_min_distance,
               stance_max_feet_height,   step_min_foot_distance, step_max_duration,
               step_max_forward_ratio,   step_max_turn_degrees,  step_min_hips_share,
               step_min_hip_height,      step_full_distance,     swing_low_height,
               swing_high_height,        swing_max_rise,         swing_other_max_height,
               swing_full_height,        raised_min_height,      raised_max_hold,
               raise_lower_max_duration, raised_full_height,     raised_min_lateral,
               step_min_duration,        raise_lower_min_duration}))
    return false;
  if (!positive({max_frame_gap, max_lead_time, settle_max_time, spread_min_hold, spread_to_chest_max,
                 crouch_min_hold, step_max_duration, stance_max_feet_height, swing_max_rise, raised_max_hold,
                 raise_lower_max_duration, chest_max_distance, crouch_min_drop, step_min_distance}))
    return false;
  if (step_min_duration < 0.0 || step_min_duration >= step_max_duration || raise_lower_min_duration < 0.0 ||
      raise_lower_min_duration >= raise_lower_max_duration)
    return false;
  const bool heights_in_range =
      arms_down_height > -1.0f && arms_down_height < raised_min_height &&
      raised_min_height <= raised_full_height && raised_full_height <= 1.0f &&
      swing_low_height < swing_high_height && swing_high_height <= swing_full_height &&
      swing_full_height <= 1.0f && swing_other_max_height < swing_high_height && raised_min_lateral < 1.0f &&
      spread_max_height > 0.0f && spread_min_lateral > 0.0f && spread_min_lateral < 1.0f;
  const bool chest_ok = chest_full_distance >= 0.0f && chest_full_distance <= chest_max_distance &&
                        chest_release_distance > chest_max_distance;
  const bool hips_ok = crouch_full_hip_height >= 0.0f && crouch_full_hip_height <= crouch_max_hip_height &&
                       crouch_max_hip_height < stand_min_hip_height && stand_min_hip_height <= 1.2f &&
                       step_min_hip_height > 0.0f;
  const bool step_ok = step_full_distance >= step_min_distance && step_min_foot_distance >= 0.0f &&
                       step_min_foot_distance <= step_min_distance && step_max_forward_ratio >= 0.0f &&
                       step_max_turn_degrees >= 0.0f && step_max_turn_degrees <= 180.0f &&
                       step_min_hips_share >= 0.0f && step_min_hips_share <= 1.0f;
  return min_pose_confidence >= 0.0f && min_pose_confidence <= 1.0f &&
         raise_lower_max_duration >= raised_max_hold && heights_in_range && chest_ok && hips_ok && step_ok;
}

// Each move's progress. "armed" is the hysteresis: false from the moment a move fires until the
// person has left it, so that one performed move fires once.
struct GestureRecogniser::State {
  GestureOptions options;
  glm::vec3 up{0.0f, -1.0f, 0.0f};
  BodyDimensions dims;
  std::optional<PoseFeatures> last;
  double last_time = kNever;
  double history_span = 0.0;
  std::deque<Frame> history;  // tracked poses since the last break, newest last

  double arms_down_last = kNever;  // last pose with both arms down

  struct {
    bool armed = true;
    double spread_since = kNever;  // first pose of the current spread
    double spread_last = kNever;   // last pose of a spread held long enough
    double start = kNever;
    float spread_quality = 0.0f;
    double on_chest = kNever;  // first pose with both hands on the chest
    float closest = 0.0f;      // the farther hand's closest distance since
  } transfigure;

  struct {
    bool armed = true;
    double stand_last = kNever;  // last standing pose
    float stand_level = 0.0f;    // its hips level
    double low_since = kNever;
    float lowest = 0.0f;
  } crouch;

  struct {
    double stances_after = kNever;  // stances before this belong to a step that has fired
  } step;

  struct {
    bool armed = false;
    double low_last = kNever;  // last pose with the right wrist low
    bool rising = false;       // above the high mark, still going up
    double rising_since = kNever;
    float peak = 0.0f;
  } swing;

  struct {
    bool armed = false;
    double raised_since = kNever;
    double start = kNever;
    float peak = 0.0f;
  } raise;

  // A break in the stream: every move in progress is dropped. A move that needs to see its
  // beginning again (arms down, standing, a low right hand) is disarmed until it does.
  void dropMovesInProgress() {
    history.clear();
    arms_down_last = kNever;
    transfigure.spread_since = transfigure.spread_last = transfigure.start = transfigure.on_chest = kNever;
    crouch.stand_last = crouch.low_since = kNever;
    swing.low_last = kNever;
    swing.armed = swing.rising = false;
    raise.raised_since = raise.start = kNever;
    raise.armed = false;
  }

  float meanConfidence(double from, double to) const {
    double sum = 0.0;
    int n = 0;
    for (const Frame& f : history)
      if (f.time >= from && f.time <= to) {
        sum += f.confidence;
        ++n;
      }
    return n > 0 ? static_cast<float>(sum / n) : 1.0f;
  }

  Gesture make(Move move, double start, double end, float how_clearly) const {
    Gesture g;
    g.move = move;
    g.start = start;
    g.end = end;
    g.confidence = meanConfidence(start, end) * (0.6f + 0.4f * how_clearly);
    return g;
  }

  // The start of a move whose first key pose was at `key`: `rest` (the last rest pose before it)
  // if that is recent enough, else the key pose itself.
  double startFrom(double rest, double key) const {
    return known(rest) && rest <= key && key - rest <= options.max_lead_time ? rest : key;
  }

  void transfigureStep(const Frame& now, std::vector<Gesture>& out);
  void crouchStep(const Frame& now, std::vector<Gesture>& out);
  bool inStance(const PoseFeatures& f) const;
  void sidestepStep(const Frame& now, std::vector<Gesture>& out);
  void swingStep(const Frame& now, std::vector<Gesture>& out);
  void raiseStep(const Frame& now, std::vector<Gesture>& out);
};

void GestureRecogniser::State::transfigureStep(const Frame& now, std::vector<Gesture>& out) {
  const GestureOptions& o = options;
  auto& s = transfigure;
  const PoseFeatures& f = now.features;
  bool spread = true;
  float quality = 1.0f;
  for (const ArmFeatures& arm : f.arms) {
    spread = spread && arm.lateral >= o.spread_min_lateral && std::abs(arm.height) <= o.spread_max_height;
    quality = std::min(quality, strength(arm.lateral, o.spread_min_lateral, 1.0f));
  }
  if (spread) {
    if (!known(s.spread_since)) {
      s.spread_since = now.time;
      s.spread_quality = 0.0f;
    }
    s.spread_quality = std::max(s.spread_quality, quality);
    if (now.time - s.spread_since >= o.spread_min_hold) {
      if (!known(s.spread_last) || s.spread_last < s.spread_since)
        s.start = startFrom(arms_down_last, s.spread_since);
      s.spread_last = now.time;
    }
  } else {
    s.spread_since = kNever;
  }

  const float farther = std::max(f.arms[kLeft].chest, f.arms[kRight].chest);
  if (!s.armed) {
    if (farther >= o.chest_release_distance) s.armed = true;
    return;
  }
  if (!known(s.on_chest)) {
    if (farther > o.chest_max_distance || !known(s.spread_last) ||
        now.time - s.spread_last > o.spread_to_chest_max)
      return;
    s.on_chest = now.time;
    s.closest = farther;
  } else if (farther < s.closest) {
    s.closest = farther;
  }
  // Fired once the hands have settled on the chest (stopped closing in, or as close as counts),
  // so that how close they came does not depend on the frame rate.
  const bool settled =
      farther >= s.closest + kChestSettleTolerance || now.time - s.on_chest >= o.settle_max_time;
  if (settled || farther <= o.chest_full_distance) {
    const float closeness = strength(s.closest, o.chest_max_distance, o.chest_full_distance);
    out.push_back(make(Move::kTransfigure, s.start, now.time, 0.5f * (closeness + s.spread_quality)));
    s.armed = false;
    s.spread_last = s.on_chest = kNever;
  }
}

void GestureRecogniser::State::crouchStep(const Frame& now, std::vector<Gesture>& out) {
  const GestureOptions& o = options;
  auto& s = crouch;
  const PoseFeatures& f = now.features;
  if (f.hip_height >= o.stand_min_hip_height) {
    s.stand_last = now.time;
    s.stand_level = f.hips_level;
    s.armed = true;
    s.low_since = kNever;
    return;
  }
  // Down, relative to the floor (the lower ankle) and to where the hips were when standing: a
  // tucked jump brings the feet up, not the hips down.
  const bool low = f.hip_height <= o.crouch_max_hip_height && known(s.stand_last) &&
                   s.stand_level - f.hips_level >= o.crouch_min_drop;
  if (!low) {
    s.low_since = kNever;
    return;
  }
  if (!known(s.low_since)) {
    s.low_since = now.time;
    s.lowest = f.hip_height;
  }
  s.lowest = std::min(s.lowest, f.hip_height);
  if (s.armed && now.time - s.low_since >= o.crouch_min_hold) {
    const double start = startFrom(s.stand_last, s.low_since);
    out.push_back(make(Move::kCrouch, start, now.time,
                       strength(s.lowest, o.crouch_max_hip_height, o.crouch_full_hip_height)));
    s.armed = false;
  }
}

bool GestureRecogniser::State::inStance(const PoseFeatures& f) const {
  return f.feet_height_difference <= options.stance_max_feet_height &&
         f.hip_height >= options.step_min_hip_height;
}

void GestureRecogniser::State::sidestepStep(const Frame& now, std::vector<Gesture>& out) {
  const GestureOptions& o = options;
  auto& s = step;
  const PoseFeatures& f = now.features;
  if (!inStance(f)) return;

  // The stance furthest to one side among the recent ones that came after the last step: a
  // step moves the feet, where leaning or lifting a knee moves only the hips or one foot.
  const float cos_max_turn = std::cos(glm::radians(o.step_max_turn_degrees));
  const Frame* from = nullptr;
  float best = 0.0f;
  for (const Frame& then : history) {
    if (then.time < s.stances_after || then.time >= now.time || now.time - then.time > o.step_max_duration ||
        !inStance(then.features))
      continue;
    const glm::vec2 left = then.features.left_ground;
    const glm::vec2 forward(left.y, -left.x);  // left × up, in the ground basis of features.h
    const glm::vec2 left_foot = f.ankles_ground[kLeft] - then.features.ankles_ground[kLeft];
    const glm::vec2 right_foot = f.ankles_ground[kRight] - then.features.ankles_ground[kRight];
    const glm::vec2 moved = 0.5f * (left_foot + right_foot);
    const float sideways = glm::dot(moved, left);
    const float way = sideways >= 0.0f ? 1.0f : -1.0f;
    // How far the foot that moved less went the same way as the step.
    const float lesser_foot = std::min(way * glm::dot(left_foot, left), way * glm::dot(right_foot, left));
    const float ahead = std::abs(glm::dot(moved, forward));
    const float hips_sideways = glm::dot(f.hips_ground - then.features.hips_ground, left);
    if (std::abs(sideways) < o.step_min_distance || lesser_foot < o.step_min_foot_distance ||
        ahead > o.step_max_forward_ratio * std::abs(sideways) ||
        hips_sideways * sideways < o.step_min_hips_share * sideways * sideways ||
        glm::dot(left, f.left_ground) < cos_max_turn)
      continue;
    if (std::abs(sideways) > std::abs(best)) {
      best = sideways;
      from = &then;
    }
  }
  if (!from) return;
  // The start: the last stance at the place stepped from, when the first foot left it.
  double start = from->time;
  for (const Frame& then : history)
    if (then.time > start && then.time < now.time && inStance(then.features) &&
        glm::length(then.features.ankles_ground[kLeft] - from->features.ankles_ground[kLeft]) <=
            kStepStartTolerance &&
        glm::length(then.features.ankles_ground[kRight] - from->features.ankles_ground[kRight]) <=
            kStepStartTolerance)
      start = then.time;
  // When the feet first stood at the new place: sooner than a step can take, they jumped — the
  // estimate switched between poses — and the place stepped from is forgotten.
  double arrival = now.time;
  for (const Frame& then : history)
    if (then.time > start && then.time < arrival && inStance(then.features) &&
        glm::length(then.features.ankles_ground[kLeft] - f.ankles_ground[kLeft]) <= kStepStartTolerance &&
        glm::length(then.features.ankles_ground[kRight] - f.ankles_ground[kRight]) <= kStepStartTolerance)
      arrival = then.time;
  if (arrival - start < o.step_min_duration) {
    s.stances_after = now.time;
    return;
  }
  out.push_back(make(best > 0.0f ? Move::kSidestepLeft : Move::kSidestepRight, start, now.time,
                     strength(std::abs(best), o.step_min_distance, o.step_full_distance)));
  s.stances_after = now.time;
}

void GestureRecogniser::State::swingStep(const Frame& now, std::vector<Gesture>& out) {
  const GestureOptions& o = options;
  auto& s = swing;
  const float right = now.features.arms[kRight].height;
  const float left = now.features.arms[kLeft].height;
  if (right <= o.swing_low_height) {
    s.low_last = now.time;
    s.armed = true;
    s.rising = false;
    return;
  }
  if (!s.armed) return;
  if (!s.rising) {
    if (right < o.swing_high_height || !known(s.low_last) || now.time - s.low_last > o.swing_max_rise) return;
    // Only the right arm: a left arm that came up too makes it raise-lower-arms or nothing.
    for (const Frame& then : history)
      if (then.time >= s.low_last && then.features.arms[kLeft].height > o.swing_other_max_height) return;
    s.rising = true;
    s.rising_since = now.time;
    s.peak = right;
    if (right < o.swing_full_height) return;
  } else if (left > o.swing_other_max_height) {
    s.rising = false;
    s.armed = false;
    return;
  } else if (right > s.peak && right < o.swing_full_height && now.time - s.rising_since < o.settle_max_time) {
    // Fired at the top of the swing, so that how high it went does not depend on the frame rate.
    s.peak = right;
    return;
  }
  s.peak = std::max(s.peak, right);
  out.push_back(make(Move::kSwingRightArm, s.low_last, now.time,
                     strength(s.peak, o.swing_high_height, o.swing_full_height)));
  s.armed = false;
  s.rising = false;
}

void GestureRecogniser::State::raiseStep(const Frame& now, std::vector<Gesture>& out) {
  const GestureOptions& o = options;
  auto& s = raise;
  const PoseFeatures& f = now.features;
  const bool down = higherArm(f) <= o.arms_down_height;
  if (known(s.raised_since)) {
    if (down) {
      if (now.time - s.raised_since <= o.raised_max_hold && now.time - s.start <= o.raise_lower_max_duration &&
          now.time - s.start >= o.raise_lower_min_duration)
        out.push_back(make(Move::kRaiseLowerArms, s.start, now.time,
                           strength(s.peak, o.raised_min_height, o.raised_full_height)));
      s.raised_since = kNever;
    } else if (now.time - s.raised_since > o.raised_max_hold) {
      // Held up: not this move. The arms must come down before another try.
      s.raised_since = kNever;
      s.armed = false;
    } else {
      s.peak = std::max(s.peak, lowerArm(f));
    }
  } else if (s.armed && lowerArm(f) >= o.raised_min_height &&
             std::min(f.arms[kLeft].lateral, f.arms[kRight].lateral) >= o.raised_min_lateral) {
    s.raised_since = now.time;
    s.start = startFrom(arms_down_last, now.time);
    s.peak = lowerArm(f);
    s.armed = false;
  }
  if (down) s.armed = true;
}

GestureRecogniser::GestureRecogniser(const GestureOptions& options) : state_(std::make_unique<State>()) {
  if (!options.Check()) throw std::invalid_argument("invalid gesture options");
  state_->options = options;
  state_->up = glm::normalize(options.up);
  state_->history_span = std::max({options.max_lead_time, options.step_max_duration, options.swing_max_rise,
                                   options.raise_lower_max_duration}) +
                         options.max_lead_time;
}

GestureRecogniser::~GestureRecogniser() = default;
GestureRecogniser::GestureRecogniser(GestureRecogniser&&) noexcept = default;
GestureRecogniser& GestureRecogniser::operator=(GestureRecogniser&&) noexcept = default;

const GestureOptions& GestureRecogniser::options() const { return state_->options; }
const BodyDimensions& GestureRecogniser::dimensions() const { return state_->dims; }
const std::optional<PoseFeatures>& GestureRecogniser::lastFeatures() const { return state_->last; }

void GestureRecogniser::reset() {
  const GestureOptions options = state_->options;
  *this = GestureRecogniser(options);
}

std::vector<Gesture> GestureRecogniser::update(const PoseSample& pose) {
  std::vector<Gesture> out;
  if (!std::isfinite(pose.time)) return out;
  if (known(state_->last_time) && pose.time < state_->last_time) {
    // A jump back in time (a seek): start afresh with the same body.
    const BodyDimensions dims = state_->dims;
    reset();
    state_->dims = dims;
  }
  State& s = *state_;
  const bool gap = known(s.last_time) && pose.time - s.last_time > s.options.max_frame_gap;
  s.last_time = pose.time;
  s.last.reset();
  const bool usable = pose.state == PoseState::kTracking &&
                      pose.confidence >= s.options.min_pose_confidence &&
                      std::all_of(pose.joints.begin(), pose.joints.end(), [](const glm::vec3& j) {
                        return std::isfinite(j.x) && std::isfinite(j.y) && std::isfinite(j.z);
                      });
  if (!usable || gap) s.dropMovesInProgress();
  if (!usable) return out;

  accumulateBody(s.dims, measureBody(pose.joints));
  if (!s.dims.valid()) return out;
  Frame now{pose.time, pose.confidence, poseFeatures(pose.joints, s.dims, s.up)};
  s.last = now.features;
  s.history.push_back(now);
  while (!s.history.empty() && pose.time - s.history.front().time > s.history_span) s.history.pop_front();

  s.transfigureStep(now, out);
  s.crouchStep(now, out);
  s.sidestepStep(now, out);
  s.swingStep(now, out);
  s.raiseStep(now, out);
  if (higherArm(now.features) <= s.options.arms_down_height) s.arms_down_last = now.time;
  return out;
}

}  // namespace mocap
