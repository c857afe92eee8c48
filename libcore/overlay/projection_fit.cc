#include "overlay/projection_fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mocap {

namespace {

// Least-squares line value = slope·coordinate + offset.
struct AxisFit {
  double slope = 0.0, offset = 0.0;
  bool conditioned = false;
};

AxisFit fitAxis(const std::vector<double>& coordinate, const std::vector<double>& value,
                double min_spread) {
  const double n = static_cast<double>(coordinate.size());
  double mean_c = 0.0, mean_v = 0.0;
  for (size_t i = 0; i < coordinate.size(); ++i) {
    mean_c += coordinate[i];
    mean_v += value[i];
  }
  mean_c /= n;
  mean_v /= n;
  double var = 0.0, cov = 0.0;
  for (size_t i = 0; i < coordinate.size(); ++i) {
    const double dc = coordinate[i] - mean_c;
    var += dc * dc;
    cov += dc * (value[i] - mean_v);
  }
  AxisFit fit;
  fit.conditioned = var / n >= min_spread * min_spread;
  fit.slope = fit.conditioned ? cov / var : 0.0;
  fit.offset = mean_v - fit.slope * mean_c;
  return fit;
}

// The offset that best fits the points with a given slope.
double offsetFor(double slope, const std::vector<double>& coordinate,
                 const std::vector<double>& value) {
  double sum = 0.0;
  for (size_t i = 0; i < coordinate.size(); ++i) sum += value[i] - slope * coordinate[i];
  return sum / static_cast<double>(coordinate.size());
}

}  // namespace

bool ProjectionFitOptions::Check() const {
  return std::isfinite(min_depth_mm) && min_depth_mm > 0.0 && std::isfinite(min_spread) &&
         min_spread > 0.0;
}

std::optional<ProjectionFit> fitProjection(const std::vector<glm::vec3>& camera_points,
                                           const std::vector<glm::vec2>& pixels, int width,
                                           int height, const ProjectionFitOptions& options) {
  if (camera_points.size() != pixels.size())
    throw std::invalid_argument("fitProjection: as many pixels as points are needed");
  if (!options.Check()) throw std::invalid_argument("fitProjection: invalid options");

  std::vector<double> a, b, u, v;  // a = x/z, b = y/z
  for (size_t i = 0; i < camera_points.size(); ++i) {
    const glm::vec3& p = camera_points[i];
    const glm::vec2& q = pixels[i];
    if (!(p.z >= options.min_depth_mm) || !std::isfinite(p.x) || !std::isfinite(p.y) ||
        !std::isfinite(p.z) || !std::isfinite(q.x) || !std::isfinite(q.y))
      continue;
    a.push_back(p.x / p.z);
    b.push_back(p.y / p.z);
    u.push_back(q.x);
    v.push_back(q.y);
  }
  if (a.size() < 3) return std::nullopt;

  AxisFit x = fitAxis(a, u, options.min_spread);
  AxisFit y = fitAxis(b, v, options.min_spread);
  if (!x.conditioned && !y.conditioned) return std::nullopt;
  ProjectionFit fit;
  if (!x.conditioned) {
    x.slope = y.slope;
    x.offset = offsetFor(x.slope, a, u);
    fit.square_pixels_assumed = true;
  } else if (!y.conditioned) {
    y.slope = x.slope;
    y.offset = offsetFor(y.slope, b, v);
    fit.square_pixels_assumed = true;
  }
  if (!(std::isfinite(x.slope) && std::isfinite(y.slope) && x.slope > 0.0 && y.slope > 0.0))
    return std::nullopt;

  fit.intrinsics.width = width;
  fit.intrinsics.height = height;
  fit.intrinsics.fx = static_cast<float>(x.slope);
  fit.intrinsics.fy = static_cast<float>(y.slope);
  fit.intrinsics.cx = static_cast<float>(x.offset);
  fit.intrinsics.cy = static_cast<float>(y.offset);
  fit.points = static_cast<int>(a.size());
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double du = x.slope * a[i] + x.offset - u[i];
    const double dv = y.slope * b[i] + y.offset - v[i];
    const double e2 = du * du + dv * dv;
    sum += e2;
    fit.max_px = std::max(fit.max_px, std::sqrt(e2));
  }
  fit.rms_px = std::sqrt(sum / static_cast<double>(a.size()));
  return fit;
}

}  // namespace mocap
