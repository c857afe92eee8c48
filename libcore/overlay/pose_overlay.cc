#include "overlay/pose_overlay.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace mocap {

namespace {

// The mesh's colours (RGB, 0..1) by side; OverlayColours has the same hues in BGR for the bones.
const glm::vec3 kMeshLeft(0.20f, 0.80f, 1.00f);
const glm::vec3 kMeshRight(1.00f, 0.60f, 0.10f);
const glm::vec3 kMeshCentre(0.90f, 0.90f, 0.90f);
constexpr float kMeshAmbient = 0.35f;
// How much of the model-only colour tints the mesh where the observation does not cover it.
constexpr float kModelOnlyTint = 0.6f;
// The mesh's outline: its colour darkened to this, more opaque than the fill by this factor.
constexpr float kOutlineShade = 0.3f;
constexpr float kOutlineAlpha = 1.4f;
// Rendered widths are rounded up to this, so that the renderer keeps its framebuffer while the
// patch's width changes from frame to frame.
constexpr int kRenderWidthStep = 32;
// Geometry nearer than this (mm) is clipped by the renderer (with its default options).
const float kNearMm = RendererOptions().near_mm;

enum class Side { kLeft, kRight, kCentre };

Side sideOf(BodyPart part) {
  switch (part) {
    case BodyPart::LEFT_UPPER_ARM:
    case BodyPart::LEFT_LOWER_ARM:
    case BodyPart::LEFT_HAND:
    case BodyPart::LEFT_THIGH:
    case BodyPart::LEFT_SHIN:
    case BodyPart::LEFT_FOOT:
      return Side::kLeft;
    case BodyPart::RIGHT_UPPER_ARM:
    case BodyPart::RIGHT_LOWER_ARM:
    case BodyPart::RIGHT_HAND:
    case BodyPart::RIGHT_THIGH:
    case BodyPart::RIGHT_SHIN:
    case BodyPart::RIGHT_FOOT:
      return Side::kRight;
    default:
      return Side::kCentre;
  }
}

ShadingOptions overlayShading() {
  ShadingOptions s;
  for (int p = 0; p < kNumBodyParts; ++p) {
    const Side side = sideOf(BodyPart(p));
    s.colours[p] = side == Side::kLeft ? kMeshLeft : side == Side::kRight ? kMeshRight : kMeshCentre;
  }
  s.ambient = kMeshAmbient;
  return s;
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool hidden(const CameraFramePose& pose, BodyPart part) {
  return (pose.occluded_parts >> index(part) & 1u) != 0;
}

// The finger joints are a few pixels from the hand: no dot of their own.
bool isFinger(int joint) {
  const Joint j = Joint(joint);
  return j == Joint::LEFT_FINGER_BASE || j == Joint::LEFT_HAND_FINGER1 ||
         j == Joint::RIGHT_FINGER_BASE || j == Joint::RIGHT_HAND_FINGER1;
}

// Line widths and dot sizes for a frame: 3 px bones at 640×480, 2 at 320×240, 1 below.
struct SkeletonStyle {
  int bone = 1;     // bone thickness
  int outline = 1;  // dark border on each side of bones and dots
  int radius = 2;   // joint dots

  explicit SkeletonStyle(cv::Size frame) {
    bone = std::max(1, static_cast<int>(std::lround(std::min(frame.width, frame.height) / 160.0)));
    outline = 1;
    radius = bone >= 2 ? bone + 1 : bone;
  }
  int reach() const { return radius + outline + 1; }  // how far drawing reaches from a joint
};

constexpr int kShift = 4;  // cv::line's fractional bits: joints are drawn at sub-pixel positions
cv::Point fixedPoint(const glm::vec2& p, cv::Point origin) {
  return cv::Point(static_cast<int>(std::lround((p.x - origin.x) * (1 << kShift))),
                   static_cast<int>(std::lround((p.y - origin.y) * (1 << kShift))));
}

void segment(cv::Mat& bgr, cv::Mat& alpha, cv::Point a, cv::Point b, const cv::Scalar& colour,
             int thickness) {
  cv::line(bgr, a, b, colour, thickness, cv::LINE_AA, kShift);
  cv::line(alpha, a, b, cv::Scalar(255), thickness, cv::LINE_AA, kShift);
}

// A dashed segment: dashes of `dash`, gaps of `gap` pixels.
void dashed(cv::Mat& bgr, cv::Mat& alpha, const glm::vec2& from, const glm::vec2& to,
            cv::Point origin, const cv::Scalar& colour, int thickness, float dash, float gap) {
  const float length = glm::length(to - from);
  if (length < 1e-3f) return;
  const glm::vec2 step = (to - from) / length;
  for (float s = 0.0f; s < length; s += dash + gap) {
    const float e = std::min(length, s + dash);
    segment(bgr, alpha, fixedPoint(from + step * s, origin), fixedPoint(from + step * e, origin),
            colour, thickness);
  }
}

void dot(cv::Mat& bgr, cv::Mat& alpha, cv::Point centre, int radius, const cv::Scalar& colour,
         int thickness) {
  const int r = radius << kShift;
  cv::circle(bgr, centre, r, colour, thickness, cv::LINE_AA, kShift);
  cv::circle(alpha, centre, r, cv::Scalar(255), thickness, cv::LINE_AA, kShift);
}

const cv::Scalar& sideColour(Side side) {
  return side == Side::kLeft    ? OverlayColours::kLeft
         : side == Side::kRight ? OverlayColours::kRight
                                : OverlayColours::kCentre;
}

// Bones (parent → joint, the parent's body part) and joints. Hidden parts are drawn last, grey
// and dashed, so that where the pose puts them shows even when they lie across visible ones.
void drawSkeleton(cv::Mat& bgr, cv::Mat& alpha, cv::Point origin, const CameraFramePose& pose,
                  const SkeletonStyle& style) {
  const cv::Scalar kDark(20, 20, 20);
  auto drawable = [&pose](int j) { return pose.joints_camera[j].z > 0.0f; };
  auto boneHidden = [&pose](int j) { return hidden(pose, kJointParts[kJointParents[j]]); };
  const int border = style.bone + 2 * style.outline;
  // Round caps of `border` close a gap that is not wider than them.
  const float dash = 3.0f * style.bone + 2.0f, gap = border + 2.0f * style.bone;
  for (const bool hidden_pass : {false, true}) {
    // a dark border under the bones, then their colours
    for (int layer = 0; layer < 2; ++layer)
      for (int j = 1; j < kNumJoints; ++j) {
        const int p = kJointParents[j];
        if (!drawable(j) || !drawable(p) || boneHidden(j) != hidden_pass) continue;
        const cv::Scalar& colour = layer == 0   ? kDark
                                   : hidden_pass ? OverlayColours::kOccluded
                                                 : sideColour(sideOf(kJointParts[p]));
        const int thickness = layer == 0 ? border : style.bone;
        if (hidden_pass)
          dashed(bgr, alpha, pose.joints_image[p], pose.joints_image[j], origin, colour,
                 thickness, dash, gap);
        else
          segment(bgr, alpha, fixedPoint(pose.joints_image[p], origin),
                  fixedPoint(pose.joints_image[j], origin), colour, thickness);
      }
    for (int j = 0; j < kNumJoints; ++j) {
      if (!drawable(j) || isFinger(j) || hidden(pose, kJointParts[j]) != hidden_pass) continue;
      const cv::Point c = fixedPoint(pose.joints_image[j], origin);
      dot(bgr, alpha, c, style.radius + style.outline, kDark, cv::FILLED);
      if (hidden_pass)  // a ring: the joint is there, but not seen
        dot(bgr, alpha, c, std::max(1, style.radius - 1), OverlayColours::kOccluded,
            std::max(1, style.bone - 1));
      else
        dot(bgr, alpha, c, style.radius, sideColour(sideOf(kJointParts[j])), cv::FILLED);
    }
  }
}

cv::Rect unite(const cv::Rect& a, const cv::Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a | b;
}

// The pixel box around points, grown by `margin`.
cv::Rect boxAround(float x0, float y0, float x1, float y1, int margin) {
  if (!(x0 <= x1 && y0 <= y1)) return cv::Rect();
  const float big = 1e7f;  // keeps the conversion to int defined; the frame clips it anyway
  const int left = static_cast<int>(std::floor(std::max(x0, -big))) - margin;
  const int top = static_cast<int>(std::floor(std::max(y0, -big))) - margin;
  const int right = static_cast<int>(std::ceil(std::min(x1, big))) + margin + 1;
  const int bottom = static_cast<int>(std::ceil(std::min(y1, big))) + margin + 1;
  return cv::Rect(left, top, right - left, bottom - top);
}

}  // namespace

const cv::Scalar OverlayColours::kLeft(255, 204, 51);
const cv::Scalar OverlayColours::kRight(26, 153, 255);
const cv::Scalar OverlayColours::kCentre(240, 240, 240);
const cv::Scalar OverlayColours::kOccluded(170, 170, 170);
const cv::Scalar OverlayColours::kAgree(0, 230, 255);
const cv::Scalar OverlayColours::kObservedOnly(255, 40, 255);
const cv::Scalar OverlayColours::kModelOnly(255, 60, 30);

bool CameraFramePose::Check() const {
  if (!finite(root)) return false;
  for (int j = 0; j < kNumJoints; ++j) {
    const glm::quat& q = rotations[j];
    if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w)) ||
        glm::length(q) < 1e-3f)
      return false;
    if (!finite(joints_camera[j]) || !std::isfinite(joints_image[j].x) ||
        !std::isfinite(joints_image[j].y))
      return false;
  }
  return true;
}

Pose worldPoseSeenBy(const Camera& camera, const glm::vec3& root_camera,
                     const std::array<glm::quat, kNumJoints>& rotations) {
  const glm::mat4 world_from_cam = glm::inverse(camera.camFromWorld());
  const glm::quat world_from_cam_rotation = glm::quat_cast(glm::mat3(world_from_cam));
  Pose pose;
  pose.root = glm::vec3(world_from_cam * glm::vec4(root_camera, 1.0f));
  for (int j = 0; j < kNumJoints; ++j) pose.rotations[j] = glm::normalize(rotations[j]);
  pose.rotations[0] = glm::normalize(world_from_cam_rotation * pose.rotations[0]);
  return pose;
}

bool OverlayOptions::Check() const { return alpha >= 0.0f && alpha <= 1.0f; }

PoseOverlay::PoseOverlay() : shading_(overlayShading()) {}

OverlayPatch PoseOverlay::draw(Renderer* renderer, const BodyModel* body, const Camera& camera,
                               const CameraFramePose& pose, const cv::Mat& observed,
                               const OverlayOptions& options) {
  if (!options.Check()) throw std::invalid_argument("PoseOverlay: alpha must be in [0, 1]");
  if (!camera.Check()) throw std::invalid_argument("PoseOverlay: invalid camera");
  if (!pose.Check()) throw std::invalid_argument("PoseOverlay: the pose is not finite");
  if (!observed.empty() && observed.type() != CV_8U)
    throw std::invalid_argument("PoseOverlay: the observed silhouette must be CV_8U");

  const cv::Size frame(camera.intrinsics.width, camera.intrinsics.height);
  const cv::Rect frame_rect(cv::Point(0, 0), frame);
  const bool model = renderer && body && (options.mesh || options.silhouette);
  const bool compare = options.silhouette && !observed.empty();
  const SkeletonStyle style(frame);
  joint_error_px_ = -1.0;

  cv::Rect rect;
  const glm::mat4 cam_from_world = camera.camFromWorld();
  if (model) {
    poseBody(*body, worldPoseSeenBy(camera, pose.root, pose.rotations), posed_);
    float x0 = std::numeric_limits<float>::max(), y0 = x0, x1 = -x0, y1 = -x0;
    bool behind = false;  // a vertex behind the near plane: the mesh may reach anywhere
    for (const glm::vec3& v : posed_.vertices) {
      const glm::vec3 c(cam_from_world * glm::vec4(v, 1.0f));
      if (c.z < kNearMm) {
        behind = true;
        continue;
      }
      const glm::vec2 p = camera.projectCamera(c);
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
    rect = behind ? frame_rect : boxAround(x0, y0, x1, y1, 1);
    joint_error_px_ = 0.0;
    for (int j = 0; j < kNumJoints; ++j) {
      const glm::vec3 c(cam_from_world * glm::vec4(posed_.joints.positions[j], 1.0f));
      if (c.z < kNearMm || pose.joints_camera[j].z <= 0.0f) continue;
      joint_error_px_ = std::max<double>(
          joint_error_px_, glm::length(camera.projectCamera(c) - pose.joints_image[j]));
    }
  }
  if (options.skeleton) {
    float x0 = std::numeric_limits<float>::max(), y0 = x0, x1 = -x0, y1 = -x0;
    for (int j = 0; j < kNumJoints; ++j) {
      if (pose.joints_camera[j].z <= 0.0f) continue;
      x0 = std::min(x0, pose.joints_image[j].x), x1 = std::max(x1, pose.joints_image[j].x);
      y0 = std::min(y0, pose.joints_image[j].y), y1 = std::max(y1, pose.joints_image[j].y);
    }
    rect = unite(rect, boxAround(x0, y0, x1, y1, style.reach()));
  }
  // A frame pixel shows the observed silhouette's pixel under its centre: mask pixel i covers
  // frame pixels [i·W/w − ½, (i + 1)·W/w − ½).
  std::vector<int> mask_x, mask_y;
  if (compare) {
    const cv::Rect person = cv::boundingRect(observed);
    if (!person.empty()) {
      const double sx = static_cast<double>(frame.width) / observed.cols;
      const double sy = static_cast<double>(frame.height) / observed.rows;
      rect = unite(rect, boxAround(static_cast<float>(person.x * sx - 0.5),
                                   static_cast<float>(person.y * sy - 0.5),
                                   static_cast<float>(person.br().x * sx - 0.5),
                                   static_cast<float>(person.br().y * sy - 0.5), 0));
    }
  }
  rect &= frame_rect;
  OverlayPatch patch;
  if (rect.empty()) return patch;
  patch.rect = rect;
  patch.bgr.create(rect.size(), CV_8UC3);
  patch.bgr.setTo(cv::Scalar::all(0));
  patch.alpha.create(rect.size(), CV_8U);
  patch.alpha.setTo(cv::Scalar(0));

  // The mesh, rendered by a camera whose image is the patch (wider by up to a step).
  cv::Mat shaded, model_mask;
  if (model) {
    if (mesh_.triangles != body->triangles || mesh_.triangle_parts != body->triangle_parts) {
      mesh_.triangles = body->triangles;
      mesh_.triangle_parts = body->triangle_parts;
    }
    mesh_.vertices = posed_.vertices;
    mesh_.normals = posed_.normals;
    Camera patch_camera = camera;
    PinholeIntrinsics& k = patch_camera.intrinsics;
    k.width = std::min(PinholeIntrinsics::kMaxSide,
                       (rect.width + kRenderWidthStep - 1) / kRenderWidthStep * kRenderWidthStep);
    k.height = rect.height;
    k.cx -= static_cast<float>(rect.x);
    k.cy -= static_cast<float>(rect.y);
    const cv::Rect crop(0, 0, rect.width, rect.height);
    if (options.mesh) {
      shaded = renderer->renderShaded(mesh_, patch_camera, shading_)(crop);
      cv::extractChannel(shaded, model_mask, 3);
    } else {
      model_mask = renderer->renderSilhouette(mesh_, patch_camera)(crop);
    }
  }
  if (compare) {
    mask_x.resize(rect.width);
    mask_y.resize(rect.height);
    for (int x = 0; x < rect.width; ++x)
      mask_x[x] = std::min(observed.cols - 1,
                           static_cast<int>((rect.x + x + 0.5) * observed.cols / frame.width));
    for (int y = 0; y < rect.height; ++y)
      mask_y[y] = std::min(observed.rows - 1,
                           static_cast<int>((rect.y + y + 0.5) * observed.rows / frame.height));
  }

  // The fills: mesh and silhouettes.
  const std::uint8_t fill = cv::saturate_cast<std::uint8_t>(std::lround(options.alpha * 255.0f));
  auto bgrOf = [](const cv::Scalar& s) {
    return cv::Vec3b(static_cast<std::uint8_t>(s[0]), static_cast<std::uint8_t>(s[1]),
                     static_cast<std::uint8_t>(s[2]));
  };
  const cv::Vec3b agree = bgrOf(OverlayColours::kAgree);
  const cv::Vec3b observed_only = bgrOf(OverlayColours::kObservedOnly);
  const cv::Vec3b model_only = bgrOf(OverlayColours::kModelOnly);
  if (model || compare) {
    for (int y = 0; y < rect.height; ++y) {
      const std::uint8_t* mod = model ? model_mask.ptr<std::uint8_t>(y) : nullptr;
      const cv::Vec4b* mesh = options.mesh && model ? shaded.ptr<cv::Vec4b>(y) : nullptr;
      const std::uint8_t* obs = compare ? observed.ptr<std::uint8_t>(mask_y[y]) : nullptr;
      cv::Vec3b* out = patch.bgr.ptr<cv::Vec3b>(y);
      std::uint8_t* a = patch.alpha.ptr<std::uint8_t>(y);
      for (int x = 0; x < rect.width; ++x) {
        const bool in_model = mod && mod[x];
        const bool in_observed = obs && obs[mask_x[x]];
        if (!in_model && !in_observed) continue;
        a[x] = fill;
        if (mesh && in_model) {
          const cv::Vec3b colour(mesh[x][2], mesh[x][1], mesh[x][0]);  // RGBA → BGR
          if (compare && !in_observed) {
            for (int c = 0; c < 3; ++c)
              out[x][c] = static_cast<std::uint8_t>(std::lround(
                  (1.0f - kModelOnlyTint) * colour[c] + kModelOnlyTint * model_only[c]));
          } else {
            out[x] = colour;
          }
        } else {
          out[x] = in_model && in_observed ? agree : in_observed ? observed_only : model_only;
        }
      }
    }
  }
  // A dark outline sets the mesh off from a video of similar colours.
  if (model && options.mesh) {
    cv::Mat inner;
    cv::erode(model_mask, inner, cv::Mat());
    const std::uint8_t outline = cv::saturate_cast<std::uint8_t>(std::lround(fill * kOutlineAlpha));
    for (int y = 0; y < rect.height; ++y) {
      const std::uint8_t* mod = model_mask.ptr<std::uint8_t>(y);
      const std::uint8_t* in = inner.ptr<std::uint8_t>(y);
      cv::Vec3b* out = patch.bgr.ptr<cv::Vec3b>(y);
      std::uint8_t* a = patch.alpha.ptr<std::uint8_t>(y);
      for (int x = 0; x < rect.width; ++x) {
        if (!mod[x] || in[x]) continue;
        for (int c = 0; c < 3; ++c)
          out[x][c] = static_cast<std::uint8_t>(out[x][c] * kOutlineShade);
        a[x] = std::max(a[x], outline);
      }
    }
  }
  if (options.skeleton) drawSkeleton(patch.bgr, patch.alpha, rect.tl(), pose, style);
  return patch;
}

OverlayPatch drawStatusPanel(const std::vector<StatusLine>& lines, cv::Size frame) {
  OverlayPatch patch;
  if (lines.empty() || frame.width <= 0 || frame.height <= 0) return patch;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  constexpr double kMinScale = 0.3;
  const int margin = std::max(1, static_cast<int>(std::lround(frame.height * 0.015)));
  double scale = std::clamp(frame.height / 680.0, kMinScale, 4.0);
  int thickness = 1, pad = 2, width = 0, line_height = 0;
  auto measure = [&]() {
    thickness = scale < 0.9 ? 1 : 2;
    pad = std::max(2, static_cast<int>(std::lround(8 * scale)));
    width = line_height = 0;
    for (const StatusLine& line : lines) {
      int baseline = 0;
      const cv::Size size = cv::getTextSize(line.text, font, scale, thickness, &baseline);
      width = std::max(width, size.width);
      line_height = std::max(line_height, size.height + baseline);
    }
  };
  measure();
  // Narrow frames: smaller text, down to the smallest legible size; beyond that it is cropped.
  const int room = frame.width - 2 * margin - 2 * pad;
  if (width > room && scale > kMinScale) {
    scale = std::max(kMinScale, scale * std::max(room, 1) / width);
    measure();
  }
  const int spacing = line_height + pad / 2;
  const cv::Size panel(width + 2 * pad,
                       static_cast<int>(lines.size()) * spacing + 2 * pad - pad / 2);
  cv::Mat bgr(panel, CV_8UC3, cv::Scalar(24, 24, 24));
  cv::Mat alpha(panel, CV_8U, cv::Scalar(170));
  for (size_t i = 0; i < lines.size(); ++i) {
    int baseline = 0;
    cv::getTextSize(lines[i].text, font, scale, thickness, &baseline);
    const cv::Point origin(pad, pad + static_cast<int>(i) * spacing + line_height - baseline);
    cv::putText(bgr, lines[i].text, origin, font, scale, lines[i].colour, thickness, cv::LINE_AA);
    // The strokes' opacity a little wider than the strokes: a dark rim, and no video
    // showing through the text.
    cv::putText(alpha, lines[i].text, origin, font, scale, cv::Scalar(255), thickness + 1,
                cv::LINE_AA);
  }
  const cv::Rect rect =
      cv::Rect(cv::Point(margin, margin), panel) & cv::Rect(cv::Point(0, 0), frame);
  if (rect.empty()) return patch;
  const cv::Rect inside(cv::Point(0, 0), rect.size());
  patch.rect = rect;
  patch.bgr = bgr(inside).clone();
  patch.alpha = alpha(inside).clone();
  return patch;
}

}  // namespace mocap
