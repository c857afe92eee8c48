#include "render/camera.h"

#include <cmath>
#include <initializer_list>

#include "check_main.h"

using namespace mocap;

namespace {

bool near(float a, float b, float tol) { return std::fabs(a - b) <= tol; }

Camera levelCamera() {
  Camera camera;
  camera.placement.tilt = 0.0f;
  return camera;
}

}  // namespace

START_TEST(test_defaults_are_the_documented_ones) {
  const Camera camera;
  ck_assert(camera.Check());
  ck_assert_int_eq(camera.intrinsics.width, 320);
  ck_assert_int_eq(camera.intrinsics.height, 240);
  ck_assert_float_eq(camera.intrinsics.fx, 300.0f);
  ck_assert_float_eq(camera.intrinsics.fy, 300.0f);
  ck_assert_float_eq(camera.intrinsics.cx, 159.5f);
  ck_assert_float_eq(camera.intrinsics.cy, 119.5f);
  ck_assert_float_eq(camera.placement.height, 1200.0f);
  ck_assert_float_eq(camera.placement.distance, 3500.0f);
  ck_assert_float_eq(camera.placement.tilt, 2.0f);
  ck_assert_float_eq(camera.placement.lateral, 0.0f);
}
END_TEST

// The frame: a rigid, right-handed transform putting the camera centre at the origin, with x
// along world +x, y down and z towards the person.
START_TEST(test_cam_from_world_is_the_documented_frame) {
  for (const float tilt : {0.0f, 2.0f, 25.0f, -10.0f}) {
    Camera camera;
    camera.placement.tilt = tilt;
    camera.placement.lateral = 150.0f;
    const glm::mat4 m = camera.camFromWorld();
    const glm::mat3 r(m);
    ck_assert(near(glm::determinant(r), 1.0f, 1e-5f));
    const glm::mat3 rrt = r * glm::transpose(r);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) ck_assert(near(rrt[i][j], i == j ? 1.0f : 0.0f, 1e-5f));
    ck_assert(glm::length(camera.toCamera(camera.centre())) < 1e-3f);
    const glm::vec3 x = camera.toCamera(camera.centre() + glm::vec3(100, 0, 0));
    ck_assert(near(x.x, 100.0f, 1e-3f) && near(x.y, 0.0f, 1e-3f) && near(x.z, 0.0f, 1e-3f));
    // Straight ahead and down by the tilt is the optical axis.
    const float t = glm::radians(tilt);
    const glm::vec3 ahead = camera.toCamera(camera.centre() +
                                            1000.0f * glm::vec3(0, -std::sin(t), -std::cos(t)));
    ck_assert(near(ahead.x, 0.0f, 1e-3f) && near(ahead.y, 0.0f, 1e-3f) &&
              near(ahead.z, 1000.0f, 1e-3f));
  }
  const Camera level = levelCamera();
  // World up is image up (camera y down); the person's left (+x) is on the image's right.
  const glm::vec3 origin = level.toCamera(glm::vec3(0));
  ck_assert(near(origin.x, 0, 1e-3f) && near(origin.y, 1200, 1e-3f) && near(origin.z, 3500, 1e-3f));
  const glm::vec2 head = level.project(glm::vec3(0, 1700, 0));
  const glm::vec2 feet = level.project(glm::vec3(0, 0, 0));
  const glm::vec2 left_hand = level.project(glm::vec3(700, 1400, 0));
  ck_assert(head.y < level.intrinsics.cy && feet.y > level.intrinsics.cy);
  ck_assert(left_hand.x > level.intrinsics.cx);
}
END_TEST

START_TEST(test_project_is_the_pinhole_equation) {
  Camera camera = levelCamera();
  camera.intrinsics.fx = 310.0f;
  camera.intrinsics.fy = 290.0f;
  camera.intrinsics.cx = 150.25f;
  camera.intrinsics.cy = 110.75f;
  // At the camera's height, straight ahead: the principal point.
  const glm::vec2 centre = camera.project(glm::vec3(0, 1200, 0));
  ck_assert(near(centre.x, 150.25f, 1e-4f) && near(centre.y, 110.75f, 1e-4f));
  // 350 mm right and 700 mm down at 3500 mm depth: (fx/10, fy/5) from the principal point.
  const glm::vec2 p = camera.project(glm::vec3(350, 500, 0));
  ck_assert(near(p.x, 150.25f + 31.0f, 1e-3f) && near(p.y, 110.75f + 58.0f, 1e-3f));
  // Depth halves: offsets double.
  const glm::vec2 q = camera.project(glm::vec3(350, 500, 1750));
  ck_assert(near(q.x, 150.25f + 62.0f, 1e-3f) && near(q.y, 110.75f + 116.0f, 1e-3f));
}
END_TEST

// The documented framing: a 1700 mm adult ≈ 145 px tall (f·H/Z = 145.7), with raised
// fingertips (2200 mm) and the toes (200 mm forward) about 22 px inside the image.
START_TEST(test_default_framing) {
  const Camera camera;
  const float head = camera.project(glm::vec3(0, 1700, 0)).y;
  const float soles = camera.project(glm::vec3(0, 0, 0)).y;
  const float f_h_over_z = 300.0f * 1700.0f / 3500.0f;
  ck_assert_msg(near(soles - head, f_h_over_z, 1.0f), "standing adult %.2f px, f·H/Z %.2f",
                soles - head, f_h_over_z);
  const float fingertips = camera.project(glm::vec3(0, 2200, 0)).y;
  const float toes = camera.project(glm::vec3(0, 0, 200)).y;
  ck_assert_msg(fingertips > 20.0f && toes < 240.0f - 20.0f, "fingertips %.1f toes %.1f",
                fingertips, toes);
  ck_assert(near(fingertips, 239.0f - toes, 2.0f));  // balanced
  // Arms out to the sides (±900 mm) are well inside horizontally.
  ck_assert(camera.project(glm::vec3(900, 1400, 0)).x < 300.0f);
  ck_assert(camera.project(glm::vec3(-900, 1400, 0)).x > 20.0f);
}
END_TEST

START_TEST(test_scaling_to_other_resolutions) {
  Camera camera;
  camera.intrinsics.cx = 150.25f;
  const Camera big = camera.scaled(640, 480);
  ck_assert(big.Check());
  ck_assert_float_eq(big.intrinsics.fx, 600.0f);
  ck_assert_float_eq(big.intrinsics.fy, 600.0f);
  ck_assert_float_eq(big.intrinsics.cx, 301.0f);  // (150.25 + 0.5)·2 − 0.5
  ck_assert_float_eq(big.intrinsics.cy, 239.5f);
  ck_assert_float_eq(Camera::standard(640, 480).intrinsics.cx, 319.5f);
  ck_assert_float_eq(Camera::standard(80, 60).intrinsics.fx, 75.0f);
  ck_assert_float_eq(Camera::standard(80, 60).intrinsics.cy, 29.5f);
  // Every point lands where the pixel-centre convention says: u' = (u + ½)·2 − ½.
  const Camera small = camera.scaled(80, 60);
  for (const glm::vec3 w : {glm::vec3(0, 1700, 0), glm::vec3(-400, 300, 200), glm::vec3(800, 0, -300)}) {
    const glm::vec2 u = camera.project(w), u2 = big.project(w), u4 = small.project(w);
    ck_assert(near(u2.x, (u.x + 0.5f) * 2.0f - 0.5f, 1e-3f));
    ck_assert(near(u2.y, (u.y + 0.5f) * 2.0f - 0.5f, 1e-3f));
    ck_assert(near(u4.x, (u.x + 0.5f) / 4.0f - 0.5f, 1e-3f));
    ck_assert(near(u4.y, (u.y + 0.5f) / 4.0f - 0.5f, 1e-3f));
  }
  // The placement does not change.
  ck_assert_float_eq(big.placement.distance, camera.placement.distance);
}
END_TEST

START_TEST(test_check_rejects_bad_parameters) {
  ck_assert(Camera().Check());
  auto bad = [](auto change) {
    Camera camera;
    change(camera);
    return !camera.Check();
  };
  ck_assert(bad([](Camera& c) { c.intrinsics.width = 0; }));
  ck_assert(bad([](Camera& c) { c.intrinsics.height = -5; }));
  ck_assert(bad([](Camera& c) { c.intrinsics.width = PinholeIntrinsics::kMaxSide + 1; }));
  ck_assert(bad([](Camera& c) { c.intrinsics.fx = 0.0f; }));
  ck_assert(bad([](Camera& c) { c.intrinsics.fy = -300.0f; }));
  ck_assert(bad([](Camera& c) { c.intrinsics.cx = NAN; }));
  ck_assert(bad([](Camera& c) { c.intrinsics.fy = INFINITY; }));
  ck_assert(bad([](Camera& c) { c.placement.distance = 0.0f; }));
  ck_assert(bad([](Camera& c) { c.placement.tilt = 90.0f; }));
  ck_assert(bad([](Camera& c) { c.placement.height = NAN; }));
  ck_assert(bad([](Camera& c) { c.placement.lateral = INFINITY; }));
  ck_assert(!Camera().scaled(0, 240).Check());
}
END_TEST

static Suite* camera_suite(void) {
  Suite* s = suite_create("camera");
  TCase* tc = tcase_create("pinhole");
  tcase_add_test(tc, test_defaults_are_the_documented_ones);
  tcase_add_test(tc, test_cam_from_world_is_the_documented_frame);
  tcase_add_test(tc, test_project_is_the_pinhole_equation);
  tcase_add_test(tc, test_default_framing);
  tcase_add_test(tc, test_scaling_to_other_resolutions);
  tcase_add_test(tc, test_check_rejects_bad_parameters);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(camera_suite)
