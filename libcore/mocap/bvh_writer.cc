#include "bvh_writer.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <glm/gtc/quaternion.hpp>

namespace mocap {

namespace {

constexpr int kAngleDecimals = 6;  // 1e-6 degree

// Decimals that give lengths to 0.1 µm in `unit`.
int lengthDecimals(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMillimetre:
      return 4;
    case LengthUnit::kCentimetre:
      return 5;
    case LengthUnit::kInch:
      return 6;
    default:
      return 7;
  }
}

// Fixed-point, so that every reader takes it (no exponents); "-0.0000" is written "0.0000".
void appendNumber(std::string& out, double value, int decimals) {
  if (!std::isfinite(value)) throw std::invalid_argument("BVH writer: a value is not finite");
  char text[64];
  const int n = std::snprintf(text, sizeof text, "%.*f", decimals, value);
  if (n <= 0 || n >= static_cast<int>(sizeof text))
    throw std::invalid_argument("BVH writer: a value is out of range");
  const char* start = text;
  if (text[0] == '-') {
    bool zero = true;
    for (const char* c = text + 1; *c; ++c)
      if (*c != '0' && *c != '.') zero = false;
    if (zero) start = text + 1;
  }
  out += start;
}

glm::dquat axisAngle(int axis, double radians) {
  glm::dvec3 v(0.0);
  v[axis] = 1.0;
  return glm::angleAxis(radians, v);
}

// Children of each joint, in the order of the skeleton table.
std::vector<std::vector<int>> childrenOf() {
  std::vector<std::vector<int>> children(kNumJoints);
  for (int j = 1; j < kNumJoints; ++j) children[kJointParents[j]].push_back(j);
  return children;
}

void appendVector(std::string& out, const glm::dvec3& v, int decimals) {
  for (int k = 0; k < 3; ++k) {
    out += ' ';
    appendNumber(out, v[k], decimals);
  }
}

void checkFrames(int frames) {
  if (frames < 0 || frames > kMaxBvhFrames)
    throw std::invalid_argument("BVH writer: " + std::to_string(frames) + " frames (0 to " +
                                std::to_string(kMaxBvhFrames) + " can be written)");
}

}  // namespace

bool BvhWriteOptions::Check() const {
  const bool known_unit = unit == LengthUnit::kMillimetre || unit == LengthUnit::kCentimetre ||
                          unit == LengthUnit::kMetre || unit == LengthUnit::kInch;
  return known_unit && std::isfinite(frame_time) && frame_time >= 1e-6 && frame_time <= 60.0;
}

std::string bvhFramesField(int frames) {
  checkFrames(frames);
  char text[32];
  std::snprintf(text, sizeof text, "%*d", kBvhFramesFieldWidth, frames);
  return text;
}

BvhHeader bvhHeader(const RestSkeleton& skeleton, const BvhWriteOptions& options, int frames) {
  if (!options.Check()) throw std::invalid_argument("BVH writer: invalid frame time or unit");
  checkFrames(frames);
  const double scale = 1.0 / millimetresPerUnit(options.unit);
  const int decimals = lengthDecimals(options.unit);
  const std::vector<std::vector<int>> children = childrenOf();

  BvhHeader header;
  std::string& out = header.text;
  out = "HIERARCHY\n";
  // Depth-first, parents before children, as the skeleton table lists them.
  struct Item {
    int joint;
    bool close;
  };
  std::vector<Item> stack{{0, false}};
  int depth = 0;
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    if (item.close) {
      --depth;
      out += std::string(2 * depth, ' ') + "}\n";
      continue;
    }
    const int j = item.joint;
    const std::string indent(2 * depth, ' ');
    const int parent = kJointParents[j];
    out += indent + (parent < 0 ? "ROOT " : "JOINT ") + std::string(kJointNames[j]) + "\n";
    out += indent + "{\n";
    const glm::dvec3 offset =
        parent < 0 ? glm::dvec3(0.0) : glm::dvec3(skeleton.joints[j] - skeleton.joints[parent]) * scale;
    out += indent + "  OFFSET";
    appendVector(out, offset, decimals);
    out += "\n";
    out += indent + (parent < 0 ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                                : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
    if (children[j].empty()) {
      const glm::dvec3 bone = parent < 0 ? glm::dvec3(0.0) : offset;
      out += indent + "  End Site\n" + indent + "  {\n" + indent + "    OFFSET";
      appendVector(out, bone * 0.5, decimals);
      out += "\n" + indent + "  }\n";
    }
    ++depth;
    stack.push_back({j, true});
    for (auto c = children[j].rbegin(); c != children[j].rend(); ++c) stack.push_back({*c, false});
  }
  out += "MOTION\nFrames: ";
  header.frames_field = out.size();
  out += bvhFramesField(frames);
  char frame_time[64];
  std::snprintf(frame_time, sizeof frame_time, "\nFrame Time: %.9f\n", options.frame_time);
  out += frame_time;
  return header;
}

glm::dvec3 eulerZXYDegrees(const glm::dquat& q) {
  // R = Rz(a)·Rx(b)·Ry(c) has R[2][1] = sin b, R[0][1] = −sin a·cos b, R[1][1] = cos a·cos b
  // (row, column); at cos b = 0 only a ± c is defined, and R[1][0] / R[0][0] = tan(a ± c).
  const glm::dmat3 m = glm::mat3_cast(glm::normalize(q));
  const auto r = [&m](int row, int column) { return m[column][row]; };  // glm is column-major
  const double cos_b = std::hypot(r(0, 1), r(1, 1));
  const double b = std::atan2(r(2, 1), cos_b);
  const double a = cos_b > 1e-12 ? std::atan2(-r(0, 1), r(1, 1)) : std::atan2(r(1, 0), r(0, 0));
  // c from what is left, Ry(c) = Rx(b)ᵀ·Rz(a)ᵀ·R, rather than from R alone: near gimbal lock a
  // is ill-conditioned, and taking c from the rest makes it absorb a's error (the two axes are
  // then nearly the same), so the angles compose back to R to double precision.
  const glm::dmat3 rest = glm::transpose(glm::mat3_cast(axisAngle(0, b))) *
                          glm::transpose(glm::mat3_cast(axisAngle(2, a))) * m;
  const double c = std::atan2(rest[2][0], rest[0][0]);  // Ry(c)[0][2] = sin c, [0][0] = cos c
  return glm::degrees(glm::dvec3(a, b, c));
}

std::string bvhFrameLine(const Pose& pose, const BvhWriteOptions& options) {
  if (!options.Check()) throw std::invalid_argument("BVH writer: invalid frame time or unit");
  const double scale = 1.0 / millimetresPerUnit(options.unit);
  const int decimals = lengthDecimals(options.unit);
  std::string line;
  line.reserve(1024);
  for (int k = 0; k < 3; ++k) {
    if (k) line += ' ';
    appendNumber(line, pose.root[k] * scale, decimals);
  }
  // The channels come joint after joint in the order the hierarchy declares them.
  const std::vector<std::vector<int>> children = childrenOf();
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    const glm::dvec3 zxy = eulerZXYDegrees(glm::dquat(pose.rotations[j]));
    for (int k = 0; k < 3; ++k) {
      line += ' ';
      appendNumber(line, zxy[k], kAngleDecimals);
    }
    for (auto c = children[j].rbegin(); c != children[j].rend(); ++c) stack.push_back(*c);
  }
  line += '\n';
  return line;
}

std::string formatBvh(const RestSkeleton& skeleton, const std::vector<Pose>& poses,
                      const BvhWriteOptions& options) {
  if (poses.empty()) throw std::invalid_argument("BVH writer: a motion without frames");
  std::string text = bvhHeader(skeleton, options, static_cast<int>(poses.size())).text;
  for (const Pose& pose : poses) text += bvhFrameLine(pose, options);
  return text;
}

void writeBvh(const std::string& path, const RestSkeleton& skeleton, const std::vector<Pose>& poses,
              const BvhWriteOptions& options) {
  const std::string text = formatBvh(skeleton, poses, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw MotionError(path, 0, "cannot create the BVH file");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw MotionError(path, 0, "cannot write the BVH file");
}

}  // namespace mocap
