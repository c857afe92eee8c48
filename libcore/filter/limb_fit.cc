#include "limb_fit.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <glm/gtc/quaternion.hpp>

#include "util/target_clones.h"

namespace mocap {

bool LimbFitOptions::Check() const {
  return coarser >= 0 && prior_sigma > 0.0 && depth_prior_sigma > 0.0 && first_step > 0.0 && first_step < 1.0 &&
         rounds >= 1 && rounds <= 8 && passes >= 1 && passes <= 8 && inside_floor >= 0.0 && inside_floor <= 100.0 &&
         scan_directions >= 0 && scan_directions <= 72;
}

namespace {

bool descends(int joint, int ancestor) {
  for (int j = joint; j >= 0; j = kJointParents[j])
    if (j == ancestor) return true;
  return false;
}

}  // namespace

LimbFit::LimbFit(const BodyModel& body, const Camera& camera, const LimbFitOptions& options)
    : body_(body), camera_(camera), options_(options) {
  if (!options_.Check()) throw std::invalid_argument("invalid limb fit options");
  const std::array<std::array<Joint, 3>, 4> chains = {{
      {Joint::LEFT_ARM, Joint::LEFT_FORE_ARM, Joint::LEFT_HAND},
      {Joint::RIGHT_ARM, Joint::RIGHT_FORE_ARM, Joint::RIGHT_HAND},
      {Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT},
      {Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT},
  }};
  const std::size_t n = body_.vertices.size();
  // which limbs move each triangle (a bit a limb)
  std::vector<std::uint8_t> touches(body_.triangles.size(), 0);
  for (std::size_t l = 0; l < limbs_.size(); ++l) {
    Limb& limb = limbs_[l];
    limb.upper = index(chains[l][0]);
    limb.lower = index(chains[l][1]);
    limb.end = index(chains[l][2]);
    limb.leg = chains[l][0] == Joint::LEFT_UP_LEG || chains[l][0] == Joint::RIGHT_UP_LEG;
    for (int j = 0; j < kNumJoints; ++j)
      if (descends(j, limb.upper)) limb.joints.push_back(j);
    std::vector<bool> moved(n, false);
    for (std::size_t v = 0; v < n; ++v)
      for (int k = 0; k < 4; ++k)
        if (body_.skin_weights[v][k] > 0.0f && descends(body_.skin_joints[v][k], limb.upper)) moved[v] = true;
    for (std::size_t v = 0; v < n; ++v)
      if (moved[v]) limb.vertices.push_back(static_cast<std::uint32_t>(v));
    for (std::size_t t = 0; t < body_.triangles.size(); ++t) {
      const auto& tri = body_.triangles[t];
      if (moved[tri[0]] || moved[tri[1]] || moved[tri[2]]) touches[t] |= static_cast<std::uint8_t>(1u << l);
    }
  }
  for (std::size_t t = 0; t < body_.triangles.size(); ++t) {
    const auto i = static_cast<std::uint32_t>(t);
    if (!touches[t]) core_triangles_.push_back(i);
    for (std::size_t l = 0; l < limbs_.size(); ++l) {
      if (touches[t] & (1u << l)) limbs_[l].triangles.push_back(i);
      else if (touches[t]) limbs_[l].others.push_back(i);
    }
  }
  for (std::size_t v = 0; v < n; ++v) all_vertices_.push_back(static_cast<std::uint32_t>(v));
  for (std::size_t t = 0; t < body_.triangles.size(); ++t) all_triangles_.push_back(static_cast<std::uint32_t>(t));
  world_.resize(n);
  pixels_.resize(n);
}

void LimbFit::setOptions(const LimbFitOptions& options) {
  if (!options.Check()) throw std::invalid_argument("invalid limb fit options");
  options_ = options;
}

void LimbFit::begin(const Pose& pose, const Placement& placement, const Observation& obs, int level) {
  if (level < 0 || level >= static_cast<int>(obs.levels.size()))
    throw std::invalid_argument("LimbFit: no such level");
  const ObservedLevel& ol = obs.levels[level];
  frame_.level = &ol;
  // The body seen from where the person is, as the estimate's joints are (TreeFilter), not the
  // tree's canonical view moved and scaled: off the camera's axis the two differ.
  frame_.seen = ObservedPlacement::make(camera_, pose.root, placement, obs.working);
  // observed working pixel → level pixel (the tree's map for a "tree level" the working size)
  frame_.map = LevelMap::make(Placement{}, obs.working, obs.working, obs, level);
  // as TreeFilter::evaluate: per level pixel, on the coarsest level's scale
  frame_.normaliser = static_cast<double>(obs.levels[0].width()) / ol.width() /
                      (static_cast<double>(ol.width()) * ol.height());
  const int w = ol.width(), h = ol.height();
  if (w != level_size_.width || h != level_size_.height) {
    level_size_ = cv::Size(w, h);
    margin_x_ = w / 2;
    margin_y_ = h / 2;
    grid_w_ = w + 2 * margin_x_;
    grid_h_ = h + 2 * margin_y_;
    static_.assign(static_cast<std::size_t>(grid_w_) * grid_h_, 0);
    core_static_.assign(static_.size(), 0);
    stamps_.assign(static_.size(), 0);
    costs_.assign(static_.size(), 0.0f);
    generation_ = 0;
    static_y0_ = static_y1_ = 0;
  }
  // What each pixel of the grid adds, and Σ over the observed silhouette of its weights (the
  // cost of covering nothing), both with the inside floor.
  const float floor = static_cast<float>(options_.inside_floor);
  const float outside = ol.outsideWeight();
  frame_.inside = 0.0;
  for (int gy = 0; gy < grid_h_; ++gy) {
    float* row = &costs_[static_cast<std::size_t>(gy) * grid_w_];
    const int y = gy - margin_y_;
    // beyond the level: charged only when every edge it lies beyond is in the frame
    const bool charged_row = y < 0 ? ol.chargedAbove() : y >= h ? ol.chargedBelow() : true;
    std::fill(row, row + margin_x_, charged_row && ol.chargedLeft() ? outside : 0.0f);
    std::fill(row + margin_x_ + w, row + grid_w_, charged_row && ol.chargedRight() ? outside : 0.0f);
    if (y < 0 || y >= h) {
      std::fill(row + margin_x_, row + margin_x_ + w, charged_row ? outside : 0.0f);
      continue;
    }
    for (int x = 0; x < w; ++x) {
      const float v = static_cast<float>(ol.rowSum(y, x, x + 1));  // −w inside the observed silhouette
      const float c = v < 0.0f ? std::min(v, -floor) : v;
      row[margin_x_ + x] = c;
      if (c < 0.0f) frame_.inside -= c;
    }
  }
}

void LimbFit::skin(const Pose& pose, const std::vector<std::uint32_t>& vertices) {
  skinVertices(body_, skinningMatrices(body_.skeleton, forwardKinematics(body_.skeleton, pose)), vertices, world_);
  project(vertices);
}

void LimbFit::beginLimb(const JointTransforms& transforms) {
  limb_transforms_ = transforms;
  limb_skinning_ = skinningMatrices(body_.skeleton, transforms);
}

void LimbFit::skinLimb(const Pose& pose, const Limb& limb) {
  for (const int j : limb.joints) {
    forwardKinematicsJoint(body_.skeleton, pose, j, limb_transforms_);
    limb_skinning_[j] = skinningMatrix(body_.skeleton, limb_transforms_, j);
  }
  skinVertices(body_, limb_skinning_, limb.vertices, world_);
  project(limb.vertices);
}

void LimbFit::project(const std::vector<std::uint32_t>& vertices) {
  const glm::mat4 cam = camera_.camFromWorld();
  const PinholeIntrinsics& k = frame_.seen.observer.intrinsics;
  for (std::uint32_t i : vertices) {
    const glm::vec3 c = frame_.seen.toObserved(glm::vec3(cam * glm::vec4(world_[i], 1.0f)));
    const double z = std::max(c.z, 1.0f);
    const double u = k.fx * c.x / z + k.cx, v = k.fy * c.y / z + k.cy;
    pixels_[i] = glm::vec2(static_cast<float>(frame_.map.ax * u + frame_.map.bx + margin_x_),
                           static_cast<float>(frame_.map.ay * v + frame_.map.by + margin_y_));
  }
}

void LimbFit::clearStatic() {
  if (static_y1_ > static_y0_)
    std::memset(&static_[static_cast<std::size_t>(static_y0_) * grid_w_], 0,
                static_cast<std::size_t>(static_y1_ - static_y0_) * grid_w_);
  static_y0_ = grid_h_;
  static_y1_ = 0;
}

double LimbFit::drawStatic(const std::vector<std::uint32_t>& triangles) {
  clearStatic();
  if (core_y1_ > core_y0_) {
    const std::size_t from = static_cast<std::size_t>(core_y0_) * grid_w_;
    std::memcpy(&static_[from], &core_static_[from], static_cast<std::size_t>(core_y1_ - core_y0_) * grid_w_);
  }
  static_y0_ = core_y0_;
  static_y1_ = core_y1_;
  return core_sum_ + rasterise(triangles, true);
}

// An AVX2 clone (util/target_clones.h): SSE4.1's roundss rounds each row's ends in one
// instruction, a quarter of a try's time.
MOCAP_TARGET_CLONES("avx2")
double LimbFit::rasterise(const std::vector<std::uint32_t>& triangles, bool into_static) {
  double sum = 0.0;
  if (!into_static && ++generation_ == 0) {  // wrapped round: no stamp may look current
    std::fill(stamps_.begin(), stamps_.end(), 0);
    generation_ = 1;
  }
  const std::uint32_t gen = generation_;
  const float max_x = static_cast<float>(grid_w_ - 1), max_y = static_cast<float>(grid_h_ - 1);
  for (std::uint32_t t : triangles) {
    const auto& tri = body_.triangles[t];
    glm::vec2 a = pixels_[tri[0]], b = pixels_[tri[1]], c = pixels_[tri[2]];
    // The mesh is closed and consistently wound: each pixel of its silhouette is covered by a
    // face turned towards the camera and one turned away, so one winding is enough (half the
    // triangles; proxy741's small eye and mouth openings are all it misses).
    if ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x) > 0.0f) continue;
    if (a.y > b.y) std::swap(a, b);
    if (b.y > c.y) std::swap(b, c);
    if (a.y > b.y) std::swap(a, b);
    if (!(c.y - a.y > 1e-6f)) continue;
    // the pixel centres inside, row by row (the renderer's rule but for edges through a centre)
    const int y0 = static_cast<int>(std::ceil(std::max(a.y, 0.0f)));
    const int y1 = static_cast<int>(std::floor(std::min(c.y, max_y)));
    if (y1 < y0) continue;
    const float slope_ac = (c.x - a.x) / (c.y - a.y);
    const float slope_ab = b.y > a.y ? (b.x - a.x) / (b.y - a.y) : 0.0f;
    const float slope_bc = c.y > b.y ? (c.x - b.x) / (c.y - b.y) : 0.0f;
    for (int y = y0; y <= y1; ++y) {
      const float fy = static_cast<float>(y);
      const float x_long = a.x + (fy - a.y) * slope_ac;
      const float x_short = fy < b.y ? a.x + (fy - a.y) * slope_ab : b.x + (fy - b.y) * slope_bc;
      const float xl = std::max(std::min(x_long, x_short), 0.0f);
      const float xr = std::min(std::max(x_long, x_short), max_x);
      const int x0 = static_cast<int>(std::ceil(xl)), x1 = static_cast<int>(std::floor(xr));
      if (x1 < x0) continue;
      const std::size_t row = static_cast<std::size_t>(y) * grid_w_;
      if (into_static) {
        static_y0_ = std::min(static_y0_, y);
        static_y1_ = std::max(static_y1_, y + 1);
        for (int x = x0; x <= x1; ++x) {
          std::uint8_t& s = static_[row + x];
          if (s) continue;
          s = 1;
          sum += costs_[row + x];
        }
      } else {
        for (int x = x0; x <= x1; ++x) {
          if (static_[row + x]) continue;
          std::uint32_t& s = stamps_[row + x];
          if (s == gen) continue;
          s = gen;
          sum += costs_[row + x];
        }
      }
    }
  }
  return sum;
}

double LimbFit::drawnDistance() {
  clearStatic();
  const double sum = rasterise(all_triangles_, true);
  clearStatic();
  return (frame_.inside + sum) * frame_.normaliser;
}

double LimbFit::distance(const Pose& pose, const Placement& placement, const Observation& obs, int level) {
  begin(pose, placement, obs, level);
  skin(pose, all_vertices_);
  return drawnDistance();
}

Pose LimbFit::carryLimbs(const Pose& start, const Pose& last, const Placement& placement, const Observation& obs,
                         int level, int* evaluations) {
  // One frame set-up for all the drawings (the root, and so the view, is the same in each);
  // each limb carried moves only its own vertices.
  Pose pose = start;
  double best = distance(pose, placement, obs, level);
  int draws = 1;
  for (const Limb& limb : limbs_) {
    Pose carried = pose;
    carried.rotations[limb.upper] = last.rotations[limb.upper];
    carried.rotations[limb.lower] = last.rotations[limb.lower];
    skin(carried, limb.vertices);
    const double d = drawnDistance();
    ++draws;
    if (d < best) {
      best = d;
      pose = carried;
    } else {
      skin(pose, limb.vertices);
    }
  }
  if (evaluations) *evaluations += draws;
  return pose;
}

Pose LimbFit::fit(const Pose& start, const Placement& placement, const Observation& obs, int level,
                  double likelihood_sigma, LimbFitResult* result) {
  if (!(likelihood_sigma > 0.0)) throw std::invalid_argument("LimbFit: the likelihood's sigma must be positive");
  LimbFitResult r;
  Pose pose = start;
  begin(pose, placement, obs, level);
  skin(pose, all_vertices_);
  const double inside = frame_.inside;
  // the core's static mask, once: no limb moves it
  clearStatic();
  core_sum_ = rasterise(core_triangles_, true);
  core_y0_ = static_y0_;
  core_y1_ = static_y1_;
  if (core_y1_ > core_y0_) {
    const std::size_t from = static_cast<std::size_t>(core_y0_) * grid_w_;
    std::memcpy(&core_static_[from], &static_[from], static_cast<std::size_t>(core_y1_ - core_y0_) * grid_w_);
  }
  const double inv_2s2 = 0.5 / (likelihood_sigma * likelihood_sigma);
  const double inv_2p2 = 0.5 / (options_.prior_sigma * options_.prior_sigma);
  const double inv_2d2 = 0.5 / (options_.depth_prior_sigma * options_.depth_prior_sigma);
  // the observing camera's centre in the tree's world
  const glm::vec3 eye =
      glm::vec3(glm::inverse(camera_.camFromWorld()) * glm::vec4(frame_.seen.toCanonical(glm::vec3(0.0f)), 1.0f));

  // One limb: the search from where it is, and with `scan` first its upper bone all round.
  const auto fitLimb = [&](const Limb& limb, bool scan) {
    const bool in_depth = limb.leg ? options_.swing_legs_in_depth : options_.swing_in_depth;
    const double static_sum = drawStatic(limb.others);
    const JointTransforms t = forwardKinematics(body_.skeleton, pose);
    beginLimb(t);
    const glm::quat wp = t.rotations[kJointParents[limb.upper]], wu = t.rotations[limb.upper];
    const glm::quat lu = pose.rotations[limb.upper], ll = pose.rotations[limb.lower];
    // Two axes a bone: the line of sight (a swing within the image) and the one across both
    // the bone and the line of sight (a swing towards or away from the camera).
    const glm::vec3 sight = glm::normalize(t.positions[limb.upper] - eye);
    const auto across = [&](int from, int to) {
      const glm::vec3 c = glm::cross(t.positions[to] - t.positions[from], sight);
      const float len = glm::length(c);
      return len > 1e-3f ? c / len : glm::vec3(0.0f, 1.0f, 0.0f);
    };
    const std::array<glm::vec3, 4> axes = {sight, across(limb.upper, limb.lower), sight,
                                           across(limb.lower, limb.end)};
    std::array<double, 4> theta{};
    // the pose with the limb swung by `th`: a swing in the world frame at the joint,
    // local' = parent⁻¹ · swing · parent · local
    const auto swung = [&](const std::array<double, 4>& th) {
      Pose p = pose;
      const glm::quat du = glm::angleAxis(static_cast<float>(th[0]), axes[0]) *
                           glm::angleAxis(static_cast<float>(th[1]), axes[1]);
      const glm::quat dl = glm::angleAxis(static_cast<float>(th[2]), axes[2]) *
                           glm::angleAxis(static_cast<float>(th[3]), axes[3]);
      p.rotations[limb.upper] = glm::normalize(glm::inverse(wp) * du * wp * lu);
      p.rotations[limb.lower] = glm::normalize(glm::inverse(wu) * dl * wu * ll);
      return p;
    };
    // a try's cost, and its distance: the whole body's (the rest is in the static mask)
    struct Try {
      double cost, distance;
    };
    const auto cost = [&](const std::array<double, 4>& th) {
      skinLimb(swung(th), limb);
      const double d = (inside + static_sum + rasterise(limb.triangles, false)) * frame_.normaliser;
      ++r.evaluations;
      // axes 0 and 2 swing within the image, 1 and 3 in depth
      const double prior = (th[0] * th[0] + th[2] * th[2]) * inv_2p2 + (th[1] * th[1] + th[3] * th[3]) * inv_2d2;
      return Try{d * d * inv_2s2 + prior, d};
    };
    Try best = cost(theta);
    if (&limb == &limbs_.front() && !scan) r.distance_before = best.distance;
    const auto search = [&] {
      double step = options_.first_step;
      for (int round = 0; round < options_.rounds; ++round, step *= 0.5) {
        for (int pass = 0; pass < options_.passes; ++pass) {
          bool improved = false;
          for (int k = 0; k < 4; k += in_depth ? 1 : 2) {
            // both ways, the better taken: a limb swung across another part costs little there
            // (it is hidden in its silhouette), a local minimum the first improvement runs into
            std::array<double, 4> up = theta, down = theta;
            up[k] += step;
            down[k] -= step;
            const Try tu = cost(up), td = cost(down);
            const Try& better = tu.cost < td.cost ? tu : td;
            if (better.cost < best.cost - 1e-9) {
              best = better;
              theta = tu.cost < td.cost ? up : down;
              improved = true;
            }
          }
          if (!improved) break;
        }
      }
    };
    if (scan) {
      // the upper bone turned by each of n angles round the line of sight, the rest of the limb
      // with it (in (−π, π]: the prior's θ); the search from the best if it beats where the limb is
      const int n = options_.scan_directions;
      bool found = false;
      for (int i = 1; i < n; ++i) {
        const double around = 2.0 * M_PI * i / n;
        const std::array<double, 4> th = {around > M_PI ? around - 2.0 * M_PI : around, 0.0, 0.0, 0.0};
        const Try t = cost(th);
        if (t.cost < best.cost - 1e-9) {
          best = t;
          theta = th;
          found = true;
        }
      }
      if (found) search();
    } else {
      search();
    }
    // keep the best swing, and the limb's vertices there for the next limb's static mask
    pose = swung(theta);
    skinLimb(pose, limb);
    r.distance_after = best.distance;
  };
  for (const Limb& limb : limbs_) fitLimb(limb, false);
  // A second sweep: each limb tried all round, and searched again from a direction that fits
  // better (its prior now around the first sweep's fit).
  if (options_.scan_directions > 0)
    for (const Limb& limb : limbs_)
      if (!limb.leg || options_.scan_legs) fitLimb(limb, true);
  if (result) *result = r;
  return pose;
}

}  // namespace mocap
