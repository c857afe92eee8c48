#include "gesture/recogniser.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "body/body_model.h"
#include "gesture/evaluation.h"
#include "gesture/move_clips.h"
#include "gesture/test_clips.h"
#include "mocap/retarget.h"

#include "check_main.h"  // last: Check's macros clash with the standard headers

using namespace mocap;

namespace {

const BodyModel& body(const std::string& name = kDefaultBodyName) {
  static const BodyModelLoader loader;
  static std::map<std::string, BodyModel> bodies;
  auto it = bodies.find(name);
  if (it == bodies.end()) it = bodies.emplace(name, loader.load(name)).first;
  return it->second;
}

// A clip's pose stream on a body at a rate (loaded once each).
const std::vector<PoseSample>& stream(const std::string& path, double fps,
                                      const std::string& body_name = kDefaultBodyName) {
  static std::map<std::string, Motion> motions;
  static std::map<std::string, std::vector<PoseSample>> streams;
  const std::string motion_key = path + "@" + body_name;
  auto m = motions.find(motion_key);
  if (m == motions.end()) m = motions.emplace(motion_key, loadMotion(path, body(body_name).skeleton)).first;
  const std::string key = motion_key + "@" + std::to_string(fps);
  auto s = streams.find(key);
  if (s == streams.end())
    s = streams.emplace(key, test::poseStream(m->second, body(body_name).skeleton, fps)).first;
  return s->second;
}

// The pose stream of key frames animated on A5 (no BVH in between).
std::vector<PoseSample> keyedStream(const std::vector<KeyFrame>& keys, double fps = 30.0) {
  Motion motion;
  motion.frame_time = 1.0 / kMoveClipFps;
  motion.poses = animate(body().skeleton, keys, kMoveClipFps);
  return test::poseStream(motion, body().skeleton, fps);
}

// The keys with every time multiplied by `factor`: the same move, slower.
std::vector<KeyFrame> slowed(std::vector<KeyFrame> keys, double factor) {
  for (KeyFrame& k : keys) k.time *= factor;
  return keys;
}

// Joins clips of keys one after the other, `gap` seconds apart.
std::vector<KeyFrame> joined(const std::vector<std::vector<KeyFrame>>& clips, double gap = 0.5) {
  std::vector<KeyFrame> all;
  for (const auto& clip : clips) {
    const double offset = all.empty() ? 0.0 : all.back().time + gap;
    for (KeyFrame k : clip) {
      k.time += offset - clip.front().time;
      all.push_back(k);
    }
  }
  return all;
}

std::vector<Move> movesOf(const std::vector<Gesture>& gestures) {
  std::vector<Move> moves;
  for (const Gesture& g : gestures) moves.push_back(g.move);
  return moves;
}

int countOf(const std::vector<Gesture>& gestures, Move move) {
  int n = 0;
  for (const Gesture& g : gestures) n += g.move == move;
  return n;
}

// Every clip gives exactly the moves it contains.
void expectExactly(const test::AnnotatedClip& clip, const std::vector<Gesture>& found, const char* where) {
  const GestureScore score = scoreGestures(clip.moves, found);
  for (int m = 0; m < kNumMoves; ++m) {
    const Move move = static_cast<Move>(m);
    ck_assert_msg(score.falsePositives(move) == 0 && score.misses(move) == 0,
                  "%s, %s: %s %d false, %d missed; found %s", where, clip.name.c_str(), moveName(move),
                  score.falsePositives(move), score.misses(move), test::describe(found).c_str());
  }
}

}  // namespace

START_TEST(test_move_names) {
  for (int m = 0; m < kNumMoves; ++m) {
    const Move move = static_cast<Move>(m);
    ck_assert(moveFromName(moveName(move)) == move);
  }
  ck_assert_str_eq(moveName(Move::kSidestepLeft), "sidestep-left");
  ck_assert_str_eq(moveName(Move::kRaiseLowerArms), "raise-lower-arms");
  ck_assert(!moveFromName("duck").has_value());
}
END_TEST

START_TEST(test_options_check) {
  ck_assert(GestureOptions().Check());
  auto bad = [](auto change) {
    GestureOptions o;
    change(o);
    return !o.Check();
  };
  ck_assert(bad([](GestureOptions& o) { o.up = glm::vec3(0.0f); }));
  ck_assert(bad([](GestureOptions& o) { o.max_frame_gap = 0.0; }));
  ck_assert(bad([](GestureOptions& o) { o.spread_min_hold = std::nan(""); }));
  ck_assert(bad([](GestureOptions& o) { o.raised_min_height = -0.5f; }));  // below arms_down_height
  ck_assert(bad([](GestureOptions& o) { o.swing_high_height = -0.4f; }));  // below swing_low_height
  ck_assert(bad([](GestureOptions& o) { o.chest_release_distance = 0.3f; }));
  ck_assert(bad([](GestureOptions& o) { o.crouch_max_hip_height = 0.9f; }));  // above standing
  ck_assert(bad([](GestureOptions& o) { o.step_min_foot_distance = 0.5f; }));
  ck_assert(bad([](GestureOptions& o) { o.min_pose_confidence = 1.5f; }));
  ck_assert(bad([](GestureOptions& o) { o.raised_max_hold = 3.0; }));  // longer than the whole move
  GestureOptions invalid;
  invalid.step_max_duration = -1.0;
  bool threw = false;
  try {
    GestureRecogniser r(invalid);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  ck_assert(threw);
}
END_TEST

// Each move's clip: that move, once, with a start before its end, inside the clip.
START_TEST(test_each_move_clip_gives_its_move_once) {
  for (const test::AnnotatedClip& clip : test::moveClips()) {
    if (clip.name == "all-moves") continue;
    const std::vector<PoseSample>& poses = stream(clip.path, 30.0);
    const std::vector<Gesture> found = test::recognise(poses);
    ck_assert_msg(found.size() == 1 && found[0].move == clip.moves[0].move, "%s: %s", clip.name.c_str(),
                  test::describe(found).c_str());
    const Gesture& g = found[0];
    ck_assert_msg(g.start >= 0.0 && g.start < g.end && g.end <= poses.back().time, "%s: %.2f-%.2f",
                  clip.name.c_str(), g.start, g.end);
    ck_assert_msg(g.end - g.start < 1.5, "%s takes %.2f s", clip.name.c_str(), g.end - g.start);
    ck_assert_msg(g.confidence >= 0.6f && g.confidence <= 1.0f, "%s: confidence %.2f", clip.name.c_str(),
                  g.confidence);
  }
}
END_TEST

START_TEST(test_all_moves_in_order) {
  const test::AnnotatedClip clip = test::moveClips().back();
  ck_assert_str_eq(clip.name.c_str(), "all-moves");
  const std::vector<Gesture> found = test::recognise(stream(clip.path, 30.0));
  ck_assert_msg(movesOf(found) == allMovesSequence(), "found %s", test::describe(found).c_str());
  const std::vector<ScheduledMove> schedule = allMovesSchedule();
  for (size_t i = 0; i < found.size(); ++i) {
    ck_assert_msg(found[i].start >= schedule[i].start && found[i].end <= schedule[i].end,
                  "%s at %.2f-%.2f, not in %.2f-%.2f", moveName(found[i].move), found[i].start, found[i].end,
                  schedule[i].start, schedule[i].end);
    if (i > 0) ck_assert(found[i].start > found[i - 1].end);
  }
}
END_TEST

// No false positives in the CMU clips: walks, jumps, a golf swing, turning, a kick, climbing,
// dances; 13_29 and 131_01 give the moves they really contain (test_clips.h), and only those.
START_TEST(test_cmu_clips_give_only_what_they_contain) {
  for (const test::AnnotatedClip& clip : test::cmuClips())
    expectExactly(clip, test::recognise(stream(clip.path, 30.0)), "30 fps");
}
END_TEST

// 15, 30 and 60 fps: the same moves at the same times (within a frame at 15 fps).
START_TEST(test_frame_rate_independent) {
  std::vector<test::AnnotatedClip> clips = test::moveClips();
  for (const test::AnnotatedClip& c : test::cmuClips())
    if (!c.moves.empty()) clips.push_back(c);
  for (const test::AnnotatedClip& clip : clips) {
    const std::vector<Gesture> reference = test::recognise(stream(clip.path, 30.0));
    for (double fps : {15.0, 60.0}) {
      const std::vector<Gesture> found = test::recognise(stream(clip.path, fps));
      ck_assert_msg(movesOf(found) == movesOf(reference), "%s at %.0f fps: %s; at 30: %s", clip.name.c_str(),
                    fps, test::describe(found).c_str(), test::describe(reference).c_str());
      for (size_t i = 0; i < found.size(); ++i) {
        const double tolerance = 1.0 / 15.0 + 0.01;
        ck_assert_msg(std::abs(found[i].start - reference[i].start) <= tolerance &&
                          std::abs(found[i].end - reference[i].end) <= tolerance,
                      "%s at %.0f fps: %s; at 30: %s", clip.name.c_str(), fps, test::describe(found).c_str(),
                      test::describe(reference).c_str());
        ck_assert_msg(std::abs(found[i].confidence - reference[i].confidence) < 0.1f,
                      "%s at %.0f fps: %s; at 30: %s", clip.name.c_str(), fps, test::describe(found).c_str(),
                      test::describe(reference).c_str());
      }
    }
  }
}
END_TEST

// A 110 cm boy and a 180 cm man: the same recognitions as the default body, on every clip.
START_TEST(test_body_size_independent) {
  std::vector<test::AnnotatedClip> clips = test::moveClips();
  for (const test::AnnotatedClip& c : test::cmuClips()) clips.push_back(c);
  for (const char* name : {"boy110", "A7"}) {
    ck_assert(std::abs(body(name).measured_height_mm - body().measured_height_mm) > 90.0f);
    for (const test::AnnotatedClip& clip : clips)
      expectExactly(clip, test::recognise(stream(clip.path, 30.0, name)), name);
  }
}
END_TEST

// One recognition per performed move: holding a crouch is one crouch; two crouches are two.
START_TEST(test_one_recognition_per_move) {
  std::vector<KeyFrame> long_crouch = moveKeys(Move::kCrouch);
  // Stay down three seconds longer: every key from the held one on moves later.
  for (KeyFrame& k : long_crouch)
    if (k.time >= 1.75) k.time += 3.0;
  std::vector<Gesture> found = test::recognise(keyedStream(long_crouch));
  ck_assert_msg(found.size() == 1 && found[0].move == Move::kCrouch, "%s", test::describe(found).c_str());

  const auto twice = [](Move move) { return joined({moveKeys(move), moveKeys(move)}); };
  for (Move move : {Move::kCrouch, Move::kTransfigure, Move::kSwingRightArm, Move::kRaiseLowerArms}) {
    found = test::recognise(keyedStream(twice(move)));
    ck_assert_msg(found.size() == 2 && countOf(found, move) == 2, "%s twice: %s", moveName(move),
                  test::describe(found).c_str());
  }
  // Two steps to the left in a row are two sidesteps; a step left and back, one each way.
  std::vector<KeyFrame> second = moveKeys(Move::kSidestepLeft);
  const std::vector<KeyFrame> first = second;
  for (KeyFrame& k : second) {
    k.pose.hips.x += first.back().pose.hips.x;
    for (glm::vec3& foot : k.pose.feet) foot.x += first.back().pose.feet[0].x;
  }
  found = test::recognise(keyedStream(joined({first, second})));
  ck_assert_msg(found.size() == 2 && countOf(found, Move::kSidestepLeft) == 2, "%s",
                test::describe(found).c_str());
}
END_TEST

// What is not the move does not count: too slow, too shallow, held, one foot only.
START_TEST(test_near_misses) {
  // Arms raised and lowered slowly (three times slower), or raised and held two seconds.
  std::vector<Gesture> found = test::recognise(keyedStream(slowed(moveKeys(Move::kRaiseLowerArms), 3.0)));
  ck_assert_msg(countOf(found, Move::kRaiseLowerArms) == 0, "slow raise: %s", test::describe(found).c_str());
  std::vector<KeyFrame> held = moveKeys(Move::kRaiseLowerArms);
  for (KeyFrame& k : held)
    if (k.time >= 0.95) k.time += 2.0;
  found = test::recognise(keyedStream(held));
  ck_assert_msg(countOf(found, Move::kRaiseLowerArms) == 0, "held up: %s", test::describe(found).c_str());

  // The right arm raised over a second and a half is no swing.
  found = test::recognise(keyedStream(slowed(moveKeys(Move::kSwingRightArm), 8.0)));
  ck_assert_msg(countOf(found, Move::kSwingRightArm) == 0, "slow swing: %s", test::describe(found).c_str());

  // A swing with the left arm coming up too is not the right arm's swing.
  std::vector<KeyFrame> both = moveKeys(Move::kSwingRightArm);
  for (KeyFrame& k : both) k.pose.arms[0] = k.pose.arms[1];
  found = test::recognise(keyedStream(both));
  ck_assert_msg(countOf(found, Move::kSwingRightArm) == 0, "both arms: %s", test::describe(found).c_str());

  // Knees bent a little (hips 20 cm down) is no crouch.
  std::vector<KeyFrame> shallow = moveKeys(Move::kCrouch);
  for (KeyFrame& k : shallow) k.pose.hips.y = std::max(k.pose.hips.y, -200.0f);
  found = test::recognise(keyedStream(shallow));
  ck_assert_msg(found.empty(), "shallow crouch: %s", test::describe(found).c_str());

  // A step of 12 cm, and a lunge (the left foot out and back), are no sidesteps.
  std::vector<KeyFrame> small = moveKeys(Move::kSidestepLeft);
  for (KeyFrame& k : small) {
    k.pose.hips.x *= 0.33f;
    for (glm::vec3& foot : k.pose.feet) foot.x *= 0.33f;
  }
  found = test::recognise(keyedStream(small));
  ck_assert_msg(found.empty(), "small step: %s", test::describe(found).c_str());
  std::vector<KeyFrame> lunge = moveKeys(Move::kSidestepLeft);
  for (KeyFrame& k : lunge) {
    k.pose.feet[1] = glm::vec3(0.0f);
    k.pose.hips.x = std::min(k.pose.hips.x, 150.0f);
  }
  found = test::recognise(keyedStream(lunge));
  ck_assert_msg(found.empty(), "lunge: %s", test::describe(found).c_str());

  // Arms spread and lowered, no hands on the chest: no transfigure.
  std::vector<KeyFrame> spread = moveKeys(Move::kTransfigure);
  for (KeyFrame& k : spread)
    if (k.time > 1.4) k.pose.arms[0] = k.pose.arms[1] = ArmKey();
  found = test::recognise(keyedStream(spread));
  ck_assert_msg(found.empty(), "spread only: %s", test::describe(found).c_str());
}
END_TEST

// The person's own left: stepping to their left moves them to the image's right when they face
// the camera, to its left when they face away; either way it is sidestep-left.
START_TEST(test_sidestep_is_the_persons_own_left) {
  const test::AnnotatedClip clip = test::moveClips()[static_cast<int>(Move::kSidestepLeft)];
  std::vector<PoseSample> poses = stream(clip.path, 30.0);
  const Camera camera = Camera::standard();
  const float image_x0 = camera.projectCamera(poses.front().joints[index(Joint::HIPS)]).x;
  const float image_x1 = camera.projectCamera(poses.back().joints[index(Joint::HIPS)]).x;
  ck_assert_msg(image_x1 > image_x0 + 10.0f, "hips from x = %.0f to %.0f px", image_x0, image_x1);

  // Turned round: the same poses rotated 180° about the vertical through the start, in the world.
  const glm::mat4 cam_from_world = camera.camFromWorld();
  const glm::mat4 world_from_cam = glm::inverse(cam_from_world);
  const glm::mat4 turn = glm::rotate(glm::mat4(1.0f), glm::radians(180.0f), glm::vec3(0, 1, 0));
  for (PoseSample& p : poses)
    for (glm::vec3& j : p.joints) j = glm::vec3(cam_from_world * turn * world_from_cam * glm::vec4(j, 1.0f));
  const float turned_x0 = camera.projectCamera(poses.front().joints[index(Joint::HIPS)]).x;
  const float turned_x1 = camera.projectCamera(poses.back().joints[index(Joint::HIPS)]).x;
  ck_assert_msg(turned_x1 < turned_x0 - 10.0f, "turned: hips from x = %.0f to %.0f px", turned_x0, turned_x1);
  const std::vector<Gesture> found = test::recognise(poses);
  ck_assert_msg(found.size() == 1 && found[0].move == Move::kSidestepLeft, "turned: %s",
                test::describe(found).c_str());
}
END_TEST

// Lost and initialising frames give nothing, and drop the moves under way.
START_TEST(test_lost_frames) {
  auto marked = [](std::vector<PoseSample> poses, double from, double to, PoseState state) {
    for (PoseSample& p : poses)
      if (p.time >= from && p.time <= to) p.state = state;
    return poses;
  };
  const std::string transfigure = test::moveClips()[static_cast<int>(Move::kTransfigure)].path;
  const std::string crouch = test::moveClips()[static_cast<int>(Move::kCrouch)].path;
  for (PoseState state : {PoseState::kLost, PoseState::kInitialising}) {
    // Lost between the spread and the hands on the chest: the transfigure is dropped.
    std::vector<Gesture> found = test::recognise(marked(stream(transfigure, 30.0), 1.45, 1.65, state));
    ck_assert_msg(found.empty(), "transfigure broken by a loss: %s", test::describe(found).c_str());
    // Lost on the way down: the crouch's start is unknown, nothing fires until the person has
    // stood up again.
    found = test::recognise(marked(stream(crouch, 30.0), 0.6, 0.95, state));
    ck_assert_msg(found.empty(), "crouch with its descent lost: %s", test::describe(found).c_str());
    // Lost while still down after the crouch fired: it does not fire again.
    found = test::recognise(marked(stream(crouch, 30.0), 1.35, 1.6, state));
    ck_assert_msg(found.size() == 1, "crouch lost while down: %s", test::describe(found).c_str());
  }
  // Nothing from the lost frames themselves, whatever pose they carry.
  GestureRecogniser recogniser;
  for (const PoseSample& p : marked(stream(crouch, 30.0), 0.0, 100.0, PoseState::kLost))
    ck_assert(recogniser.update(p).empty());
  ck_assert_int_eq(recogniser.dimensions().frames, 0);
  ck_assert(!recogniser.lastFeatures().has_value());

  // Losses in the pauses between moves change nothing.
  const test::AnnotatedClip all = test::moveClips().back();
  std::vector<PoseSample> poses = stream(all.path, 30.0);
  const std::vector<ScheduledMove> schedule = allMovesSchedule();
  for (size_t i = 0; i + 1 < schedule.size(); ++i)
    poses = marked(poses, schedule[i].end + 0.2, schedule[i].end + 0.5, PoseState::kLost);
  const std::vector<Gesture> found = test::recognise(poses);
  ck_assert_msg(movesOf(found) == allMovesSequence(), "with losses between moves: %s",
                test::describe(found).c_str());
}
END_TEST

// A gap in time longer than max_frame_gap acts as a loss; a jump back (a seek) starts afresh.
START_TEST(test_gaps_and_seeks) {
  const std::string transfigure = test::moveClips()[static_cast<int>(Move::kTransfigure)].path;
  std::vector<PoseSample> gapped;
  for (const PoseSample& p : stream(transfigure, 30.0))
    if (p.time < 1.2 || p.time > 1.75) gapped.push_back(p);
  std::vector<Gesture> found = test::recognise(gapped);
  ck_assert_msg(found.empty(), "transfigure across a gap: %s", test::describe(found).c_str());

  // A 0.2 s gap at 30 fps is within max_frame_gap: frames lost on the way do not matter.
  std::vector<PoseSample> dropped;
  for (const PoseSample& p : stream(transfigure, 30.0))
    if (p.time < 1.5 || p.time > 1.7) dropped.push_back(p);
  found = test::recognise(dropped);
  ck_assert_msg(found.size() == 1, "dropped frames: %s", test::describe(found).c_str());

  const std::string raise = test::moveClips()[static_cast<int>(Move::kRaiseLowerArms)].path;
  GestureRecogniser recogniser;
  int recognised = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (const PoseSample& p : stream(raise, 30.0))
      recognised += static_cast<int>(recogniser.update(p).size());
  ck_assert_int_eq(recognised, 2);
  ck_assert(recogniser.dimensions().frames > 0);
  recogniser.reset();
  ck_assert_int_eq(recogniser.dimensions().frames, 0);
}
END_TEST

START_TEST(test_confidence) {
  const test::AnnotatedClip all = test::moveClips().back();
  std::vector<PoseSample> unsure = stream(all.path, 30.0);
  for (PoseSample& p : unsure) p.confidence = 0.5f;
  std::vector<Gesture> found = test::recognise(unsure);
  ck_assert_int_eq(found.size(), allMovesSequence().size());
  for (const Gesture& g : found)
    ck_assert_msg(g.confidence >= 0.3f && g.confidence <= 0.5f, "%s: %.2f", moveName(g.move), g.confidence);
  GestureOptions strict;
  strict.min_pose_confidence = 0.6f;
  found = test::recognise(unsure, strict);
  ck_assert_msg(found.empty(), "below min_pose_confidence: %s", test::describe(found).c_str());
}
END_TEST

static Suite* recogniser_suite() {
  Suite* s = suite_create("gesture recogniser");
  TCase* tc = tcase_create("recogniser");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_move_names);
  tcase_add_test(tc, test_options_check);
  tcase_add_test(tc, test_each_move_clip_gives_its_move_once);
  tcase_add_test(tc, test_all_moves_in_order);
  tcase_add_test(tc, test_cmu_clips_give_only_what_they_contain);
  tcase_add_test(tc, test_frame_rate_independent);
  tcase_add_test(tc, test_body_size_independent);
  tcase_add_test(tc, test_one_recognition_per_move);
  tcase_add_test(tc, test_near_misses);
  tcase_add_test(tc, test_sidestep_is_the_persons_own_left);
  tcase_add_test(tc, test_lost_frames);
  tcase_add_test(tc, test_gaps_and_seeks);
  tcase_add_test(tc, test_confidence);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(recogniser_suite)
