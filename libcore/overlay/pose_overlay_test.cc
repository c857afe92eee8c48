#include "overlay/pose_overlay.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "check_main.h"
#include "mocap/retarget.h"
#include "overlay/projection_fit.h"
#include "synth/scene.h"
#include "util/data_path.h"

using namespace mocap;

namespace {

const BodyModel& body() {
  static const BodyModel b = loadBodyModel();
  return b;
}

Renderer& renderer() {
  static Renderer r;
  return r;
}

// One frame of the forward jump (CMU 13_32) as mocapsrc renders it, and its truth.
struct Frame {
  Camera camera;
  SceneTruth truth;
  RenderMesh mesh;     // the posed body
  cv::Mat silhouette;  // the body's pixels, rendered like the frame

  // The body's pixels in a frame of `size` seen through the same optics.
  cv::Mat silhouetteAt(cv::Size size) const {
    return renderer().renderSilhouette(mesh, camera.scaled(size.width, size.height));
  }
};

Frame sceneFrame(int width, int height, double time) {
  static SyntheticScene scene(body(), loadMotion(dataPath("motions/cmu/13_32.bvh"), body().skeleton),
                              cv::Mat(), SceneOptions());
  Frame f;
  f.camera = Camera::standard(width, height);
  cv::Mat rgb;
  ck_assert(scene.render(time, 0, f.camera, renderer(), rgb, f.truth));
  PosedBody posed;
  poseBody(body(), f.truth.pose, posed);
  f.mesh.vertices = posed.vertices;
  f.mesh.triangles = body().triangles;
  f.mesh.triangle_parts = body().triangle_parts;
  f.silhouette = renderer().renderSilhouette(f.mesh, f.camera);
  return f;
}

// The truth as the pose meta carries it, its 2D joints mapped to a frame of `size`
// (videoscale's pixel-centre mapping).
CameraFramePose metaPose(const Frame& f, cv::Size size) {
  const float sx = static_cast<float>(size.width) / f.camera.intrinsics.width;
  const float sy = static_cast<float>(size.height) / f.camera.intrinsics.height;
  CameraFramePose pose;
  pose.root = f.truth.root_camera;
  pose.rotations = f.truth.rotations;
  pose.joints_camera = f.truth.joints_camera;
  for (int j = 0; j < kNumJoints; ++j) {
    const glm::vec2 p = f.truth.joints_image[j];
    pose.joints_image[j] = glm::vec2((p.x + 0.5f) * sx - 0.5f, (p.y + 0.5f) * sy - 0.5f);
  }
  return pose;
}

Camera fittedCamera(const CameraFramePose& pose, cv::Size size) {
  const std::vector<glm::vec3> points(pose.joints_camera.begin(), pose.joints_camera.end());
  const std::vector<glm::vec2> pixels(pose.joints_image.begin(), pose.joints_image.end());
  const auto fit = fitProjection(points, pixels, size.width, size.height);
  ck_assert(fit.has_value());
  Camera camera;
  camera.intrinsics = fit->intrinsics;
  return camera;
}

// The patch's opaque-enough pixels as a frame-sized mask.
cv::Mat paintedMask(const OverlayPatch& patch, cv::Size frame, int min_alpha = 1) {
  cv::Mat mask(frame, CV_8U, cv::Scalar(0));
  if (!patch.empty()) mask(patch.rect).setTo(255, patch.alpha >= min_alpha);
  return mask;
}

int xorCount(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat x;
  cv::bitwise_xor(a, b, x);
  return cv::countNonZero(x);
}

}  // namespace

// The world pose that another camera sees as the meta's camera-frame pose puts every joint
// where the meta says, whatever that camera's placement.
START_TEST(test_world_pose_round_trip) {
  const Frame f = sceneFrame(320, 240, 1.0);
  Camera other = f.camera;
  other.placement = CameraPlacement{300.0f, 9000.0f, -15.0f, 700.0f};
  const Pose pose = worldPoseSeenBy(other, f.truth.root_camera, f.truth.rotations);
  const JointTransforms joints = forwardKinematics(body().skeleton, pose);
  for (int j = 0; j < kNumJoints; ++j) {
    const glm::vec3 c = other.toCamera(joints.positions[j]);
    ck_assert_float_eq_tol(glm::length(c - f.truth.joints_camera[j]), 0.0f, 0.1f);
  }
}
END_TEST

// The mesh covers the body's pixels and its joints fall on the 2D joints: at the rendered size,
// and at other sizes from the rescaled 2D joints alone.
START_TEST(test_mesh_lines_up_with_the_body) {
  const Frame f = sceneFrame(640, 480, 1.2);
  PoseOverlay overlay;
  OverlayOptions options;  // mesh
  for (const cv::Size& size : {cv::Size(640, 480), cv::Size(320, 240), cv::Size(213, 160)}) {
    const CameraFramePose pose = metaPose(f, size);
    const Camera camera = fittedCamera(pose, size);
    const OverlayPatch patch = overlay.draw(&renderer(), &body(), camera, pose, cv::Mat(), options);
    ck_assert(!patch.empty());
    ck_assert_msg(overlay.jointErrorPx() < 0.02, "joint error %.4f px at %dx%d",
                  overlay.jointErrorPx(), size.width, size.height);
    const cv::Mat truth = f.silhouetteAt(size);
    const cv::Mat drawn = paintedMask(patch, size);
    const int body_pixels = cv::countNonZero(truth);
    // Edge pixels may differ (the patch is rasterised with a camera fitted in floats).
    cv::Mat edge;
    cv::morphologyEx(truth, edge, cv::MORPH_GRADIENT, cv::Mat());
    cv::Mat off;
    cv::bitwise_xor(drawn, truth, off);
    off.setTo(0, edge);
    ck_assert_msg(cv::countNonZero(off) == 0, "%d of %d pixels differ away from the outline at %dx%d",
                  cv::countNonZero(off), body_pixels, size.width, size.height);
    ck_assert_int_le(xorCount(drawn, truth), body_pixels / 500);
    // the patch is just around the body
    const cv::Rect box = cv::boundingRect(truth);
    ck_assert((patch.rect & box) == box);
    ck_assert(patch.rect.width <= box.width + 6 && patch.rect.height <= box.height + 6);
    // as opaque as asked inside, more so on the outline
    const int fill = static_cast<int>(std::lround(options.alpha * 255));
    ck_assert_int_gt(cv::countNonZero(patch.alpha == fill), body_pixels / 2);
    ck_assert_int_gt(*std::max_element(patch.alpha.begin<std::uint8_t>(),
                                       patch.alpha.end<std::uint8_t>()), fill);
  }
}
END_TEST

// Bones and dots: every joint's pixel is painted opaquely, and nothing far from the body is.
START_TEST(test_skeleton_at_the_joints) {
  const cv::Size size(320, 240);
  const Frame f = sceneFrame(size.width, size.height, 0.8);
  const CameraFramePose pose = metaPose(f, size);
  OverlayOptions options;
  options.mesh = false;
  options.skeleton = true;
  PoseOverlay overlay;
  // without a body model or a renderer: the skeleton needs neither
  const OverlayPatch patch = overlay.draw(nullptr, nullptr, fittedCamera(pose, size), pose,
                                          cv::Mat(), options);
  ck_assert(!patch.empty());
  ck_assert(overlay.jointErrorPx() < 0.0);
  const cv::Mat drawn = paintedMask(patch, size, 255);
  for (int j = 0; j < kNumJoints; ++j) {
    const cv::Point p(static_cast<int>(std::lround(pose.joints_image[j].x)),
                      static_cast<int>(std::lround(pose.joints_image[j].y)));
    ck_assert_msg(drawn.at<std::uint8_t>(p) == 255, "joint %d at (%d, %d) is not painted", j, p.x,
                  p.y);
  }
  cv::Mat near;
  cv::dilate(f.silhouette, near, cv::Mat(), cv::Point(-1, -1), 4);
  cv::Mat stray = paintedMask(patch, size);
  stray.setTo(0, near);
  ck_assert_int_eq(cv::countNonZero(stray), 0);
}
END_TEST

// A hidden part's bones are drawn grey and dashed, not in the side's colour.
START_TEST(test_occluded_parts_look_different) {
  const cv::Size size(640, 480);
  const Frame f = sceneFrame(size.width, size.height, 0.8);
  CameraFramePose pose = metaPose(f, size);
  OverlayOptions options;
  options.mesh = false;
  options.skeleton = true;
  PoseOverlay overlay;
  const Camera camera = fittedCamera(pose, size);
  const int forearm = index(Joint::LEFT_FORE_ARM), hand = index(Joint::LEFT_HAND);
  const glm::vec2 mid = 0.5f * (pose.joints_image[forearm] + pose.joints_image[hand]);
  auto colourAt = [&](const OverlayPatch& patch) {
    const cv::Point p(static_cast<int>(std::lround(mid.x)) - patch.rect.x,
                      static_cast<int>(std::lround(mid.y)) - patch.rect.y);
    return patch.bgr.at<cv::Vec3b>(p);
  };
  const cv::Vec3b visible = colourAt(overlay.draw(nullptr, nullptr, camera, pose, cv::Mat(), options));
  ck_assert(visible == cv::Vec3b(OverlayColours::kLeft[0], OverlayColours::kLeft[1],
                                 OverlayColours::kLeft[2]));
  pose.occluded_parts = 1u << index(BodyPart::LEFT_LOWER_ARM);
  const OverlayPatch hidden = overlay.draw(nullptr, nullptr, camera, pose, cv::Mat(), options);
  const cv::Vec3b grey = colourAt(hidden);
  ck_assert(grey != visible);
  // along the bone: some pixels grey (the dashes), some not painted (the gaps)
  int dashes = 0, gaps = 0;
  const glm::vec2 a = pose.joints_image[forearm], b = pose.joints_image[hand];
  for (float s = 0.2f; s <= 0.8f; s += 0.01f) {
    const glm::vec2 q = a + s * (b - a);
    const cv::Point p(static_cast<int>(std::lround(q.x)) - hidden.rect.x,
                      static_cast<int>(std::lround(q.y)) - hidden.rect.y);
    const std::uint8_t alpha = hidden.alpha.at<std::uint8_t>(p);
    if (alpha == 255 && hidden.bgr.at<cv::Vec3b>(p)[1] == OverlayColours::kOccluded[1]) ++dashes;
    if (alpha == 0) ++gaps;
  }
  ck_assert_msg(dashes > 5 && gaps > 5, "dashes %d, gaps %d", dashes, gaps);
}
END_TEST

// Observed against model: each pixel in its colour. The observation is the model's silhouette
// moved 8 px right, at half the resolution.
START_TEST(test_silhouette_colours) {
  const cv::Size size(320, 240);
  const Frame f = sceneFrame(size.width, size.height, 1.0);
  const CameraFramePose pose = metaPose(f, size);
  cv::Mat shifted(size, CV_8U, cv::Scalar(0));
  f.silhouette(cv::Rect(0, 0, size.width - 8, size.height))
      .copyTo(shifted(cv::Rect(8, 0, size.width - 8, size.height)));
  cv::Mat observed;
  cv::resize(shifted, observed, cv::Size(160, 120), 0, 0, cv::INTER_NEAREST);
  cv::Mat observed_full;
  cv::resize(observed, observed_full, size, 0, 0, cv::INTER_NEAREST);

  OverlayOptions options;
  options.mesh = false;
  options.silhouette = true;
  options.alpha = 1.0f;
  PoseOverlay overlay;
  const OverlayPatch patch =
      overlay.draw(&renderer(), &body(), fittedCamera(pose, size), pose, observed, options);
  int counts[3] = {0, 0, 0}, wrong = 0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const bool mod = f.silhouette.at<std::uint8_t>(y, x) != 0;
      const bool obs = observed_full.at<std::uint8_t>(y, x) != 0;
      const cv::Point p(x - patch.rect.x, y - patch.rect.y);
      const bool inside = patch.rect.contains(cv::Point(x, y));
      const int alpha = inside ? patch.alpha.at<std::uint8_t>(p) : 0;
      if (!mod && !obs) {
        wrong += alpha != 0;
        continue;
      }
      // the model's outline may be a pixel off (rendered at the patch, not the frame)
      cv::Scalar expected = mod && obs ? OverlayColours::kAgree
                            : obs      ? OverlayColours::kObservedOnly
                                       : OverlayColours::kModelOnly;
      const cv::Vec3b c = inside ? patch.bgr.at<cv::Vec3b>(p) : cv::Vec3b();
      const bool right = alpha == 255 && c == cv::Vec3b(expected[0], expected[1], expected[2]);
      if (right) ++counts[mod && obs ? 0 : obs ? 1 : 2];
      else ++wrong;
    }
  ck_assert_msg(counts[0] > 500 && counts[1] > 100 && counts[2] > 100, "%d %d %d", counts[0],
                counts[1], counts[2]);
  ck_assert_msg(wrong <= (counts[0] + counts[1] + counts[2]) / 100, "%d wrong pixels", wrong);

  // mesh and silhouette together: the mesh where the model is, observed-only in its colour
  options.mesh = true;
  const OverlayPatch both =
      overlay.draw(&renderer(), &body(), fittedCamera(pose, size), pose, observed, options);
  ck_assert(both.rect == patch.rect);
  const cv::Mat drawn = paintedMask(both, size);
  cv::Mat either;
  cv::bitwise_or(f.silhouette, observed_full, either);
  ck_assert_int_le(xorCount(drawn, either), cv::countNonZero(either) / 100);
}
END_TEST

START_TEST(test_nothing_to_draw) {
  const cv::Size size(160, 120);
  const Frame f = sceneFrame(size.width, size.height, 1.0);
  const CameraFramePose pose = metaPose(f, size);
  OverlayOptions options;
  options.mesh = false;
  PoseOverlay overlay;
  ck_assert(overlay.draw(&renderer(), &body(), fittedCamera(pose, size), pose, cv::Mat(), options)
                .empty());
  // the mesh without a body model: nothing either
  options.mesh = true;
  ck_assert(overlay.draw(&renderer(), nullptr, fittedCamera(pose, size), pose, cv::Mat(), options)
                .empty());
  // a body entirely outside the frame
  CameraFramePose away = pose;
  away.root.x += 20000.0f;
  for (glm::vec3& j : away.joints_camera) j.x += 20000.0f;
  ck_assert(overlay.draw(&renderer(), &body(), fittedCamera(pose, size), away, cv::Mat(), options)
                .empty());
  // bad input
  options.alpha = 2.0f;
  bool threw = false;
  try {
    overlay.draw(&renderer(), &body(), fittedCamera(pose, size), pose, cv::Mat(), options);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  ck_assert(threw);
}
END_TEST

START_TEST(test_status_panel) {
  const std::vector<StatusLine> lines = {{"tracking  confidence 0.87", cv::Scalar(0, 255, 0)},
                                         {"gesture: crouch", cv::Scalar(255, 255, 255)}};
  for (const cv::Size& size : {cv::Size(640, 480), cv::Size(320, 240), cv::Size(160, 120),
                               cv::Size(1920, 1080), cv::Size(17, 16)}) {
    const OverlayPatch panel = drawStatusPanel(lines, size);
    ck_assert(!panel.empty());
    ck_assert((panel.rect & cv::Rect(cv::Point(0, 0), size)) == panel.rect);
    ck_assert(panel.rect.x < size.width / 20 + 2 && panel.rect.y < size.height / 20 + 2);
    ck_assert(panel.rect.height <= std::max(size.height / 4, 40));
    if (size.height >= 120)
      ck_assert_msg(cv::countNonZero(panel.alpha == 255) > 20, "%dx%d: %d text pixels",
                    size.width, size.height, cv::countNonZero(panel.alpha == 255));
  }
  // at 640x480 the text is about 12 px high and the panel within the top-left quarter
  const OverlayPatch panel = drawStatusPanel({{"lost", cv::Scalar(0, 0, 255)}}, cv::Size(640, 480));
  ck_assert(panel.rect.br().x < 320 && panel.rect.br().y < 120);
  ck_assert(drawStatusPanel({}, cv::Size(640, 480)).empty());
}
END_TEST

Suite* poseOverlaySuite() {
  Suite* s = suite_create("pose_overlay");
  TCase* tc = tcase_create("draw");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_world_pose_round_trip);
  tcase_add_test(tc, test_mesh_lines_up_with_the_body);
  tcase_add_test(tc, test_skeleton_at_the_joints);
  tcase_add_test(tc, test_occluded_parts_look_different);
  tcase_add_test(tc, test_silhouette_colours);
  tcase_add_test(tc, test_nothing_to_draw);
  tcase_add_test(tc, test_status_panel);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(poseOverlaySuite)
