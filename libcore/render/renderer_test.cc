#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "check_main.h"
#include "render/synthetic_figure.h"

using namespace mocap;
namespace syn = mocap::synthetic;

namespace {

// The world point at pixel (u, v) and camera depth `depth`: the inverse of Camera::project.
glm::vec3 unproject(const Camera& camera, float u, float v, float depth) {
  const PinholeIntrinsics& k = camera.intrinsics;
  const glm::vec3 cam((u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth);
  return glm::vec3(glm::inverse(camera.camFromWorld()) * glm::vec4(cam, 1.0f));
}

// A rectangle facing the camera whose corners project to (u0, v0) and (u1, v1).
RenderMesh imageRectangle(const Camera& camera, float u0, float v0, float u1, float v1,
                          float depth, BodyPart part) {
  RenderMesh mesh;
  mesh.vertices = {unproject(camera, u0, v0, depth), unproject(camera, u1, v0, depth),
                   unproject(camera, u1, v1, depth), unproject(camera, u0, v1, depth)};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.triangle_parts = {part, part};
  return mesh;
}

void append(RenderMesh& to, const RenderMesh& from) {
  const auto offset = static_cast<std::uint32_t>(to.vertices.size());
  to.vertices.insert(to.vertices.end(), from.vertices.begin(), from.vertices.end());
  for (auto t : from.triangles) to.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  to.triangle_parts.insert(to.triangle_parts.end(), from.triangle_parts.begin(),
                           from.triangle_parts.end());
}

int differingPixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::countNonZero(diff.reshape(1));
}

struct Extent {
  float top = 1e9f, bottom = -1e9f, left = 1e9f, right = -1e9f;
};

// Row and column range of the non-zero pixels.
Extent imageExtent(const cv::Mat& mask) {
  Extent e;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (mask.at<std::uint8_t>(y, x)) {
        e.top = std::min(e.top, float(y));
        e.bottom = std::max(e.bottom, float(y));
        e.left = std::min(e.left, float(x));
        e.right = std::max(e.right, float(x));
      }
  return e;
}

// The bounding box of the projected vertices: the union of the projected triangles has exactly
// this box, so the silhouette's pixels must fill it to within the pixel rounding.
Extent projectedExtent(const RenderMesh& mesh, const Camera& camera) {
  Extent e;
  for (const glm::vec3& v : mesh.vertices) {
    const glm::vec2 p = camera.project(v);
    e.top = std::min(e.top, p.y);
    e.bottom = std::max(e.bottom, p.y);
    e.left = std::min(e.left, p.x);
    e.right = std::max(e.right, p.x);
  }
  return e;
}

// The drawn pixels never reach beyond the projected extent (a pixel is drawn only when its
// centre is inside), and fill it to within `slack` pixels (thin slivers at a tip may cover no
// pixel centre).
bool extentMatches(const Extent& drawn, const Extent& projected, float slack) {
  const float eps = 0.01f;  // the rasteriser's 1/256 px snapping
  return drawn.top >= projected.top - eps && drawn.top <= projected.top + slack &&
         drawn.bottom <= projected.bottom + eps && drawn.bottom >= projected.bottom - slack &&
         drawn.left >= projected.left - eps && drawn.left <= projected.left + slack &&
         drawn.right <= projected.right + eps && drawn.right >= projected.right - slack;
}

template <typename F>
std::string invalidArgumentMessage(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

syn::FigureOptions raisedLeftArm() {
  syn::FigureOptions o;
  o.left_upper_arm = o.left_fore_arm = syn::kUp;
  return o;
}

}  // namespace

START_TEST(test_driver_is_mesa_software) {
  Renderer renderer;
  std::printf("renderer: %s\n", renderer.driver().c_str());
  ck_assert(renderer.driver().find("llvmpipe") != std::string::npos ||
            renderer.driver().find("softpipe") != std::string::npos);
}
END_TEST

// The projection is the camera's to the pixel: a rectangle whose corners project to fractional
// pixel positions covers exactly the pixels whose centres lie inside, for an off-centre
// principal point, unequal focal lengths, a tilted camera and at two resolutions.
START_TEST(test_pixels_are_where_camera_projects) {
  Renderer renderer;
  Camera camera;
  camera.intrinsics.fx = 310.0f;
  camera.intrinsics.fy = 285.0f;
  camera.intrinsics.cx = 150.3f;
  camera.intrinsics.cy = 127.6f;
  camera.placement.tilt = 7.0f;
  camera.placement.lateral = -120.0f;
  for (const int scale : {1, 2}) {
    const Camera cam = camera.scaled(320 * scale, 240 * scale);
    // Corners in 320×240 pixel units, mapped by the pixel-centre convention.
    const auto px = [scale](float u) { return (u + 0.5f) * scale - 0.5f; };
    const float u0 = px(100.3f), u1 = px(200.6f), v0 = px(50.2f), v1 = px(170.8f);
    const RenderMesh rect = imageRectangle(cam, u0, v0, u1, v1, 3000.0f, BodyPart::TORSO);
    const cv::Mat silhouette = renderer.renderSilhouette(rect, cam);
    const cv::Mat part_ids = renderer.renderPartIds(rect, cam);
    ck_assert_int_eq(silhouette.cols, cam.intrinsics.width);
    ck_assert_int_eq(silhouette.rows, cam.intrinsics.height);
    ck_assert_int_eq(silhouette.type(), CV_8U);
    int wrong = 0;
    for (int y = 0; y < silhouette.rows; ++y)
      for (int x = 0; x < silhouette.cols; ++x) {
        const bool inside = x > u0 && x < u1 && y > v0 && y < v1;
        wrong += silhouette.at<std::uint8_t>(y, x) != (inside ? 255 : 0);
        wrong += part_ids.at<std::uint8_t>(y, x) !=
                 (inside ? partIdValue(BodyPart::TORSO) : kPartIdBackground);
      }
    ck_assert_msg(wrong == 0, "%d pixels wrong at scale %d", wrong, scale);
  }
}
END_TEST

// The test: a standing figure's silhouette is f·H/Z pixels tall.
START_TEST(test_tpose_height_is_f_h_over_z) {
  Renderer renderer;
  syn::FigureOptions tpose;
  tpose.left_upper_arm = tpose.left_fore_arm = syn::kLeftOut;
  tpose.right_upper_arm = tpose.right_fore_arm = syn::kRightOut;
  tpose.foot_forward = 40.0f;  // flat feet: the soles barely come nearer than Z
  const RenderMesh figure = syn::figure(tpose);
  Camera level;
  level.placement.tilt = 0.0f;
  for (const Camera& camera : {Camera(), level, Camera::standard(640, 480)}) {
    const cv::Mat silhouette = renderer.renderSilhouette(figure, camera);
    const Extent drawn = imageExtent(silhouette);
    const float height = drawn.bottom - drawn.top + 1.0f;
    const float expected = camera.intrinsics.fy * 1700.0f / camera.placement.distance;
    std::printf("T-pose at %dx%d, tilt %.0f°: %.0f px tall, f·H/Z = %.1f\n",
                camera.intrinsics.width, camera.intrinsics.height, camera.placement.tilt, height,
                expected);
    ck_assert_msg(std::fabs(height - expected) <= 2.0f * camera.intrinsics.height / 240,
                  "%dx%d tilt %.0f: %.1f px tall, f·H/Z = %.1f", camera.intrinsics.width,
                  camera.intrinsics.height, camera.placement.tilt, height, expected);
    // And the projected extent, on all four sides.
    const Extent projected = projectedExtent(figure, camera);
    ck_assert_msg(extentMatches(drawn, projected, 1.0f),
                  "drawn rows %.0f..%.0f cols %.0f..%.0f, projected %.2f..%.2f, %.2f..%.2f",
                  drawn.top, drawn.bottom, drawn.left, drawn.right, projected.top,
                  projected.bottom, projected.left, projected.right);
  }
}
END_TEST

// The test: the part-ID image labels a raised arm as that arm; an arm behind the torso
// is absent (occluded, §1.5); an arm in front of the chest hides the torso whatever the
// triangle order.
START_TEST(test_part_ids_label_raised_arm_and_hide_occluded_arm) {
  Renderer renderer;
  const Camera camera;
  syn::FigureOptions options = raisedLeftArm();
  options.right_arm = false;
  RenderMesh body = syn::figure(options);
  // A small right arm hanging behind the back (z = −170; the torso's back is at z = −110),
  // drawn after the torso so that only the depth test can hide it.
  const glm::vec3 arm_direction = glm::normalize(glm::vec3(0.3f, -1, 0));
  const float arm_scale = 0.6f;
  RenderMesh hidden_arm;
  syn::addArm(hidden_arm, glm::vec3(-100, 1400, -170), arm_direction, arm_direction, false,
              arm_scale);
  RenderMesh with_hidden = body;
  append(with_hidden, hidden_arm);

  const cv::Mat ids = renderer.renderPartIds(with_hidden, camera);
  // The raised arm: every point along its axis shows the right part.
  const glm::vec3 shoulder = syn::leftShoulder(options);
  const struct {
    BodyPart part;
    float from, to;  // mm along the arm from the shoulder
  } segments[] = {{BodyPart::LEFT_UPPER_ARM, 60, 260},
                  {BodyPart::LEFT_LOWER_ARM, 340, 520},
                  {BodyPart::LEFT_HAND, 600, 700}};
  for (const auto& s : segments)
    for (float d = s.from; d <= s.to; d += 20) {
      const glm::vec2 p = camera.project(shoulder + glm::vec3(0, d, 0));
      const int value = ids.at<std::uint8_t>(int(std::lround(p.y)), int(std::lround(p.x)));
      ck_assert_msg(value == partIdValue(s.part), "%.0f mm up the arm: %d, not %s", d, value,
                    std::string(kBodyPartNames[index(s.part)]).c_str());
      ck_assert(p.x > camera.intrinsics.cx);  // the person's left is the image's right
    }
  const auto counts = partPixelCounts(ids);
  const auto visible = visibleParts(ids);
  ck_assert_int_gt(counts[index(BodyPart::LEFT_UPPER_ARM)], 150);
  ck_assert_int_gt(counts[index(BodyPart::LEFT_HAND)], 30);
  for (const BodyPart p : {BodyPart::RIGHT_UPPER_ARM, BodyPart::RIGHT_LOWER_ARM, BodyPart::RIGHT_HAND}) {
    ck_assert_int_eq(counts[index(p)], 0);
    ck_assert(!visible[index(p)]);
  }
  for (const BodyPart p : {BodyPart::HEAD, BodyPart::TORSO, BodyPart::LEFT_UPPER_ARM,
                           BodyPart::LEFT_LOWER_ARM, BodyPart::LEFT_HAND, BodyPart::LEFT_THIGH,
                           BodyPart::LEFT_SHIN, BodyPart::LEFT_FOOT, BodyPart::RIGHT_THIGH,
                           BodyPart::RIGHT_SHIN, BodyPart::RIGHT_FOOT})
    ck_assert_msg(visible[index(p)], "%s not visible",
                  std::string(kBodyPartNames[index(p)]).c_str());
  // The arm is in view — alone it is drawn — and hidden, not merely missing: the silhouette
  // is the body's.
  ck_assert_int_gt(partPixelCounts(renderer.renderPartIds(hidden_arm, camera))
                       [index(BodyPart::RIGHT_UPPER_ARM)], 40);
  ck_assert_int_eq(differingPixels(renderer.renderSilhouette(with_hidden, camera),
                                   renderer.renderSilhouette(body, camera)), 0);

  // The same arm in front of the chest (z = +170), listed before the body: it covers the torso.
  RenderMesh front_arm;
  syn::addArm(front_arm, glm::vec3(-100, 1400, 170), arm_direction, arm_direction, false,
              arm_scale);
  RenderMesh arm_first = front_arm;
  append(arm_first, body);
  const cv::Mat front_ids = renderer.renderPartIds(arm_first, camera);
  const glm::vec2 mid_forearm = camera.project(
      glm::vec3(-100, 1400, 170) +
      arm_scale * (syn::kUpperArmLength + 0.5f * syn::kForeArmLength) * arm_direction);
  ck_assert_int_eq(front_ids.at<std::uint8_t>(int(std::lround(mid_forearm.y)),
                                              int(std::lround(mid_forearm.x))),
                   partIdValue(BodyPart::RIGHT_LOWER_ARM));
  const auto front_counts = partPixelCounts(front_ids);
  ck_assert_int_gt(front_counts[index(BodyPart::RIGHT_LOWER_ARM)], 40);
  ck_assert_int_lt(front_counts[index(BodyPart::TORSO)], counts[index(BodyPart::TORSO)] - 100);
  // Every body pixel has a part, and only body pixels.
  const cv::Mat silhouette = renderer.renderSilhouette(arm_first, camera);
  ck_assert_int_eq(differingPixels(front_ids > 0, silhouette), 0);
}
END_TEST

// Coverage: each part's whole projection, seen or hidden. The arm behind the back covers as
// much as it does alone, though none of it is seen; the torso covers the same with or without
// the arm in front; every part covers at least what it shows; the union is the silhouette.
START_TEST(test_part_coverage_counts_hidden_pixels) {
  Renderer renderer;
  const Camera camera;
  syn::FigureOptions options = raisedLeftArm();
  options.right_arm = false;
  const RenderMesh body = syn::figure(options);
  const glm::vec3 arm_direction = glm::normalize(glm::vec3(0.3f, -1, 0));
  RenderMesh behind, in_front;
  syn::addArm(behind, glm::vec3(-100, 1400, -170), arm_direction, arm_direction, false, 0.6f);
  syn::addArm(in_front, glm::vec3(-100, 1400, 170), arm_direction, arm_direction, false, 0.6f);
  RenderMesh with_behind = body, with_front = body;
  append(with_behind, behind);
  append(with_front, in_front);

  const cv::Mat coverage = renderer.renderPartCoverage(with_behind, camera);
  ck_assert_int_eq(coverage.type(), CV_8UC4);
  const auto covered = partCoverageCounts(coverage);
  const auto seen = partPixelCounts(renderer.renderPartIds(with_behind, camera));
  const auto alone = partPixelCounts(renderer.renderPartIds(behind, camera));
  const int arm = index(BodyPart::RIGHT_UPPER_ARM);
  ck_assert_int_eq(seen[arm], 0);
  ck_assert_int_gt(alone[arm], 40);
  ck_assert_int_eq(covered[arm], alone[arm]);
  for (int p = 0; p < kNumBodyParts; ++p) ck_assert_int_ge(covered[p], seen[p]);

  const int torso = index(BodyPart::TORSO);
  const auto covered_front = partCoverageCounts(renderer.renderPartCoverage(with_front, camera));
  const auto seen_front = partPixelCounts(renderer.renderPartIds(with_front, camera));
  ck_assert_int_eq(covered_front[torso], covered[torso]);
  ck_assert_int_lt(seen_front[torso], covered_front[torso] - 100);

  cv::Mat any(coverage.size(), CV_8U);
  for (int y = 0; y < coverage.rows; ++y)
    for (int x = 0; x < coverage.cols; ++x)
      any.at<std::uint8_t>(y, x) = coverage.at<cv::Vec4b>(y, x) != cv::Vec4b(0, 0, 0, 0) ? 255 : 0;
  ck_assert_int_eq(differingPixels(any, renderer.renderSilhouette(with_behind, camera)), 0);
}
END_TEST

// The shaded image: alpha is the silhouette, the background transparent black, each pixel its
// part's colour times the Lambert factor, normals honoured when given.
START_TEST(test_shaded_rgba_matches_silhouette_and_parts) {
  Renderer renderer;
  const Camera camera;
  const RenderMesh mesh = syn::figure(raisedLeftArm());
  const ShadingOptions shading = ShadingOptions::distinctParts();
  const cv::Mat rgba = renderer.renderShaded(mesh, camera, shading);
  ck_assert_int_eq(rgba.type(), CV_8UC4);
  const cv::Mat silhouette = renderer.renderSilhouette(mesh, camera);
  const cv::Mat ids = renderer.renderPartIds(mesh, camera);
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  ck_assert_int_eq(differingPixels(alpha, silhouette), 0);
  int lit = 0;
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const cv::Vec4b c = rgba.at<cv::Vec4b>(y, x);
      const int id = ids.at<std::uint8_t>(y, x);
      if (id == kPartIdBackground) {
        ck_assert(c == cv::Vec4b(0, 0, 0, 0));
        continue;
      }
      const glm::vec3 colour = shading.colours[id - 1];
      bool bright = true;
      for (int k = 0; k < 3; ++k) {
        ck_assert_msg(c[k] >= std::floor(255 * colour[k] * shading.ambient) - 1 &&
                          c[k] <= std::ceil(255 * colour[k]) + 1,
                      "pixel (%d, %d) channel %d = %d for part %d", x, y, k, c[k], id);
        bright = bright && c[k] >= 0.9f * 255 * colour[k] - 1;
      }
      lit += bright;
    }
  ck_assert_int_gt(lit, 500);  // surfaces facing the camera are fully lit

  // Given normals are used, and turned into the camera frame: from a camera high up and
  // tilted down by 30°, world +z normals get cos 30° of the light and world +y normals sin 30°.
  Camera high;
  high.placement.height = 3000.0f;
  high.placement.tilt = 30.0f;
  ShadingOptions plain;
  plain.colours.fill(glm::vec3(0.8f, 0.6f, 0.4f));
  plain.ambient = 0.25f;
  RenderMesh facing = mesh;
  facing.normals.assign(mesh.vertices.size(), glm::vec3(0, 0, 1));
  RenderMesh upward = mesh;
  upward.normals.assign(mesh.vertices.size(), glm::vec3(0, 1, 0));
  const cv::Mat full = renderer.renderShaded(facing, high, plain);
  const cv::Mat dim = renderer.renderShaded(upward, high, plain);
  const glm::vec2 chest = high.project(glm::vec3(0, 1100, 110));
  const cv::Point inside(int(std::lround(chest.x)), int(std::lround(chest.y)));
  ck_assert(renderer.renderPartIds(mesh, high).at<std::uint8_t>(inside) ==
            partIdValue(BodyPart::TORSO));
  for (int k = 0; k < 3; ++k) {
    const float c = plain.colours[0][k] * 255;
    const auto expect = [&](float lambert) { return int(std::lround(c * (0.25f + 0.75f * lambert))); };
    ck_assert_int_le(std::abs(full.at<cv::Vec4b>(inside)[k] - expect(std::cos(glm::radians(30.0f)))), 1);
    ck_assert_int_le(std::abs(dim.at<cv::Vec4b>(inside)[k] - expect(std::sin(glm::radians(30.0f)))), 1);
  }
  // Uniform normals light the whole figure uniformly.
  cv::Mat channels[4];
  cv::split(full, channels);
  double lo, hi;
  cv::minMaxLoc(channels[0], &lo, &hi, nullptr, nullptr, channels[3]);
  ck_assert(hi - lo <= 1.0);
}
END_TEST

// Two renderers on two threads at once give the images one renderer gives alone.
START_TEST(test_two_threads_render_identical_images) {
  std::vector<RenderMesh> poses;
  for (int i = 0; i < 4; ++i) {
    syn::FigureOptions o;
    o.left_upper_arm = glm::vec3(std::sin(0.7f * i), -std::cos(0.7f * i), 0.2f * i);
    o.right_fore_arm = glm::vec3(-0.3f * i, 1, 0.5f);
    o.position = glm::vec3(-150.0f * i, 0, 100.0f * i);
    poses.push_back(syn::figure(o));
  }
  const Camera camera;
  std::vector<cv::Mat> silhouettes, ids, shaded;
  {
    Renderer reference;
    for (const RenderMesh& m : poses) {
      silhouettes.push_back(reference.renderSilhouette(m, camera));
      ids.push_back(reference.renderPartIds(m, camera));
      shaded.push_back(reference.renderShaded(m, camera));
    }
  }
  int mismatches[2] = {0, 0};
  int failures[2] = {0, 0};
  auto work = [&](int t) {
    try {
      Renderer renderer;
      for (int round = 0; round < 25; ++round)
        for (size_t i = 0; i < poses.size(); ++i) {
          const size_t k = (i + t) % poses.size();
          mismatches[t] += differingPixels(renderer.renderSilhouette(poses[k], camera), silhouettes[k]) != 0;
          mismatches[t] += differingPixels(renderer.renderPartIds(poses[k], camera), ids[k]) != 0;
          mismatches[t] += differingPixels(renderer.renderShaded(poses[k], camera), shaded[k]) != 0;
        }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "thread %d: %s\n", t, e.what());
      ++failures[t];
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  ck_assert_int_eq(failures[0] + failures[1], 0);
  ck_assert_int_eq(mismatches[0], 0);
  ck_assert_int_eq(mismatches[1], 0);
}
END_TEST

// A batch gives what single calls give, across more tiles than one framebuffer pass holds.
START_TEST(test_batches_match_single_renders) {
  Renderer renderer;
  const Camera camera;
  std::vector<RenderMesh> poses;
  for (int i = 0; i < 75; ++i) {
    syn::FigureOptions o;
    o.left_upper_arm = glm::vec3(std::sin(0.1f * i), -std::cos(0.1f * i), 0);
    o.position.x = 8.0f * i - 300.0f;
    poses.push_back(syn::figure(o));
  }
  std::vector<const RenderMesh*> batch;
  for (const RenderMesh& m : poses) batch.push_back(&m);
  const std::vector<cv::Mat> silhouettes = renderer.renderSilhouettes(batch, camera);
  const std::vector<cv::Mat> ids = renderer.renderPartIdImages(batch, camera);
  ck_assert_int_eq(silhouettes.size(), poses.size());
  ck_assert_int_eq(ids.size(), poses.size());
  // A tile's window coordinates are offset by its place in the framebuffer, which may round an
  // edge exactly through a pixel centre, or a depth near-tie where two parts meet, the other
  // way: at most a pixel an image on average (llvmpipe: silhouettes identical, a couple of
  // labels in all; softpipe: a silhouette pixel or so).
  int edge_pixels = 0, label_pixels = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    ck_assert(silhouettes[i].isContinuous() && silhouettes[i].cols == 320 && silhouettes[i].rows == 240);
    const cv::Mat single = renderer.renderSilhouette(poses[i], camera);
    const cv::Mat single_ids = renderer.renderPartIds(poses[i], camera);
    ck_assert_int_lt(differingPixels(silhouettes[i], single), 4);
    edge_pixels += differingPixels(silhouettes[i], single);
    label_pixels += differingPixels(ids[i], single_ids);
  }
  std::printf("batches vs single renders: %d silhouette, %d part-ID pixels differ in %zu images\n",
              edge_pixels, label_pixels, poses.size());
  ck_assert_int_le(edge_pixels, static_cast<int>(poses.size()));
  ck_assert_int_le(label_pixels, static_cast<int>(poses.size()));
  // Neighbouring tiles differ (no tile is a copy of another).
  ck_assert_int_gt(differingPixels(silhouettes[10], silhouettes[40]), 0);
  // Small batches after a large one, and at another size.
  const Camera small = Camera::standard(80, 60);
  const std::vector<cv::Mat> few = renderer.renderSilhouettes({batch[3], batch[4]}, small);
  ck_assert_int_eq(differingPixels(few[1], renderer.renderSilhouette(poses[4], small)), 0);
  ck_assert(renderer.renderSilhouettes({}, camera).empty());
}
END_TEST

// What lies behind the camera is not drawn; what leaves the image is clipped; nothing is drawn
// for an empty mesh.
START_TEST(test_clipping) {
  Renderer renderer;
  const Camera camera;
  syn::FigureOptions behind;
  behind.position.z = 4500.0f;  // 1 m behind the camera
  ck_assert_int_eq(cv::countNonZero(renderer.renderSilhouette(syn::figure(behind), camera)), 0);
  syn::FigureOptions aside;
  aside.position.x = 1900.0f;  // half out of the right edge
  const cv::Mat half = renderer.renderSilhouette(syn::figure(aside), camera);
  ck_assert_int_gt(cv::countNonZero(half.col(319)), 100);
  ck_assert_int_eq(cv::countNonZero(half.colRange(0, 200)), 0);
  ck_assert_int_eq(cv::countNonZero(renderer.renderPartIds(RenderMesh(), camera)), 0);
  ck_assert_int_eq(cv::countNonZero(renderer.renderShaded(RenderMesh(), camera).reshape(1)), 0);
}
END_TEST

START_TEST(test_bad_input_throws_and_renderer_survives) {
  Renderer renderer;
  const Camera camera;
  const RenderMesh good = syn::figure();

  RenderMesh bad_index = good;
  bad_index.triangles[7][1] = static_cast<std::uint32_t>(good.vertices.size());
  RenderMesh bad_parts = good;
  bad_parts.triangle_parts.pop_back();
  RenderMesh bad_part_value = good;
  bad_part_value.triangle_parts[3] = static_cast<BodyPart>(kNumBodyParts);
  RenderMesh bad_vertex = good;
  bad_vertex.vertices[5].y = NAN;
  RenderMesh bad_normals = good;
  bad_normals.normals.assign(3, glm::vec3(0, 0, 1));
  for (const RenderMesh* mesh : {&bad_index, &bad_parts, &bad_part_value, &bad_vertex, &bad_normals}) {
    std::string why;
    ck_assert(!mesh->Check(&why));
    ck_assert(!why.empty());
    const std::string message =
        invalidArgumentMessage([&] { renderer.renderSilhouette(*mesh, camera); });
    ck_assert_msg(message.find(why) != std::string::npos, "message '%s'", message.c_str());
  }
  ck_assert(!invalidArgumentMessage([&] { renderer.renderShaded(bad_normals, camera); }).empty());
  ck_assert(!invalidArgumentMessage([&] { renderer.renderPartIds(bad_index, camera); }).empty());

  Camera no_width = camera;
  no_width.intrinsics.width = 0;
  Camera huge = camera.scaled(PinholeIntrinsics::kMaxSide + 8, 240);
  Camera flat = camera;
  flat.intrinsics.fy = 0;
  for (const Camera* c : {&no_width, &huge, &flat})
    ck_assert(invalidArgumentMessage([&] { renderer.renderSilhouette(good, *c); }).find("camera") !=
              std::string::npos);

  ShadingOptions glaring;
  glaring.ambient = 1.5f;
  ck_assert(!invalidArgumentMessage([&] { renderer.renderShaded(good, camera, glaring); }).empty());

  // A batch is one body: other triangles, or a null, are refused.
  RenderMesh other = syn::figure(raisedLeftArm());
  other.triangles.pop_back();
  other.triangle_parts.pop_back();
  ck_assert(!invalidArgumentMessage([&] { renderer.renderSilhouettes({&good, &other}, camera); }).empty());
  ck_assert(!invalidArgumentMessage([&] { renderer.renderSilhouettes({&good, nullptr}, camera); }).empty());
  RenderMesh nan_pose = good;
  nan_pose.vertices[0].x = INFINITY;
  ck_assert(!invalidArgumentMessage([&] { renderer.renderPartIdImages({&good, &nan_pose}, camera); }).empty());

  RendererOptions inverted;
  inverted.near_mm = 500.0f;
  inverted.far_mm = 100.0f;
  ck_assert(!invalidArgumentMessage([&] { Renderer r(inverted); }).empty());
  ck_assert(!invalidArgumentMessage([] { partPixelCounts(cv::Mat(4, 4, CV_32F)); }).empty());

  // Still working.
  ck_assert_int_gt(cv::countNonZero(renderer.renderSilhouette(good, camera)), 3000);
}
END_TEST

// Back-face culling (opt-in) changes nothing for a closed body, and culls what is clockwise as
// the camera sees it — the documented convention.
START_TEST(test_culling_back_faces) {
  Renderer plain;
  RendererOptions options;
  options.cull_back_faces = true;
  Renderer culling(options);
  const Camera camera;
  syn::FigureOptions o = raisedLeftArm();
  o.right_upper_arm = glm::vec3(-0.3f, -0.2f, 1);  // pointing at the camera
  o.right_fore_arm = glm::vec3(0.5f, 0.3f, 1);
  const RenderMesh mesh = syn::figure(o);
  ck_assert_int_eq(differingPixels(culling.renderSilhouette(mesh, camera),
                                   plain.renderSilhouette(mesh, camera)), 0);
  const cv::Mat culled_ids = culling.renderPartIds(mesh, camera);
  const cv::Mat ids = plain.renderPartIds(mesh, camera);
  ck_assert_int_le(differingPixels(culled_ids, ids), 3);  // depth ties at most
  ck_assert_int_eq(differingPixels(culling.renderShaded(mesh, camera).reshape(1),
                                   plain.renderShaded(mesh, camera).reshape(1)) > 40, 0);
  // The convention, on one-sided geometry: imageRectangle runs clockwise as the camera sees it
  // (right along the top row, then down), so culling removes it; reversed, it stays.
  RenderMesh rectangle = imageRectangle(camera, 100.3f, 50.2f, 200.6f, 170.8f, 3000.0f,
                                        BodyPart::TORSO);
  ck_assert_int_eq(cv::countNonZero(culling.renderSilhouette(rectangle, camera)), 0);
  ck_assert_int_eq(cv::countNonZero(plain.renderSilhouette(rectangle, camera)), 100 * 120);
  for (auto& t : rectangle.triangles) std::swap(t[1], t[2]);
  ck_assert_int_eq(cv::countNonZero(culling.renderSilhouette(rectangle, camera)), 100 * 120);
}
END_TEST

// The real body (MakeHuman proxy741, libcore/body) with its left arm raised: the silhouette
// fills the projected extent, the arm is labelled as the arm along its bones, and the body's
// normals shade it.
START_TEST(test_real_body_with_raised_arm) {
  const BodyModel body = loadBodyModel();
  Pose pose = Pose::rest(body.skeleton);
  // From the A-pose (arm 45° down, towards +x) to straight up: 135° about +z.
  pose.rotations[index(Joint::LEFT_ARM)] = glm::angleAxis(glm::radians(135.0f), glm::vec3(0, 0, 1));
  PosedBody posed;
  poseBody(body, pose, posed);
  const RenderMesh mesh{posed.vertices, body.triangles, body.triangle_parts, posed.normals};
  Renderer renderer;
  const Camera camera;
  const cv::Mat silhouette = renderer.renderSilhouette(mesh, camera);
  const Extent drawn = imageExtent(silhouette), projected = projectedExtent(mesh, camera);
  ck_assert_msg(extentMatches(drawn, projected, 1.5f),
                "drawn rows %.0f..%.0f cols %.0f..%.0f, projected %.2f..%.2f, %.2f..%.2f",
                drawn.top, drawn.bottom, drawn.left, drawn.right, projected.top,
                projected.bottom, projected.left, projected.right);
  const cv::Mat ids = renderer.renderPartIds(mesh, camera);
  const auto& joints = posed.joints.positions;
  const auto label_at = [&](const glm::vec3& world) {
    const glm::vec2 p = camera.project(world);
    return int(ids.at<std::uint8_t>(int(std::lround(p.y)), int(std::lround(p.x))));
  };
  const glm::vec3 shoulder = joints[index(Joint::LEFT_ARM)];
  const glm::vec3 elbow = joints[index(Joint::LEFT_FORE_ARM)];
  const glm::vec3 wrist = joints[index(Joint::LEFT_HAND)];
  ck_assert(elbow.y > shoulder.y + 200.0f && wrist.y > elbow.y + 150.0f);  // raised
  for (const float f : {0.35f, 0.5f, 0.65f}) {
    ck_assert_int_eq(label_at(glm::mix(shoulder, elbow, f)), partIdValue(BodyPart::LEFT_UPPER_ARM));
    ck_assert_int_eq(label_at(glm::mix(elbow, wrist, f)), partIdValue(BodyPart::LEFT_LOWER_ARM));
  }
  ck_assert_int_eq(label_at(joints[index(Joint::SPINE)]), partIdValue(BodyPart::TORSO));
  const auto visible = visibleParts(ids);
  for (int p = 0; p < kNumBodyParts; ++p)
    ck_assert_msg(visible[p], "%s hidden", std::string(kBodyPartNames[p]).c_str());
  cv::Mat alpha;
  cv::extractChannel(renderer.renderShaded(mesh, camera), alpha, 3);
  ck_assert_int_eq(differingPixels(alpha, silhouette), 0);
}
END_TEST

static Suite* renderer_suite(void) {
  Suite* s = suite_create("renderer");
  TCase* tc = tcase_create("osmesa");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_driver_is_mesa_software);
  tcase_add_test(tc, test_pixels_are_where_camera_projects);
  tcase_add_test(tc, test_tpose_height_is_f_h_over_z);
  tcase_add_test(tc, test_part_ids_label_raised_arm_and_hide_occluded_arm);
  tcase_add_test(tc, test_part_coverage_counts_hidden_pixels);
  tcase_add_test(tc, test_shaded_rgba_matches_silhouette_and_parts);
  tcase_add_test(tc, test_two_threads_render_identical_images);
  tcase_add_test(tc, test_batches_match_single_renders);
  tcase_add_test(tc, test_clipping);
  tcase_add_test(tc, test_culling_back_faces);
  tcase_add_test(tc, test_real_body_with_raised_arm);
  tcase_add_test(tc, test_bad_input_throws_and_renderer_survives);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(renderer_suite)
