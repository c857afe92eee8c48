#include "filter/tree_filter.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include "body/body_model.h"
#include "check_main.h"
#include "filter/occlusion.h"
#include "mocap/retarget.h"
#include "render/renderer.h"
#include "tree/pose_database.h"
#include "tree/tree_builder.h"
#include "util/data_path.h"

using namespace mocap;

namespace {

// A small tree (a few thousand poses of two clips) for the whole suite, and the body it is of.
struct Fixture {
  BodyModel body;
  Tree tree;
  std::string path;
  Fixture() : body(loadBodyModel()) {
    TreeBuildOptions options;
    options.database.motions = {bundledMotionPath("13_29"), bundledMotionPath("131_01")};
    options.database.poses = 8000;
    path = (std::filesystem::temp_directory_path() / ("tree_filter_test_" + std::to_string(getpid()) + ".mtree")).string();
    BuiltTree built = buildTree(options);
    writeTree(built, path);
    tree = Tree::load(path);
  }
  ~Fixture() { std::remove(path.c_str()); }
};

// Built once in the parent process (an unchecked fixture), before Check forks for each test.
Fixture* g_fixture = nullptr;
Fixture& fixture() { return *g_fixture; }
void setUp() {
  if (!g_fixture) g_fixture = new Fixture();
}
void tearDown() {
  delete g_fixture;
  g_fixture = nullptr;
}

// The working-resolution silhouette of `pose` seen by the tree camera moved by `shift` (mm, the
// person's x) and `closer` (mm towards the camera).
cv::Mat render(const Pose& pose, Renderer& renderer, float shift = 0.0f, float closer = 0.0f) {
  Camera camera = fixture().tree.camera();
  camera.placement.lateral = -shift;
  camera.placement.distance -= closer;
  PosedBody posed;
  poseBody(fixture().body, pose, posed);
  RenderMesh mesh;
  mesh.vertices = posed.vertices;
  mesh.triangles = fixture().body.triangles;
  mesh.triangle_parts = fixture().body.triangle_parts;
  return renderer.renderSilhouette(mesh, camera);
}

// Where `pose`'s joints are in the image of the same moved camera.
std::array<glm::vec2, kNumJoints> project(const Pose& pose, float shift = 0.0f, float closer = 0.0f) {
  Camera camera = fixture().tree.camera();
  camera.placement.lateral = -shift;
  camera.placement.distance -= closer;
  const JointTransforms t = forwardKinematics(fixture().body.skeleton, pose);
  std::array<glm::vec2, kNumJoints> out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = camera.project(t.positions[j]);
  return out;
}

double meanError(const std::array<glm::vec2, kNumJoints>& a, const std::array<glm::vec2, kNumJoints>& b) {
  double sum = 0;
  int n = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const Joint joint = static_cast<Joint>(j);
    if (joint == Joint::LEFT_HAND_FINGER1 || joint == Joint::RIGHT_HAND_FINGER1 || joint == Joint::LEFT_TOE_BASE ||
        joint == Joint::RIGHT_TOE_BASE)
      continue;
    sum += glm::length(a[j] - b[j]);
    ++n;
  }
  return sum / n;
}

// A pose of the tree with its left arm raised further than the tree has it: what fit-limbs
// moves the estimate towards.
Pose armRaisedBeyondTheTree() {
  Pose pose = fixture().tree.pose(fixture().tree.level(2).first_node + 7);
  const int arm = static_cast<int>(Joint::LEFT_ARM);
  pose.rotations[arm] = glm::normalize(glm::angleAxis(0.6f, glm::vec3(0.0f, 0.0f, 1.0f)) * pose.rotations[arm]);
  return pose;
}

}  // namespace

// From scratch (no prior), the filter finds the poses the tree holds, wherever the person
// stands and however far.
START_TEST(test_detection_finds_the_trees_own_poses) {
  Fixture& f = fixture();
  Renderer renderer;
  const TreeLevel& leaves = f.tree.level(f.tree.levelCount() - 1);
  int found = 0, tried = 0;
  for (std::uint32_t i = 0; i < leaves.node_count; i += leaves.node_count / 40) {
    const std::uint32_t node = leaves.first_node + i;
    const Pose pose = f.tree.pose(node);
    // facing the camera roughly: front and back are the same silhouette
    double h = f.tree.heading(node);
    if (h > M_PI) h -= 2 * M_PI;
    if (std::fabs(h) > 1.0) continue;
    for (const auto& [shift, closer] : {std::pair<float, float>{0, 0}, {400, 300}, {-500, -500}}) {
      TreeFilter filter(f.tree, f.body.skeleton, FilterOptions{});
      const Observation obs = observeMask(render(pose, renderer, shift, closer));
      const Estimate e = filter.step(obs);
      ck_assert(e.has_pose);
      const double err = meanError(e.joints_working, project(pose, shift, closer));
      ++tried;
      // its joints, or its leaf: another member of the leaf has the same silhouette
      const bool ok = err < 4.0 || e.node == node;
      found += ok;
      if (!ok)
        std::printf("node %u shift %.0f closer %.0f: error %.1f px (found node %u, distance %.3f)\n", node,
                    shift, closer, err, e.node, e.distance);
    }
  }
  ck_assert_int_gt(tried, 10);
  ck_assert_msg(found >= tried * 0.8, "found %d of %d", found, tried);
}
END_TEST

// With fit-limbs, each limb's fit starts from the last frame's fit where that fits better
// (FilterOptions::fit_from_last), but never from a fit before a frame with no pose: after the
// empty frames the estimate is the one a fresh filter gives.
START_TEST(test_fit_starts_afresh_after_a_frame_with_no_pose) {
  Fixture& f = fixture();
  Renderer renderer;
  FilterOptions options;
  options.fit_limbs = true;
  const Observation seen = observeMask(render(armRaisedBeyondTheTree(), renderer));
  const Observation empty = observeMask(cv::Mat(240, 320, CV_8U, cv::Scalar(0)));
  TreeFilter followed(f.tree, f.body.skeleton, options), fresh(f.tree, f.body.skeleton, options);
  followed.setBody(f.body);
  fresh.setBody(f.body);
  const Estimate first = followed.step(seen);
  ck_assert(first.has_pose);
  ck_assert(followed.step(seen).has_pose);
  ck_assert(!followed.step(empty).has_pose);
  const Estimate after = followed.step(seen), alone = fresh.step(seen);
  ck_assert(after.has_pose && alone.has_pose);
  ck_assert_int_eq(after.node, alone.node);  // the same detection
  ck_assert_int_eq(after.member, alone.member);
  for (int j = 0; j < kNumJoints; ++j)
    ck_assert_msg(glm::length(after.joints_working[j] - alone.joints_working[j]) < 1e-4f, "joint %d: %.4f px apart", j,
                  glm::length(after.joints_working[j] - alone.joints_working[j]));
}
END_TEST

// FilterOptions::fit_interval: the full fit every N frames with a pose; between, only the last
// fit's limbs carried (five drawings instead of a hundred or more), so the pose given out is still the
// last fit's, not the tree's.
START_TEST(test_fit_interval_carries_the_fit_between) {
  Fixture& f = fixture();
  Renderer renderer;
  FilterOptions options;
  options.fit_limbs = true;
  const Observation seen = observeMask(render(armRaisedBeyondTheTree(), renderer));
  std::array<glm::vec2, kNumJoints> last{};
  FilterOptions never = options;
  never.fit_interval = 0;
  ck_assert(!never.Check());
  TreeFilter every(f.tree, f.body.skeleton, options);
  options.fit_interval = 3;
  TreeFilter third(f.tree, f.body.skeleton, options);
  FilterOptions unfitted = options;
  unfitted.fit_limbs = false;
  TreeFilter tree_only(f.tree, f.body.skeleton, unfitted);
  every.setBody(f.body);
  third.setBody(f.body);
  for (int frame = 0; frame < 7; ++frame) {
    const Estimate a = every.step(seen), b = third.step(seen), t = tree_only.step(seen);
    ck_assert(a.has_pose && b.has_pose && t.has_pose);
    ck_assert_int_eq(a.node, b.node);  // the tracking is the same
    const bool full = frame % 3 == 0;
    // the fit draws the body a hundred times or more, the carry five
    if (full)
      ck_assert_msg(b.evaluated > t.evaluated + 50, "frame %d: %d evaluations, the tree's %d", frame, b.evaluated,
                    t.evaluated);
    else
      ck_assert_msg(b.evaluated <= t.evaluated + 5 && a.evaluated > t.evaluated + 50,
                    "frame %d: %d evaluations (every frame: %d), the tree's %d", frame, b.evaluated, a.evaluated,
                    t.evaluated);
    // between, the pose given out is the last fit's, not the tree's
    const double from_tree = meanError(b.joints_working, t.joints_working);
    if (full)
      ck_assert_msg(from_tree > 0.5, "frame %d: the fit moved the joints %.2f px", frame, from_tree);
    else
      ck_assert_msg(meanError(b.joints_working, last) < 0.2 * from_tree, "frame %d: %.2f px from the last fit, %.2f from the tree's pose",
                    frame, meanError(b.joints_working, last), from_tree);
    last = b.joints_working;
  }
}
END_TEST

// fitDistance, the benchmarks' view of how well any leaf fits: a leaf's own pose fits its
// silhouette better than other leaves do, the refined placement is never worse than the aligned
// one, and for the estimate's leaf it is the estimate's distance.
START_TEST(test_fit_distance_of_any_leaf) {
  Fixture& f = fixture();
  Renderer renderer;
  const TreeLevel& leaves = f.tree.level(f.tree.levelCount() - 1);
  int checked = 0, refined_better = 0;
  for (std::uint32_t i = 0; i < leaves.node_count; i += leaves.node_count / 6) {
    const std::uint32_t node = leaves.first_node + i;
    const Observation obs = observeMask(render(f.tree.pose(node), renderer, 300.0f, 200.0f));
    TreeFilter filter(f.tree, f.body.skeleton, FilterOptions{});
    const Estimate e = filter.step(obs);
    ck_assert(e.has_pose);
    ck_assert_msg(std::fabs(filter.fitDistance(e.node, obs) - e.distance) < 1e-9, "estimate %.5f, fitDistance %.5f",
                  e.distance, filter.fitDistance(e.node, obs));
    const double own = filter.fitDistance(node, obs);
    const double aligned = filter.fitDistance(node, obs, false);
    ck_assert(own <= aligned);
    refined_better += own < aligned;
    int worse = 0, others = 0;
    for (std::uint32_t k = 0; k < leaves.node_count; k += leaves.node_count / 50) {
      const std::uint32_t other = leaves.first_node + k;
      if (other == node) continue;
      ++others;
      worse += filter.fitDistance(other, obs) > own;
    }
    ck_assert_msg(worse >= others - 1, "leaf %u: %d of %d others fit worse than its own %.4f", node, worse, others, own);
    ++checked;
  }
  ck_assert_int_ge(checked, 5);
  ck_assert_int_ge(refined_better, checked / 2);  // the person stands off where align() puts a leaf
}
END_TEST

// A clip of the tree's own motion, rendered frame by frame, is tracked closely.
START_TEST(test_tracks_a_rendered_clip) {
  Fixture& f = fixture();
  Renderer renderer;
  const Motion clip = loadMotion(bundledMotionPath("13_29"), f.body.skeleton);
  TreeFilter filter(f.tree, f.body.skeleton, FilterOptions{});
  OcclusionTest occlusion(f.body, f.tree.camera());
  std::array<bool, kNumBodyParts> hidden{};
  double sum = 0;
  int frames = 0, tracking = 0, flipped = 0;
  for (double t = 1.0; t < 4.0; t += 1.0 / 30) {
    Pose pose = samplePose(clip, t);
    pose.root.x = pose.root.z = 0;  // the tree's canonical placement; the filter tracks any other
    const Estimate e = filter.step(observeMask(render(pose, renderer)), &hidden);
    ck_assert(e.has_pose);
    hidden = occlusion.hiddenParts(e.pose);
    sum += meanError(e.joints_working, project(pose));
    ++frames;
    tracking += e.state == TrackState::kTracking;
    // Never flipped front to back: this clip faces the camera throughout, and a leaf can hold
    // a pose facing away with the same silhouette (the prior must choose the member that faces
    // the camera).
    const double turned = std::remainder(headingOf(e.pose.rotations[0]) - headingOf(pose.rotations[0]), 2 * M_PI);
    flipped += std::fabs(turned) > M_PI / 2;
  }
  const double mean = sum / frames;
  ck_assert_msg(mean < 5.0, "mean 2D error %.2f px over %d frames", mean, frames);
  ck_assert_int_eq(tracking, frames - 1);
  ck_assert_msg(flipped == 0, "%d of %d frames face the wrong way", flipped, frames);
}
END_TEST

// Nobody in view: lost, no pose; the person back: found again.
START_TEST(test_lost_and_recovered) {
  Fixture& f = fixture();
  Renderer renderer;
  TreeFilter filter(f.tree, f.body.skeleton, FilterOptions{});
  const Pose pose = f.tree.pose(f.tree.level(2).first_node);
  Estimate e = filter.step(observeMask(render(pose, renderer)));
  ck_assert(e.has_pose);
  const cv::Mat empty(240, 320, CV_8U, cv::Scalar(0));
  for (int i = 0; i < 5; ++i) {
    e = filter.step(observeMask(empty));
    ck_assert(!e.has_pose);
    ck_assert(e.state == TrackState::kLost);
  }
  e = filter.step(observeMask(render(pose, renderer)));
  ck_assert(e.has_pose);
  ck_assert(e.state == TrackState::kInitialising);
  e = filter.step(observeMask(render(pose, renderer)));
  ck_assert(e.state == TrackState::kTracking);
}
END_TEST

// A blob that looks like no body at all is not given a confident pose.
START_TEST(test_no_confident_pose_for_a_non_person) {
  Fixture& f = fixture();
  TreeFilter filter(f.tree, f.body.skeleton, FilterOptions{});
  cv::Mat blob(240, 320, CV_8U, cv::Scalar(0));
  cv::rectangle(blob, cv::Rect(40, 100, 240, 60), 255, cv::FILLED);  // a car, say
  Estimate e;
  for (int i = 0; i < 5; ++i) e = filter.step(observeMask(blob));
  ck_assert_msg(!e.has_pose || e.confidence < 0.2, "confidence %.2f, distance %.2f", e.confidence,
                e.distance);
}
END_TEST

// DM2's occlusion test: an arm behind the back is hidden, nothing else.
START_TEST(test_occlusion_hides_the_arm_behind_the_torso) {
  Fixture& f = fixture();
  OcclusionTest occlusion(f.body, f.tree.camera());
  Pose pose = Pose::rest(f.body.skeleton);
  ck_assert(!occlusion.hiddenParts(pose)[index(BodyPart::RIGHT_LOWER_ARM)]);
  // turned sideways: the far arm is behind the body
  pose.rotations[0] = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
  const auto hidden = occlusion.hiddenParts(pose, 20);
  int hidden_count = 0;
  for (bool h : hidden) hidden_count += h;
  ck_assert(hidden_count >= 1);
  ck_assert(!hidden[index(BodyPart::HEAD)] && !hidden[index(BodyPart::TORSO)]);

  // By share: at rest no part is half hidden; turned 60°, no part is wholly hidden (the paper's
  // test finds none) but the far arm is mostly behind the body; a wholly hidden part is hidden
  // by any share.
  const auto front = occlusion.hiddenParts(Pose::rest(f.body.skeleton), 1, 0.5);
  for (int p = 0; p < kNumBodyParts; ++p)
    ck_assert_msg(!front[p], "%s half hidden at rest", std::string(kBodyPartNames[p]).c_str());
  Pose turned = Pose::rest(f.body.skeleton);
  turned.rotations[0] = glm::angleAxis(glm::radians(60.0f), glm::vec3(0, 1, 0));
  int wholly = 0, half = 0;
  for (bool h : occlusion.hiddenParts(turned)) wholly += h;
  for (bool h : occlusion.hiddenParts(turned, 1, 0.5)) half += h;
  ck_assert_int_eq(wholly, 0);
  ck_assert_int_ge(half, 1);
  const auto side = occlusion.hiddenParts(pose, 20, 0.5);
  for (int p = 0; p < kNumBodyParts; ++p)
    if (hidden[p]) ck_assert(side[p]);
  ck_assert(!side[index(BodyPart::HEAD)] && !side[index(BodyPart::TORSO)]);

  // A question asked again is answered from the last answer, a new one rendered: every answer
  // of the sequence is a fresh test's (and they differ, so a stale answer would show).
  struct Question {
    const Pose* pose;
    int min_pixels;
    double share;
  };
  const Question questions[] = {{&pose, 20, 1.0}, {&pose, 20, 1.0}, {&turned, 1, 1.0}, {&turned, 1, 1.0},
                                {&pose, 20, 1.0}, {&turned, 1, 0.5}, {&turned, 1, 0.5}, {&turned, 1, 1.0}};
  for (const Question& q : questions) {
    OcclusionTest fresh(f.body, f.tree.camera());
    ck_assert(occlusion.hiddenParts(*q.pose, q.min_pixels, q.share) == fresh.hiddenParts(*q.pose, q.min_pixels, q.share));
  }
  ck_assert(occlusion.hiddenParts(pose, 20) != occlusion.hiddenParts(turned, 1));
  ck_assert(occlusion.hiddenParts(turned, 1) != occlusion.hiddenParts(turned, 1, 0.5));
}
END_TEST

// The re-detection runs beside the track from the track's own state: when it is not taken
// over, the track goes on exactly as without it (everything a frame changes is restored).
START_TEST(test_redetection_not_taken_leaves_the_track_alone) {
  Fixture& f = fixture();
  Renderer renderer;
  const Motion clip = loadMotion(bundledMotionPath("13_29"), f.body.skeleton);
  FilterOptions plain, beside;
  plain.redetect_interval = 0;
  beside.redetect_interval = 1;    // every frame
  beside.redetect_ratio = 1e-12;   // never good enough to take over
  beside.redetect_depth_ratio = 1e-12;
  TreeFilter a(f.tree, f.body.skeleton, plain), b(f.tree, f.body.skeleton, beside);
  int more = 0;
  for (double t = 1.0; t < 2.5; t += 1.0 / 30) {
    Pose pose = samplePose(clip, t);
    pose.root.x = pose.root.z = 0;
    const Observation obs = observeMask(render(pose, renderer));
    const Estimate ea = a.step(obs), eb = b.step(obs);
    ck_assert(ea.has_pose && eb.has_pose);
    ck_assert_uint_eq(ea.node, eb.node);
    ck_assert_uint_eq(ea.member, eb.member);
    ck_assert_double_eq(ea.placement.scale, eb.placement.scale);
    ck_assert_double_eq(ea.placement.dx, eb.placement.dx);
    ck_assert_double_eq(ea.confidence, eb.confidence);
    more += eb.evaluated > ea.evaluated;  // the detections' work is counted
  }
  ck_assert_int_gt(more, 30);
}
END_TEST

// A detection carries both ways a silhouette may face (a leaf holds poses facing the camera
// and away from it); once tracking, the particles carried face the estimate's way only
// (FilterOptions::particle_turn): a light particle on the far side would let a frame that fits
// the track badly hand it to the depth-flipped twin.
START_TEST(test_tracked_particles_face_the_estimates_way) {
  Fixture& f = fixture();
  Renderer renderer;
  const TreeLevel& leaves = f.tree.level(f.tree.levelCount() - 1);
  FilterOptions unlimited;
  unlimited.particle_turn = 4.0;  // beyond π: every member may be carried
  int far_detected = 0, far_unlimited = 0, far_tracked = 0, frames = 0;
  for (std::uint32_t i = 0; i < leaves.node_count; i += leaves.node_count / 30) {
    const Pose pose = f.tree.pose(leaves.first_node + i);
    const Observation obs = observeMask(render(pose, renderer));
    TreeFilter limited(f.tree, f.body.skeleton, FilterOptions{}), open(f.tree, f.body.skeleton, unlimited);
    auto far = [](const TreeFilter& filter, const Estimate& e) {
      int n = 0;
      const double facing = headingOf(e.pose.rotations[0]);
      for (const float h : filter.particleHeadings()) n += std::fabs(std::remainder(h - facing, 2.0 * M_PI)) > 1.571;
      return n;
    };
    Estimate e = limited.step(obs);
    const Estimate eo = open.step(obs);
    if (!e.has_pose || !eo.has_pose) continue;
    far_detected += far(limited, e) > 0;
    for (int k = 0; k < 3; ++k) {
      e = limited.step(obs);
      const Estimate o = open.step(obs);
      ck_assert(e.has_pose && o.has_pose);
      far_tracked += far(limited, e);
      far_unlimited += far(open, o) > 0;
      ++frames;
    }
  }
  ck_assert_int_gt(frames, 60);
  ck_assert_int_gt(far_detected, 0);   // the situation arises: detections carry both sides
  ck_assert_int_gt(far_unlimited, 0);  // and, without the limit, tracked frames keep them
  ck_assert_int_eq(far_tracked, 0);
}
END_TEST

// After a frame that fitted badly (distance d), the likelihood's σ is at least
// FilterOptions::likelihood_relax · (d − relax_from): the differences between bad fits are the
// tree's gaps more than evidence, and at eq. 3's σ they outweigh the dynamics. Checked against
// the filter without the rule given that σ by hand, frame by frame, on poses carrying a bag no
// pose of the tree has.
START_TEST(test_likelihood_relaxed_after_a_bad_fit) {
  Fixture& f = fixture();
  Renderer renderer;
  const TreeLevel& leaves = f.tree.level(f.tree.levelCount() - 1);
  const FilterOptions options;
  FilterOptions strict = options;
  strict.likelihood_relax = 0.0;
  int relaxed_frames = 0, changed = 0;
  for (std::uint32_t i = 0; i < leaves.node_count; i += leaves.node_count / 20) {
    const Pose pose = f.tree.pose(leaves.first_node + i);
    cv::Mat clean = render(pose, renderer);
    cv::Mat bag = clean.clone();  // something carried
    const glm::vec2 hand = project(pose)[index(Joint::RIGHT_HAND)];
    cv::rectangle(bag, cv::Rect(static_cast<int>(hand.x) - 12, static_cast<int>(hand.y), 24, 24), 255, cv::FILLED);
    TreeFilter relaxed(f.tree, f.body.skeleton, options), by_hand(f.tree, f.body.skeleton, strict),
        plain(f.tree, f.body.skeleton, strict);
    double last = 0.0;
    bool tracking = false;
    for (const cv::Mat* frame : {&clean, &clean, &bag, &bag, &bag, &clean, &clean}) {
      const Observation obs = observeMask(*frame);
      FilterOptions o = strict;
      if (tracking)
        o.likelihood_sigma = std::max(options.likelihood_sigma, options.likelihood_relax * (last - options.relax_from));
      by_hand.setOptions(o);
      relaxed_frames += o.likelihood_sigma > options.likelihood_sigma;
      const Estimate a = relaxed.step(obs), b = by_hand.step(obs), c = plain.step(obs);
      ck_assert(a.has_pose == b.has_pose);
      if (!a.has_pose) break;
      ck_assert_uint_eq(a.node, b.node);
      ck_assert_uint_eq(a.member, b.member);
      ck_assert_double_eq(a.distance, b.distance);
      ck_assert_double_eq(a.confidence, b.confidence);
      changed += a.node != c.node || a.member != c.member || a.confidence != c.confidence;
      last = a.distance;
      tracking = true;
    }
  }
  ck_assert_int_gt(relaxed_frames, 3);  // the bag makes some frames fit badly
  ck_assert_int_gt(changed, 0);         // and there the rule changes the outcome
}
END_TEST

namespace {

// A person standing (131_01 at 0.5 s) at the tree's canonical placement.
Pose standingPose() {
  Pose pose = samplePose(loadMotion(bundledMotionPath("131_01"), fixture().body.skeleton), 0.5);
  pose.root.x = pose.root.z = 0;
  return pose;
}

}  // namespace

// A person coming towards the camera until the frame cuts the feet off: the depth and the 2D
// joints are followed through the cut frames, the head kept where it is (align's heads together,
// the unseen part of the window free); closer still, cut at the top too, no pose.
START_TEST(test_follows_a_person_the_frame_cuts) {
  Fixture& f = fixture();
  Renderer renderer;
  TreeFilter filter(f.tree, f.body.skeleton, FilterOptions());
  const Pose pose = standingPose();
  int cut = 0;
  double worst_depth = 0.0, sum_error = 0.0;
  for (int k = 0; k <= 45; ++k) {
    const float closer = 25.0f * k;  // 3.5 m to 2.4 m
    const cv::Mat mask = render(pose, renderer, 0.0f, closer);
    const Observation obs = observeMask(mask);
    const Estimate e = filter.step(obs);
    ck_assert(e.has_pose);
    if (obs.person.y + obs.person.height < mask.rows) continue;
    ++cut;
    Camera camera = f.tree.camera();
    camera.placement.distance -= closer;
    const JointTransforms t = forwardKinematics(f.body.skeleton, pose);
    const double depth = camera.toCamera(t.positions[0]).z;
    worst_depth = std::max(worst_depth, std::fabs(e.root_camera.z / depth - 1.0));
    sum_error += meanError(e.joints_working, project(pose, 0.0f, closer));
  }
  // Measured: 1.5 % and 1.0 px; with the box's bottom taken for the feet 9.5 % and 2.7 px, with
  // the unseen part of the window charged as background 6.3 % and 1.7 px.
  ck_assert_int_gt(cut, 10);
  ck_assert_msg(worst_depth < 0.04, "depth off by %.1f %% in a cut frame", 100 * worst_depth);
  ck_assert_msg(sum_error / cut < 1.4, "mean 2D error %.2f px over the cut frames", sum_error / cut);
  // On, closer than the frame's height holds (cut at the top too): no pose.
  int both = 0;
  for (float closer = 1150.0f; closer <= 2700.0f; closer += 50.0f) {
    const Observation obs = observeMask(render(pose, renderer, 0.0f, closer));
    const Estimate e = filter.step(obs);
    if (obs.person.y > 0) continue;
    ++both;
    ck_assert_msg(!e.has_pose, "a pose for a person cut at the top and the bottom (%.0f mm closer)", closer);
  }
  ck_assert_int_gt(both, 3);
}
END_TEST

// A person stepping sideways out of the picture: followed while the frame's side edge cuts them,
// down to 40 % of their width in view (align pins the seen side, not the centroid); with a fifth
// or less in view, no pose.
START_TEST(test_follows_a_person_leaving_by_the_side) {
  Fixture& f = fixture();
  Renderer renderer;
  TreeFilter filter(f.tree, f.body.skeleton, FilterOptions());
  const Pose pose = standingPose();
  int cut = 0, full_width = 0, sliver = 0;
  double sum_error = 0.0, worst = 0.0;
  for (int k = 0; k <= 110; ++k) {
    const float shift = 20.0f * k;  // 0 to 2.2 m to the side, 3.5 m away
    const cv::Mat mask = render(pose, renderer, shift);
    const Observation obs = observeMask(mask);
    const Estimate e = filter.step(obs);
    if (k == 0) full_width = obs.person.width;
    if (obs.person.x + obs.person.width < mask.cols) continue;
    if (5 * obs.person.width < full_width) {
      // a sliver in view: the rest fits any pose, so none is given (the track is lost when the
      // silhouette is under min_seen of the pose's, and no detection starts at a side edge)
      ++sliver;
      ck_assert_msg(!e.has_pose, "a pose from %d px of the person's %d", obs.person.width, full_width);
      continue;
    }
    if (5 * obs.person.width < 2 * full_width) continue;
    ++cut;
    ck_assert(e.has_pose);
    const double err = meanError(e.joints_working, project(pose, shift));
    sum_error += err;
    worst = std::max(worst, err);
  }
  // Measured: 2.4 px, at worst 3.7; with the centroids put together, 12.8 px already with 72 %
  // of the width in view, 27 px at 40 %.
  ck_assert_int_gt(cut, 12);
  ck_assert_int_gt(sliver, 4);
  ck_assert_msg(sum_error / cut < 3.5 && worst < 6.0, "mean 2D error %.2f px, worst %.2f, over %d cut frames",
                sum_error / cut, worst, cut);
}
END_TEST

static Suite* tree_filter_suite(void) {
  Suite* s = suite_create("tree_filter");
  TCase* tc = tcase_create("filter");
  tcase_set_timeout(tc, 300);
  tcase_add_unchecked_fixture(tc, setUp, tearDown);
  tcase_add_test(tc, test_detection_finds_the_trees_own_poses);
  tcase_add_test(tc, test_tracks_a_rendered_clip);
  tcase_add_test(tc, test_fit_distance_of_any_leaf);
  tcase_add_test(tc, test_fit_starts_afresh_after_a_frame_with_no_pose);
  tcase_add_test(tc, test_fit_interval_carries_the_fit_between);
  tcase_add_test(tc, test_lost_and_recovered);
  tcase_add_test(tc, test_no_confident_pose_for_a_non_person);
  tcase_add_test(tc, test_occlusion_hides_the_arm_behind_the_torso);
  tcase_add_test(tc, test_redetection_not_taken_leaves_the_track_alone);
  tcase_add_test(tc, test_tracked_particles_face_the_estimates_way);
  tcase_add_test(tc, test_likelihood_relaxed_after_a_bad_fit);
  tcase_add_test(tc, test_follows_a_person_the_frame_cuts);
  tcase_add_test(tc, test_follows_a_person_leaving_by_the_side);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(tree_filter_suite)
