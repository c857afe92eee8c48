// Times loading and posing the body models and reports what the 30 shaped bodies measure.
//
//   body_model_bench            times, then a table of heights and masses
//   body_model_bench --svg F    also writes a front view of 14 of the bodies as an SVG (docs)
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "body/body_model.h"

using namespace mocap;

namespace {

using Clock = std::chrono::steady_clock;

/// A body's outer volume includes the air in its lungs; with it, its density is close to water's.
constexpr double kKgPerLitre = 1.0;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// The colour of each body part in the SVG.
const char* partColour(BodyPart part) {
  static const char* const kColours[kNumBodyParts] = {
      "#e8c07d", "#6c8ebf", "#d66a6a", "#e89a6a", "#f0d060", "#6ad6a0",
      "#6ab0d6", "#a0e060", "#b07ad6", "#d67ab0", "#7a7ad6", "#9a6ad6", "#d6a07a", "#70c0c0"};
  return kColours[index(part)];
}

/// A front view (orthographic, looking along −z) of some bodies side by side, coloured by part:
/// a picture of the size range for the docs, not a renderer. Front-facing triangles only, one SVG
/// path per part drawn back to front (parts barely overlap in the rest pose).
void writeSvg(const std::string& path, const std::vector<BodyModel>& bodies) {
  const float scale = 0.15f;  // px per mm
  const float gap = 20.0f, margin = 24.0f;
  float width = gap, height = 0.0f;
  std::vector<float> offsets;
  for (const BodyModel& b : bodies) {
    float lo = 1e9f, hi = -1e9f;
    for (const glm::vec3& v : b.vertices) lo = std::min(lo, v.x), hi = std::max(hi, v.x), height = std::max(height, v.y);
    offsets.push_back(width - lo * scale);
    width += (hi - lo) * scale + gap;
  }
  height = height * scale + gap + margin;
  std::ofstream out(path);
  out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << static_cast<int>(width) << "' height='"
      << static_cast<int>(height) << "'>\n<rect width='100%' height='100%' fill='white'/>\n";
  char buffer[64];
  for (size_t i = 0; i < bodies.size(); ++i) {
    const BodyModel& b = bodies[i];
    std::array<std::string, kNumBodyParts> paths;
    std::array<float, kNumBodyParts> depth{};
    std::array<int, kNumBodyParts> count{};
    for (size_t t = 0; t < b.triangles.size(); ++t) {
      const auto& tri = b.triangles[t];
      const glm::vec3 n = glm::cross(b.vertices[tri[1]] - b.vertices[tri[0]], b.vertices[tri[2]] - b.vertices[tri[0]]);
      if (n.z <= 0.0f) continue;
      const int p = index(b.triangle_parts[t]);
      for (int k = 0; k < 3; ++k) {
        const glm::vec3& v = b.vertices[tri[k]];
        std::snprintf(buffer, sizeof buffer, "%c%.1f %.1f", k ? 'L' : 'M', offsets[i] + v.x * scale,
                      height - margin - v.y * scale);
        paths[p] += buffer;
        depth[p] += v.z;
      }
      paths[p] += 'Z';
      count[p] += 3;
    }
    std::array<int, kNumBodyParts> order;
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int x, int y) {
      return depth[x] / std::max(1, count[x]) < depth[y] / std::max(1, count[y]);
    });
    for (int p : order)
      if (!paths[p].empty())
        out << "<path fill='" << partColour(static_cast<BodyPart>(p)) << "' d='" << paths[p] << "'/>\n";
    out << "<text x='" << offsets[i] << "' y='" << height - 8.0f
        << "' font-size='12' font-family='sans-serif' text-anchor='middle'>" << b.size.name << "</text>\n";
  }
  out << "</svg>\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string svg;
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--svg") && i + 1 < argc) svg = argv[++i];

  try {
    auto start = Clock::now();
    const BodyModel first = loadBodyModel(kDefaultBodyName);
    std::printf("loadBodyModel(\"%s\") from nothing: %.1f ms\n", kDefaultBodyName, msSince(start));

    start = Clock::now();
    const BodyModelLoader loader;
    std::printf("BodyModelLoader (shared assets):  %.1f ms\n", msSince(start));

    std::vector<BodyModel> bodies;
    double total_ms = 0.0, worst_ms = 0.0;
    for (const std::string& name : loader.names()) {
      start = Clock::now();
      bodies.push_back(loader.load(name));
      const double ms = msSince(start);
      total_ms += ms;
      worst_ms = std::max(worst_ms, ms);
    }
    std::printf("loader.load(name): mean %.1f ms, worst %.1f ms over %zu bodies\n", total_ms / bodies.size(), worst_ms,
                bodies.size());
    std::printf("mesh: %zu vertices, %zu triangles\n\n", first.vertices.size(), first.triangles.size());

    // Posing: a pose that bends most joints, so no skinning shortcut applies.
    Pose pose = Pose::rest(first.skeleton);
    for (int j = 0; j < kNumJoints; ++j)
      pose.rotations[j] = glm::angleAxis(glm::radians(10.0f + j), glm::normalize(glm::vec3(1.0f, 0.5f, 0.2f * j)));
    PosedBody posed;
    poseBody(first, pose, posed);
    const int rounds = 20000;
    start = Clock::now();
    for (int i = 0; i < rounds; ++i) {
      pose.root.x = static_cast<float>(i & 7);
      poseBody(first, pose, posed);
    }
    const double pose_us = msSince(start) * 1000.0 / rounds;
    std::vector<glm::vec3> skinned;
    const auto matrices = skinningMatrices(first.skeleton, forwardKinematics(first.skeleton, pose));
    start = Clock::now();
    for (int i = 0; i < rounds; ++i) skinVertices(first, matrices, skinned);
    const double skin_us = msSince(start) * 1000.0 / rounds;
    std::printf("poseBody (FK + skinning + normals): %.2f us; skinVertices alone: %.2f us\n\n", pose_us, skin_us);

    std::printf("%-4s %-8s %8s %10s %10s %7s %9s %9s %9s\n", "id", "name", "table_cm", "makehuman", "mesh_cm",
                "diff%", "proxy_L", "body_L", "mass_kg");
    for (const BodyModel& b : bodies) {
      float top = 0.0f;
      for (const glm::vec3& v : b.vertices) top = std::max(top, v.y);
      const double litres = meshVolume(b.vertices, b.triangles) * 1e-6;
      std::printf("%-4s %-8s %8.1f %10.1f %10.1f %+7.2f %9.1f %9.1f %9.1f\n", b.size.id.c_str(),
                  b.size.name.c_str(), b.size.height_cm, b.measured_height_mm / 10.0, top / 10.0,
                  100.0 * (top / 10.0 - b.size.height_cm) / b.size.height_cm, litres, b.body_volume_litres,
                  b.body_volume_litres * kKgPerLitre);
    }
    if (!svg.empty()) {
      std::vector<BodyModel> picked;
      for (const BodyModel& b : bodies)
        for (const char* name : {"A7", "A5", "B5", "A3", "11AT", "9AR", "11BR", "5AP", "boy150", "girl140", "boy130",
                                 "girl120", "boy110", "girl100"})
          if (b.size.name == name) picked.push_back(b);
      writeSvg(svg, picked);
      std::printf("\nwrote %s\n", svg.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
