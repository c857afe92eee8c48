#include "synth/scene.h"

#include <cmath>

#include <glm/gtc/quaternion.hpp>
#include <opencv2/imgproc.hpp>

#include "check_main.h"
#include "mocap/retarget.h"
#include "util/data_path.h"

using namespace mocap;

namespace {

// One body and one motion for all the tests (loading them is the slow part).
const BodyModel& body() {
  static const BodyModel b = loadBodyModel();
  return b;
}

const Motion& jumpingJacks() {
  static const Motion m = loadMotion(dataPath("motions/cmu/13_29.bvh"), body().skeleton);
  return m;
}

Motion stillMotion(const Pose& pose) {
  Motion m;
  m.name = "still";
  m.frame_time = 1.0 / 30;
  m.poses = {pose, pose};
  return m;
}

int silhouetteHeight(const cv::Mat& mask) {
  int top = -1, bottom = -1;
  for (int y = 0; y < mask.rows; ++y)
    if (cv::countNonZero(mask.row(y)) > 0) {
      if (top < 0) top = y;
      bottom = y;
    }
  return top < 0 ? 0 : bottom - top + 1;
}

}  // namespace

// The rest pose stands 170 cm tall: seen from far away (so that the body's own depth does not
// matter) by a level camera at half its height, it is f·H/Z pixels tall.
START_TEST(test_standing_height_matches_focal_length_and_distance) {
  Renderer renderer;
  RenderMesh mesh;
  mesh.vertices = body().vertices;
  mesh.triangles = body().triangles;
  mesh.triangle_parts = body().triangle_parts;
  const float height_mm = body().measured_height_mm;
  for (float distance : {20000.0f, 40000.0f}) {
    Camera camera = Camera::standard(320, 240);
    camera.intrinsics.fx = camera.intrinsics.fy = 1800.0f;
    camera.placement = CameraPlacement{height_mm / 2, distance, 0.0f, 0.0f};
    const int pixels = silhouetteHeight(renderer.renderSilhouette(mesh, camera));
    const double expected = 1800.0 * height_mm / distance;
    ck_assert_msg(std::fabs(pixels - expected) <= 2.0, "at %.0f m: %d px, f*H/Z = %.1f px",
                  distance / 1000, pixels, expected);
  }
  // The default camera frames the standing adult at about 145 px, feet and head well inside.
  const Camera standard = Camera::standard(320, 240);
  const cv::Mat mask = renderer.renderSilhouette(mesh, standard);
  const int pixels = silhouetteHeight(mask);
  ck_assert_msg(pixels >= 140 && pixels <= 156, "default camera: %d px", pixels);
  cv::Rect box = cv::boundingRect(mask);
  ck_assert(box.y >= 20 && box.y + box.height <= 240 - 10);
}
END_TEST

// An arm raised to the side shows as that arm in the part-ID image, where its joints project.
START_TEST(test_part_ids_label_a_raised_arm) {
  Pose pose = Pose::rest(body().skeleton);
  // the right arm (at -x) swung up and out about the forward axis
  pose.rotations[index(Joint::RIGHT_ARM)] =
      glm::angleAxis(glm::radians(-80.0f), glm::vec3(0, 0, 1));
  SyntheticScene scene(body(), stillMotion(pose), cv::Mat(), SceneOptions{});
  Renderer renderer;
  const Camera camera = Camera::standard(640, 480);
  cv::Mat rgb;
  SceneTruth truth;
  ck_assert(scene.render(0.0, 0, camera, renderer, rgb, truth));

  RenderMesh mesh;
  PosedBody posed;
  poseBody(body(), pose, posed);
  mesh.vertices = posed.vertices;
  mesh.triangles = body().triangles;
  mesh.triangle_parts = body().triangle_parts;
  const cv::Mat ids = renderer.renderPartIds(mesh, camera);
  // halfway between elbow and wrist lies the forearm
  const glm::vec2 elbow = truth.joints_image[index(Joint::RIGHT_FORE_ARM)];
  const glm::vec2 wrist = truth.joints_image[index(Joint::RIGHT_HAND)];
  const glm::vec2 mid = 0.5f * (elbow + wrist);
  const int label = ids.at<uchar>(static_cast<int>(std::lround(mid.y)), static_cast<int>(std::lround(mid.x)));
  ck_assert_msg(label == partIdValue(BodyPart::RIGHT_LOWER_ARM), "label %d at (%.0f, %.0f)", label,
                mid.x, mid.y);
  // the raised forearm is above the shoulder
  ck_assert(wrist.y < truth.joints_image[index(Joint::RIGHT_ARM)].y);
  // and it is on the image's left (the body faces the camera; its right is at -x)
  ck_assert(wrist.x < truth.joints_image[index(Joint::HIPS)].x);
  ck_assert(truth.part_visible[index(BodyPart::RIGHT_LOWER_ARM)]);
}
END_TEST

START_TEST(test_truth_is_consistent) {
  SceneOptions options;
  SyntheticScene scene(body(), jumpingJacks(), cv::Mat(), options);
  Renderer renderer;
  const Camera camera = Camera::standard(320, 240);
  cv::Mat rgb;
  SceneTruth truth;
  ck_assert(scene.render(2.0, 60, camera, renderer, rgb, truth));
  ck_assert_int_eq(rgb.cols, 320);
  ck_assert_int_eq(rgb.type(), CV_8UC3);
  for (int j = 0; j < kNumJoints; ++j) {
    const glm::vec2 p = camera.projectCamera(truth.joints_camera[j]);
    ck_assert(glm::length(p - truth.joints_image[j]) < 1e-3f);
    ck_assert(glm::length(camera.toCamera(truth.world.positions[j]) - truth.joints_camera[j]) < 1e-2f);
  }
  // the person stands about `distance` in front of the camera, the head above the hips
  ck_assert(std::fabs(truth.root_camera.z - camera.placement.distance) < 600.0f);
  ck_assert(truth.joints_image[index(Joint::HEAD)].y < truth.joints_image[index(Joint::HIPS)].y);
  // the root's rotation in the camera frame is the camera's rotation times the world one
  const glm::quat cam = glm::quat_cast(glm::mat3(camera.camFromWorld()));
  const glm::quat expected = cam * truth.pose.rotations[0];
  ck_assert(std::fabs(std::fabs(glm::dot(expected, truth.rotations[0])) - 1.0f) < 1e-4f);
  // a front view: everything visible but maybe a hand or foot
  int visible = 0;
  for (bool v : truth.part_visible) visible += v;
  ck_assert_int_ge(visible, 12);
  // the body is drawn where its joints are
  const glm::vec2 hips = truth.joints_image[index(Joint::HIPS)];
  const cv::Vec3b pixel = rgb.at<cv::Vec3b>(static_cast<int>(hips.y), static_cast<int>(hips.x));
  ck_assert_msg(pixel != cv::Vec3b(128, 128, 128), "background at the hips");
}
END_TEST

START_TEST(test_deterministic_for_a_seed) {
  SceneOptions options;
  options.sensor_noise = 4.0f;
  options.clothing_jitter = 20.0f;
  options.lighting = 0.2f;
  options.seed = 7;
  SyntheticScene a(body(), jumpingJacks(), cv::Mat(), options);
  SyntheticScene b(body(), jumpingJacks(), cv::Mat(), options);
  options.seed = 8;
  SyntheticScene c(body(), jumpingJacks(), cv::Mat(), options);
  Renderer renderer;
  const Camera camera = Camera::standard(160, 120);
  cv::Mat ra, rb, rc;
  SceneTruth t;
  ck_assert(a.render(1.5, 45, camera, renderer, ra, t));
  ck_assert(b.render(1.5, 45, camera, renderer, rb, t));
  ck_assert(c.render(1.5, 45, camera, renderer, rc, t));
  ck_assert_int_eq(cv::norm(ra, rb, cv::NORM_INF), 0);
  ck_assert(cv::norm(ra, rc, cv::NORM_L1) > 0);
}
END_TEST

START_TEST(test_noise_and_lighting) {
  const Pose rest = Pose::rest(body().skeleton);
  const cv::Mat grey(60, 80, CV_8UC3, cv::Scalar(100, 100, 100));
  Renderer renderer;
  const Camera camera = Camera::standard(320, 240);
  cv::Mat rgb;
  SceneTruth t;

  SceneOptions noisy;
  noisy.sensor_noise = 5.0f;
  SyntheticScene scene(body(), stillMotion(rest), grey, noisy);
  ck_assert(scene.render(0.0, 3, camera, renderer, rgb, t));
  cv::Scalar mean, stddev;
  cv::meanStdDev(rgb(cv::Rect(0, 0, 60, 60)), mean, stddev);  // a corner of background
  ck_assert_msg(std::fabs(stddev[0] - 5.0) < 0.6 && std::fabs(mean[0] - 100.0) < 1.0,
                "noise sd %.2f mean %.2f", stddev[0], mean[0]);

  SceneOptions lit;
  lit.lighting = 0.3f;
  lit.loop = true;
  SyntheticScene lamp(body(), stillMotion(rest), grey, lit);
  double lo = 1e9, hi = 0;
  for (int i = 0; i < 40; ++i) {
    ck_assert(lamp.render(i * 0.5, i, camera, renderer, rgb, t));
    const double m = cv::mean(rgb(cv::Rect(0, 0, 60, 60)))[0];
    lo = std::min(lo, m);
    hi = std::max(hi, m);
  }
  ck_assert_msg(hi / lo > 1.3 && hi / lo < 2.0, "brightness %.1f .. %.1f", lo, hi);
}
END_TEST

START_TEST(test_clothing_jitter_moves_the_outline) {
  const Pose rest = Pose::rest(body().skeleton);
  Renderer renderer;
  const Camera camera = Camera::standard(320, 240);
  RenderMesh mesh;
  SceneOptions options;
  options.clothing_jitter = 30.0f;
  options.loop = true;
  SyntheticScene scene(body(), stillMotion(rest), cv::Mat(), options);
  cv::Mat a, b;
  SceneTruth t;
  ck_assert(scene.render(0.0, 0, camera, renderer, a, t));
  ck_assert(scene.render(0.3, 9, camera, renderer, b, t));
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, diff, cv::COLOR_RGB2GRAY);
  const int changed = cv::countNonZero(diff > 20);
  ck_assert_msg(changed > 100, "only %d pixels changed", changed);
}
END_TEST

START_TEST(test_ends_with_the_clip_unless_looping) {
  const Motion& m = jumpingJacks();
  Renderer renderer;
  const Camera camera = Camera::standard(80, 60);
  cv::Mat rgb;
  SceneTruth t;
  SceneOptions once;
  once.speed = 2.0;
  SyntheticScene a(body(), m, cv::Mat(), once);
  ck_assert(std::fabs(a.duration() - m.duration() / 2.0) < 1e-9);
  ck_assert(a.render(a.duration() - 0.01, 0, camera, renderer, rgb, t));
  ck_assert(!a.render(a.duration() + 0.1, 1, camera, renderer, rgb, t));
  SceneOptions loop;
  loop.loop = true;
  SyntheticScene b(body(), m, cv::Mat(), loop);
  ck_assert(std::isinf(b.duration()));
  ck_assert(b.render(m.duration() * 2.5, 2, camera, renderer, rgb, t));
  ck_assert(std::fabs(t.motion_time - m.duration() * 2.5) < 1e-9);
  // a lead-in of empty background, then the clip from its start
  SceneOptions late;
  late.lead_in = 1.0;
  SyntheticScene c(body(), m, cv::Mat(), late);
  ck_assert(std::fabs(c.duration() - (1.0 + m.duration())) < 1e-9);
  ck_assert(c.render(0.5, 3, camera, renderer, rgb, t));
  ck_assert(!t.present);
  ck_assert_int_eq(cv::countNonZero(rgb.reshape(1) != 128), 0);
  ck_assert(c.render(1.25, 4, camera, renderer, rgb, t));
  ck_assert(t.present && std::fabs(t.motion_time - 0.25) < 1e-9);
}
END_TEST

START_TEST(test_bad_options) {
  SceneOptions bad;
  bad.speed = 0.0;
  bool thrown = false;
  try {
    SyntheticScene s(body(), jumpingJacks(), cv::Mat(), bad);
  } catch (const std::invalid_argument&) {
    thrown = true;
  }
  ck_assert(thrown);
  thrown = false;
  try {
    SyntheticScene s(body(), Motion(), cv::Mat(), SceneOptions{});
  } catch (const std::invalid_argument&) {
    thrown = true;
  }
  ck_assert(thrown);
}
END_TEST

static Suite* scene_suite(void) {
  Suite* s = suite_create("scene");
  TCase* tc = tcase_create("render");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_standing_height_matches_focal_length_and_distance);
  tcase_add_test(tc, test_part_ids_label_a_raised_arm);
  tcase_add_test(tc, test_truth_is_consistent);
  tcase_add_test(tc, test_deterministic_for_a_seed);
  tcase_add_test(tc, test_noise_and_lighting);
  tcase_add_test(tc, test_clothing_jitter_moves_the_outline);
  tcase_add_test(tc, test_ends_with_the_clip_unless_looping);
  tcase_add_test(tc, test_bad_options);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(scene_suite)
