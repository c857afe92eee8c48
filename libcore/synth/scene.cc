#include "scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace mocap {

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr size_t kNoiseSamples = size_t{1} << 20;
constexpr float kNoiseScale = 256.0f;  // noise_ holds N(0, 1) · 256

// The wobble of loose clothing: three travelling waves over the body, at these temporal
// frequencies (Hz), spatial wavelengths (mm) and shares of the amplitude.
constexpr std::array<double, 3> kJitterHz = {0.7, 1.1, 1.7};
constexpr std::array<double, 3> kJitterWavelength = {420.0, 260.0, 170.0};
constexpr std::array<float, 3> kJitterShare = {0.5f, 0.3f, 0.2f};

// Clothes: a shirt with short sleeves, trousers, shoes; skin elsewhere. Distinct enough from the
// bundled street scene and from each other that every stage downstream sees a person.
ShadingOptions clothes() {
  ShadingOptions s;
  const glm::vec3 shirt(0.78f, 0.22f, 0.18f), trousers(0.16f, 0.20f, 0.42f),
      shoes(0.12f, 0.10f, 0.09f);
  for (BodyPart p : {BodyPart::TORSO, BodyPart::LEFT_UPPER_ARM, BodyPart::RIGHT_UPPER_ARM})
    s.colours[index(p)] = shirt;
  for (BodyPart p : {BodyPart::LEFT_THIGH, BodyPart::RIGHT_THIGH, BodyPart::LEFT_SHIN,
                     BodyPart::RIGHT_SHIN})
    s.colours[index(p)] = trousers;
  for (BodyPart p : {BodyPart::LEFT_FOOT, BodyPart::RIGHT_FOOT}) s.colours[index(p)] = shoes;
  return s;
}

// A well-mixed 64-bit value from the seed and the frame index (splitmix64's finaliser).
std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

bool SceneOptions::Check() const {
  return std::isfinite(speed) && speed > 0.0 && speed <= 100.0 && std::isfinite(lead_in) &&
         lead_in >= 0.0 && sensor_noise >= 0.0f &&
         sensor_noise <= 100.0f && clothing_jitter >= 0.0f && clothing_jitter <= 200.0f &&
         lighting >= 0.0f && lighting <= 0.9f;
}

SyntheticScene::SyntheticScene(BodyModel body, Motion motion, cv::Mat background,
                               const SceneOptions& options)
    : body_(std::move(body)), motion_(std::move(motion)), options_(options), shading_(clothes()) {
  if (!options_.Check()) throw std::invalid_argument("invalid scene options");
  if (motion_.poses.empty()) throw std::invalid_argument("the motion has no poses");
  if (!background.empty() && background.type() != CV_8UC3)
    throw std::invalid_argument("the background must be an 8-bit RGB image");
  background_source_ = background;

  std::mt19937 rng(options_.seed);
  // Where each vertex is in each wave: its rest position along a random direction, plus a
  // random phase per wave.
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<double> phase(0.0, kTwoPi);
  jitter_phase_.resize(body_.vertices.size() * kJitterHz.size());
  for (size_t w = 0; w < kJitterHz.size(); ++w) {
    const glm::vec3 direction = glm::normalize(glm::vec3(gauss(rng), gauss(rng), gauss(rng)));
    const double offset = phase(rng);
    for (size_t v = 0; v < body_.vertices.size(); ++v)
      jitter_phase_[v * kJitterHz.size() + w] = static_cast<float>(
          kTwoPi * glm::dot(body_.vertices[v], direction) / kJitterWavelength[w] + offset);
  }
  light_phase_ = {phase(rng), phase(rng)};
  noise_.resize(kNoiseSamples);
  for (std::int16_t& n : noise_)
    n = static_cast<std::int16_t>(std::clamp(gauss(rng) * kNoiseScale, -32000.0f, 32000.0f));

  mesh_.triangles = body_.triangles;
  mesh_.triangle_parts = body_.triangle_parts;
}

double SyntheticScene::duration() const {
  return options_.loop ? std::numeric_limits<double>::infinity()
                       : options_.lead_in + motion_.duration() / options_.speed;
}

void SyntheticScene::jitter(double time, PosedBody& posed) const {
  if (options_.clothing_jitter <= 0.0f) return;
  const size_t waves = kJitterHz.size();
  std::array<float, 3> temporal;
  for (size_t w = 0; w < waves; ++w) temporal[w] = static_cast<float>(kTwoPi * kJitterHz[w] * time);
  for (size_t v = 0; v < posed.vertices.size(); ++v) {
    float offset = 0.0f;
    for (size_t w = 0; w < waves; ++w)
      offset += kJitterShare[w] * std::sin(jitter_phase_[v * waves + w] + temporal[w]);
    posed.vertices[v] += posed.normals[v] * (options_.clothing_jitter * offset);
  }
}

const cv::Mat& SyntheticScene::backgroundFor(cv::Size size) {
  if (background_.size() != size) {
    if (background_source_.empty())
      background_ = cv::Mat(size, CV_8UC3, cv::Scalar(128, 128, 128));
    else
      cv::resize(background_source_, background_, size, 0, 0,
                 background_source_.cols > size.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  return background_;
}

void SyntheticScene::composite(double time, std::uint64_t frame_index, cv::Size size,
                               const cv::Mat* shaded, cv::Mat& rgb) {
  // The body (if any) over the background, under the light of the moment, through a noisy
  // sensor.
  const cv::Mat& background = backgroundFor(size);
  rgb.create(size, CV_8UC3);
  const float gain = static_cast<float>(
      1.0 + options_.lighting * (0.6 * std::sin(kTwoPi * time / 7.3 + light_phase_[0]) +
                                 0.4 * std::sin(kTwoPi * time / 12.7 + light_phase_[1])));
  const float noise_scale = options_.sensor_noise / kNoiseScale;
  size_t cursor = mix(options_.seed, frame_index) % kNoiseSamples;
  for (int y = 0; y < size.height; ++y) {
    const cv::Vec4b* body = shaded ? shaded->ptr<cv::Vec4b>(y) : nullptr;
    const cv::Vec3b* back = background.ptr<cv::Vec3b>(y);
    cv::Vec3b* out = rgb.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size.width; ++x) {
      const bool on_body = body && body[x][3];
      for (int c = 0; c < 3; ++c) {
        const float value = on_body ? body[x][c] : back[x][c];
        const float noisy = gain * value + noise_scale * noise_[cursor];
        cursor = cursor + 1 == kNoiseSamples ? 0 : cursor + 1;
        out[x][c] = cv::saturate_cast<std::uint8_t>(noisy);
      }
    }
  }
}

bool SyntheticScene::render(double time, std::uint64_t frame_index, const Camera& camera,
                            Renderer& renderer, cv::Mat& rgb, SceneTruth& truth) {
  const cv::Size size(camera.intrinsics.width, camera.intrinsics.height);
  if (time < options_.lead_in) {
    composite(time, frame_index, size, nullptr, rgb);
    truth = SceneTruth();
    return true;
  }
  const double motion_time = (time - options_.lead_in) * options_.speed;
  if (!options_.loop && motion_time > motion_.duration() + 1e-9) return false;

  truth.present = true;
  truth.motion_time = motion_time;
  truth.pose = samplePose(motion_, motion_time, options_.loop);
  poseBody(body_, truth.pose, posed_);
  jitter(time, posed_);
  mesh_.vertices = posed_.vertices;
  mesh_.normals = posed_.normals;

  const cv::Mat shaded = renderer.renderShaded(mesh_, camera, shading_);
  const cv::Mat part_ids = renderer.renderPartIds(mesh_, camera);
  composite(time, frame_index, size, &shaded, rgb);

  // The truth, in the pose meta's conventions.
  truth.world = posed_.joints;
  const glm::mat4 cam_from_world = camera.camFromWorld();
  const glm::quat cam_rotation = glm::quat_cast(glm::mat3(cam_from_world));
  truth.rotations = truth.pose.rotations;
  truth.rotations[0] = glm::normalize(cam_rotation * truth.pose.rotations[0]);
  truth.root_camera = camera.toCamera(truth.world.positions[0]);
  truth.part_visible = visibleParts(part_ids);
  truth.joint_visible = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const glm::vec3 c = camera.toCamera(truth.world.positions[j]);
    truth.joints_camera[j] = c;
    truth.joints_image[j] = c.z > 0.0f ? camera.projectCamera(c) : glm::vec2(-1.0f);
    const glm::vec2 p = truth.joints_image[j];
    const bool inside = c.z > 0.0f && p.x >= -0.5f && p.y >= -0.5f && p.x < size.width - 0.5f &&
                        p.y < size.height - 0.5f;
    if (inside && truth.part_visible[index(kJointParts[j])]) truth.joint_visible |= 1u << j;
  }
  return true;
}

}  // namespace mocap
