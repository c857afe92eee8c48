#include "filter/limb_fit.h"

#include <cmath>

#include "body/body_model.h"
#include "check_main.h"
#include "render/renderer.h"

using namespace mocap;

namespace {

const BodyModel& body() {
  static const BodyModel model = loadBodyModel();
  return model;
}

const Camera& camera() {
  static const Camera c = Camera::standard();
  return c;
}

cv::Mat render(const Pose& pose) {
  static Renderer renderer;
  PosedBody posed;
  poseBody(body(), pose, posed);
  RenderMesh mesh;
  mesh.vertices = posed.vertices;
  mesh.triangles = body().triangles;
  mesh.triangle_parts = body().triangle_parts;
  return renderer.renderSilhouette(mesh, camera());
}

glm::vec2 jointPixel(const Pose& pose, Joint joint) {
  return camera().project(forwardKinematics(body().skeleton, pose).positions[index(joint)]);
}

// `pose` with `joint` turned by `angle` (radians) about the camera's line of sight: the limb
// swung within the image.
Pose swung(Pose pose, Joint joint, float angle) {
  const JointTransforms t = forwardKinematics(body().skeleton, pose);
  const glm::vec3 sight = glm::normalize(t.positions[index(joint)] - camera().centre());
  const glm::quat parent = t.rotations[kJointParents[index(joint)]];
  pose.rotations[index(joint)] =
      glm::normalize(glm::inverse(parent) * glm::angleAxis(angle, sight) * parent * pose.rotations[index(joint)]);
  return pose;
}

// Arms spread and one knee bent: every limb shows beside the torso.
Pose spreadPose() {
  Pose pose = Pose::rest(body().skeleton);
  pose = swung(pose, Joint::LEFT_ARM, 0.5f);
  pose = swung(pose, Joint::RIGHT_ARM, -0.4f);
  pose = swung(pose, Joint::LEFT_FORE_ARM, 0.4f);
  pose = swung(pose, Joint::RIGHT_UP_LEG, -0.25f);
  pose = swung(pose, Joint::RIGHT_LEG, 0.3f);
  return pose;
}

}  // namespace

// The CPU rasterisation agrees with the renderer: the rendered pose's own silhouette is a near
// perfect fit, and a pose with an arm elsewhere a clearly worse one.
START_TEST(test_distance_agrees_with_the_renderer) {
  const Pose pose = spreadPose();
  const Observation obs = observeMask(render(pose));
  LimbFit fit(body(), camera());
  const int finest = static_cast<int>(obs.levels.size()) - 1;
  const double own = fit.distance(pose, Placement{}, obs, finest);
  const double other = fit.distance(swung(pose, Joint::LEFT_ARM, -0.6f), Placement{}, obs, finest);
  ck_assert_msg(own < 0.2 * other, "own %.4f, other %.4f", own, other);
  // a placement moves the model off the silhouette it was rendered to fit
  const double moved = fit.distance(pose, Placement{1.0, 6.0, 0.0}, obs, finest);
  ck_assert_msg(moved > 3 * own, "own %.4f, moved by 6 px %.4f", own, moved);
}
END_TEST

// Limbs the tree put 15–20° off are swung back to the silhouette: the hands and feet move to
// within two pixels of where they are.
START_TEST(test_fits_limbs_the_tree_put_off) {
  const Pose truth = spreadPose();
  Pose start = swung(truth, Joint::LEFT_ARM, -0.3f);
  start = swung(start, Joint::RIGHT_FORE_ARM, 0.35f);
  start = swung(start, Joint::LEFT_UP_LEG, 0.25f);
  const Observation obs = observeMask(render(truth));
  LimbFit fit(body(), camera());
  LimbFitResult result;
  const Pose fitted = fit.fit(start, Placement{}, obs, static_cast<int>(obs.levels.size()) - 1, 0.005, &result);
  ck_assert(result.distance_after < 0.5 * result.distance_before);
  for (const Joint joint : {Joint::LEFT_HAND, Joint::RIGHT_HAND, Joint::LEFT_FOOT, Joint::RIGHT_FOOT}) {
    const double before = glm::length(jointPixel(start, joint) - jointPixel(truth, joint));
    const double after = glm::length(jointPixel(fitted, joint) - jointPixel(truth, joint));
    ck_assert_msg(after < 2.0, "%s: %.1f px from the truth (%.1f before)", kJointNames[index(joint)].data(), after,
                  before);
  }
}
END_TEST

// The legs are swung within the image only (LimbFitOptions::swing_legs_in_depth, off), the arms
// in depth too: a leg swung across the image is still fitted, with half the tries for the legs,
// and a leg turned towards the camera — which the silhouette barely shows — is left as it was.
START_TEST(test_legs_swung_within_the_image) {
  const Pose truth = spreadPose();
  const Pose start = swung(truth, Joint::LEFT_UP_LEG, 0.25f);
  const Observation obs = observeMask(render(truth));
  const int finest = static_cast<int>(obs.levels.size()) - 1;
  LimbFitOptions in_depth;
  in_depth.swing_legs_in_depth = true;
  LimbFit flat_fit(body(), camera()), depth_fit(body(), camera(), in_depth);
  LimbFitResult flat, depth;
  const Pose fitted = flat_fit.fit(start, Placement{}, obs, finest, 0.005, &flat);
  depth_fit.fit(start, Placement{}, obs, finest, 0.005, &depth);
  ck_assert_msg(flat.evaluations < depth.evaluations, "tries: %d within the image, %d in depth too", flat.evaluations,
                depth.evaluations);
  const double foot = glm::length(jointPixel(fitted, Joint::LEFT_FOOT) - jointPixel(truth, Joint::LEFT_FOOT));
  ck_assert_msg(foot < 2.0, "the left foot %.1f px from the truth", foot);
  // the thigh turned towards the camera about the axis across it: no swing within the image
  // undoes that, and none is made
  const JointTransforms t = forwardKinematics(body().skeleton, truth);
  const int hip = index(Joint::LEFT_UP_LEG), knee = index(Joint::LEFT_LEG);
  const glm::vec3 sight = glm::normalize(t.positions[hip] - camera().centre());
  const glm::vec3 across = glm::normalize(glm::cross(t.positions[knee] - t.positions[hip], sight));
  Pose towards = truth;
  const glm::quat parent = t.rotations[kJointParents[hip]];
  towards.rotations[hip] =
      glm::normalize(glm::inverse(parent) * glm::angleAxis(0.3f, across) * parent * truth.rotations[hip]);
  const Pose kept = flat_fit.fit(towards, Placement{}, obs, finest, 0.005);
  const glm::vec3 knee_towards = forwardKinematics(body().skeleton, towards).positions[knee];
  const glm::vec3 knee_kept = forwardKinematics(body().skeleton, kept).positions[knee];
  ck_assert_msg(glm::length(knee_kept - knee_towards) < 1.0f, "the knee moved %.1f mm",
                glm::length(knee_kept - knee_towards));
}
END_TEST

// A silhouette that shows nothing of a limb's pose (the whole body where the model already is)
// leaves the pose as it was: the prior holds it.
START_TEST(test_keeps_a_pose_that_fits) {
  const Pose truth = spreadPose();
  const Observation obs = observeMask(render(truth));
  LimbFit fit(body(), camera());
  const Pose fitted = fit.fit(truth, Placement{}, obs, static_cast<int>(obs.levels.size()) - 1, 0.005);
  for (const Joint joint : {Joint::LEFT_HAND, Joint::RIGHT_HAND, Joint::LEFT_FOOT, Joint::RIGHT_FOOT})
    ck_assert_float_lt(glm::length(jointPixel(fitted, joint) - jointPixel(truth, joint)), 1.0f);
}
END_TEST

// Arms hanging by the body, the tree's pose 6–11° off each: fitted at treefilter's level (the
// middle one), the hands come within 2.5 px (2.2 at worst, 1.3 before the swings in depth got
// their tighter prior, LimbFitOptions::depth_prior_sigma). One coordinate pass a round leaves
// them 2–6 px off here (a bone's best swing about one axis moves once the other has moved).
START_TEST(test_fits_arms_hanging_by_the_body) {
  const int middle = 1;
  LimbFit fit(body(), camera());
  for (const float hang : {0.0f, 0.2f, 0.35f}) {
    Pose truth = Pose::rest(body().skeleton);
    truth = swung(truth, Joint::LEFT_ARM, hang);
    truth = swung(truth, Joint::RIGHT_ARM, -hang);
    const Observation obs = observeMask(render(truth));
    for (const float off : {0.1f, 0.2f}) {
      Pose start = swung(truth, Joint::LEFT_ARM, off);
      start = swung(start, Joint::RIGHT_ARM, -off);
      const Pose fitted = fit.fit(start, Placement{}, obs, middle, 0.005);
      for (const Joint hand : {Joint::LEFT_HAND, Joint::RIGHT_HAND}) {
        const double after = glm::length(jointPixel(fitted, hand) - jointPixel(truth, hand));
        ck_assert_msg(after < 2.5, "arms %.2f rad out, %.2f off: %s %.1f px from the truth (%.1f before)", hang, off,
                      kJointNames[index(hand)].data(), after,
                      glm::length(jointPixel(start, hand) - jointPixel(truth, hand)));
      }
    }
  }
}
END_TEST

// An arm the tree has raised over the head where it is spread: 92° off, beyond the reach of the
// search's steps. The second sweep's scan round the line of sight finds it; without it the arm
// stays off (31 px).
START_TEST(test_scan_finds_a_limb_far_off) {
  const Pose truth = spreadPose();
  const Pose start = swung(truth, Joint::LEFT_ARM, 1.6f);
  const Observation obs = observeMask(render(truth));
  const int middle = 1;
  LimbFitOptions no_scan;
  no_scan.scan_directions = 0;
  const double hand_before = glm::length(jointPixel(start, Joint::LEFT_HAND) - jointPixel(truth, Joint::LEFT_HAND));
  LimbFit without(body(), camera(), no_scan);
  const Pose local = without.fit(start, Placement{}, obs, middle, 0.005);
  const double hand_local = glm::length(jointPixel(local, Joint::LEFT_HAND) - jointPixel(truth, Joint::LEFT_HAND));
  LimbFit with(body(), camera());
  const Pose scanned = with.fit(start, Placement{}, obs, middle, 0.005);
  const double hand_scanned = glm::length(jointPixel(scanned, Joint::LEFT_HAND) - jointPixel(truth, Joint::LEFT_HAND));
  ck_assert_msg(hand_local > 10.0, "without the scan the hand came to %.1f px (from %.1f)", hand_local, hand_before);
  ck_assert_msg(hand_scanned < 2.0, "with the scan the hand is %.1f px off (%.1f without, %.1f before)", hand_scanned,
                hand_local, hand_before);
}
END_TEST

// The second sweep is for the arms: the legs are not scanned unless asked for
// (LimbFitOptions::scan_legs), each leg's scan costing scan_directions tries.
START_TEST(test_legs_not_scanned) {
  const Pose truth = spreadPose();
  const Observation obs = observeMask(render(truth));
  const int middle = 1;
  LimbFitOptions legs;
  legs.scan_legs = true;
  LimbFit arms_only(body(), camera()), all(body(), camera(), legs);
  LimbFitResult a, b;
  arms_only.fit(truth, Placement{}, obs, middle, 0.005, &a);
  all.fit(truth, Placement{}, obs, middle, 0.005, &b);
  ck_assert_int_eq(b.evaluations - a.evaluations, 2 * legs.scan_directions);
}
END_TEST

// The last frame's fit had the left arm right and the right arm wrong; the tree's pose this
// frame has the left arm far off and the right arm right: each limb is taken from where it fits
// the silhouette better, so the left arm from the last fit, the rest from the tree's pose.
START_TEST(test_carries_the_limbs_that_fit_better) {
  const Pose truth = spreadPose();
  const Pose tree_pose = swung(truth, Joint::LEFT_ARM, 1.6f);
  const Pose last = swung(truth, Joint::RIGHT_ARM, 1.2f);
  const Observation obs = observeMask(render(truth));
  const int middle = 1;
  LimbFit fit(body(), camera());
  int drawn = 0;
  const Pose start = fit.carryLimbs(tree_pose, last, Placement{}, obs, middle, &drawn);
  ck_assert_int_eq(drawn, 5);  // the tree's pose, then each of the four limbs carried
  for (const Joint hand : {Joint::LEFT_HAND, Joint::RIGHT_HAND}) {
    const double off = glm::length(jointPixel(start, hand) - jointPixel(truth, hand));
    ck_assert_msg(off < 0.5, "%s %.1f px off", hand == Joint::LEFT_HAND ? "left hand" : "right hand", off);
  }
  // nothing to gain from a last fit that is the tree's pose: the start is it
  const Pose same = fit.carryLimbs(tree_pose, tree_pose, Placement{}, obs, middle);
  ck_assert_float_lt(glm::length(jointPixel(same, Joint::LEFT_HAND) - jointPixel(tree_pose, Joint::LEFT_HAND)), 1e-3f);
}
END_TEST

// A person 1.5 m to the side of the camera's axis, seen 20° off it: the fit draws the body in
// perspective from where the person is, as treefilter gives the joints, so the pose that cast the
// silhouette is kept. (Drawn as the tree's centred view moved over, it was not: its limbs were
// swung to fit that view's silhouette, which is not the one seen.)
START_TEST(test_fits_a_body_seen_off_the_axis) {
  const Pose truth = spreadPose();
  Pose aside = truth;
  aside.root.x += 1500.0f;
  const Observation obs = observeMask(render(aside));
  // the placement that puts the centred pose's root pixel on the seen one's
  const glm::vec2 centred = camera().project(truth.root), seen = camera().project(aside.root);
  const Placement placement{1.0, seen.x - centred.x, seen.y - centred.y};
  const cv::Size working(camera().intrinsics.width, camera().intrinsics.height);
  const auto observed = [&](const Pose& pose, Joint joint) {
    const ObservedPlacement o = ObservedPlacement::make(camera(), pose.root, placement, working);
    const glm::vec3 p = forwardKinematics(body().skeleton, pose).positions[index(joint)];
    return o.observer.projectCamera(o.toObserved(camera().toCamera(p)));
  };
  LimbFit fit(body(), camera());
  const Pose fitted = fit.fit(truth, placement, obs, 1, 0.005);
  for (const Joint joint : {Joint::LEFT_HAND, Joint::RIGHT_HAND, Joint::LEFT_FOOT, Joint::RIGHT_FOOT}) {
    // the placement reproduces the seen joints...
    ck_assert_float_lt(glm::length(observed(truth, joint) - camera().project(
        forwardKinematics(body().skeleton, aside).positions[index(joint)])), 0.5f);
    // ...and the fit keeps them
    const double off = glm::length(observed(fitted, joint) - observed(truth, joint));
    ck_assert_msg(off < 1.5, "%s moved %.1f px", kJointNames[index(joint)].data(), off);
  }
}
END_TEST

// Arms spread to the sides, the tree's pose 9° off within the image: fitted, the hands come back
// within 1.5 px and keep their depth. A swing in depth shows only as foreshortening, and with
// that swing's prior as wide as the others (LimbFitOptions::depth_prior_sigma 1) the fit drifted
// the hands 33 mm forward or back for a pixel's gain; the move recogniser's features, which are
// 3D, then lost transfigure's spread (docs/benchmarks.md).
START_TEST(test_spread_arms_keep_their_depth) {
  LimbFit fit(body(), camera());
  for (const float out : {1.2f, 1.45f})
    for (const float off : {0.15f, -0.15f}) {
      Pose truth = Pose::rest(body().skeleton);
      truth = swung(truth, Joint::LEFT_ARM, out);
      truth = swung(truth, Joint::RIGHT_ARM, -out);
      const Observation obs = observeMask(render(truth));
      Pose start = swung(truth, Joint::LEFT_ARM, off);
      start = swung(start, Joint::RIGHT_ARM, -off);
      const Pose fitted = fit.fit(start, Placement{}, obs, 1, 0.005);
      const JointTransforms a = forwardKinematics(body().skeleton, fitted);
      const JointTransforms b = forwardKinematics(body().skeleton, truth);
      for (const Joint hand : {Joint::LEFT_HAND, Joint::RIGHT_HAND}) {
        const float depth = camera().toCamera(a.positions[index(hand)]).z - camera().toCamera(b.positions[index(hand)]).z;
        const float px = glm::length(jointPixel(fitted, hand) - jointPixel(truth, hand));
        ck_assert_msg(px < 1.5f && std::fabs(depth) < 10.0f, "arms %.2f rad out, %.2f off: %s %.2f px, %.0f mm in depth", out,
                      off, kJointNames[index(hand)].data(), px, depth);
      }
    }
}
END_TEST

START_TEST(test_rejects_bad_options) {
  LimbFitOptions bad;
  bad.prior_sigma = 0.0;
  ck_assert(!bad.Check());
  LimbFitOptions negative_floor;
  negative_floor.inside_floor = -1.0;
  ck_assert(!negative_floor.Check());
  LimbFitOptions no_depth_prior;
  no_depth_prior.depth_prior_sigma = 0.0;
  ck_assert(!no_depth_prior.Check());
  bool threw = false;
  try {
    LimbFit fit(body(), camera(), bad);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  ck_assert(threw);
}
END_TEST

Suite* limbFitSuite() {
  Suite* s = suite_create("limb_fit");
  TCase* tc = tcase_create("core");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_distance_agrees_with_the_renderer);
  tcase_add_test(tc, test_fits_limbs_the_tree_put_off);
  tcase_add_test(tc, test_keeps_a_pose_that_fits);
  tcase_add_test(tc, test_fits_arms_hanging_by_the_body);
  tcase_add_test(tc, test_scan_finds_a_limb_far_off);
  tcase_add_test(tc, test_legs_not_scanned);
  tcase_add_test(tc, test_carries_the_limbs_that_fit_better);
  tcase_add_test(tc, test_legs_swung_within_the_image);
  tcase_add_test(tc, test_fits_a_body_seen_off_the_axis);
  tcase_add_test(tc, test_rejects_bad_options);
  tcase_add_test(tc, test_spread_arms_keep_their_depth);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(limbFitSuite)
