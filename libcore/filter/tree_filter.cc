#include "tree_filter.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>

#include "tree/pose_database.h"
#include "util/lanes.h"
#include "util/target_clones.h"

namespace mocap {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// The signed turn from heading b to heading a (radians), in [−π, π].
double headingChange(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

// Weights that sum to one, and their logarithms.
template <class Particles>
void normaliseWeights(Particles& particles) {
  double total = 0.0;
  for (const auto& p : particles) total += p.weight;
  for (auto& p : particles) {
    p.weight /= total;
    p.log_weight = std::log(p.weight);
  }
}

}  // namespace

bool FilterOptions::Check() const {
  return likelihood_sigma > 0.0 && pose_quantum >= 0.0 && heading_quantum >= 0.0 && prior_floor > 0.0 &&
         prior_floor < 1.0 && part_floor > 0.0 && part_floor < 1.0 &&
         occlusion_factor >= 1.0 && frame_rate > 0.0 &&
         max_survivors >= 1 && max_particles >= 1 && max_particles <= 64 && max_prior_candidates >= 1 &&
         lost_distance > 0.0 && lost_frames >= 1 && min_seen >= 0.0 && min_seen <= 1.0 && turn_smoothing >= 0.0 && turn_smoothing <= 1.0 &&
         redetect_interval >= 0 && redetect_window > 0.0 && redetect_ratio > 0.0 && redetect_turn >= 0.0 &&
         redetect_depth >= 0.0 && redetect_depth_ratio > 0.0 && redetect_turn_ahead >= redetect_turn &&
         redetect_turning >= 0.0 && particle_turn > 0.0 && likelihood_relax >= 0.0 && relax_from >= 0.0 && fit_interval >= 1 &&
         limb_fit.Check();
}

TreeFilter::TreeFilter(const Tree& tree, const RestSkeleton& skeleton, const FilterOptions& options)
    : tree_(tree), skeleton_(skeleton), options_(options), camera_(tree.camera()) {
  if (!options_.Check()) throw std::invalid_argument("invalid filter options");
  canonical_ = cv::Size(camera_.intrinsics.width, camera_.intrinsics.height);

  // Each node's silhouette box and centroid at its level, for placing it over the observation.
  boxes_.resize(tree_.nodeCount());
  for (std::uint32_t n = 0; n < tree_.nodeCount(); ++n) {
    float x0 = 1e9f, x1 = -1e9f;
    double sx = 0, sy = 0, area = 0;
    tree_.forEachSpan(n, [&](int row, int a, int b) {
      x0 = std::min(x0, static_cast<float>(a));
      x1 = std::max(x1, static_cast<float>(b));
      const double len = b - a;
      area += len;
      sx += 0.5 * (a + b - 1) * len;
      sy += row * len;
    });
    NodeBox& box = boxes_[n];
    box.x0 = x0;
    box.x1 = x1;
    box.y0 = static_cast<float>(tree_.silhouetteTop(n));
    box.y1 = static_cast<float>(tree_.silhouetteBottom(n));
    box.area = static_cast<std::uint32_t>(area);
    box.cx = area > 0 ? static_cast<float>(sx / area) : 0.0f;
    box.cy = area > 0 ? static_cast<float>(sy / area) : 0.0f;
  }
  const TreeLevel& top = tree_.level(0);
  top_poses_.reserve(top.node_count);
  top_spread2_.resize(top.node_count);
  for (std::uint32_t i = 0; i < top.node_count; ++i) {
    const std::uint32_t n = top.first_node + i;
    top_poses_.push_back(tree_.pose(n));
    for (int p = 0; p < kNumBodyParts; ++p) {
      const float spread = tree_.poseSpread(n, static_cast<BodyPart>(p));
      top_spread2_[i][p] = spread * spread;
    }
    const float root_spread = tree_.rootRotationSpread(n);
    top_spread2_[i][kNumBodyParts] = root_spread * root_spread;
  }
  // the same nodes' root rotations and their spreads², component by component, for rootTerms
  // (the lanes beyond the last node: the identity and no spread)
  const std::size_t padded = (top.node_count + kLanes - 1) / kLanes * kLanes;
  for (auto& values : top_roots_) values.assign(padded, 0.0f);
  std::fill(top_roots_[0].begin(), top_roots_[0].end(), 1.0f);
  for (std::uint32_t i = 0; i < top.node_count; ++i) {
    const glm::quat& q = top_poses_[i].rotations[0];
    top_roots_[0][i] = q.w;
    top_roots_[1][i] = q.x;
    top_roots_[2][i] = q.y;
    top_roots_[3][i] = q.z;
    top_roots_[4][i] = top_spread2_[i][kNumBodyParts];
  }
}

void TreeFilter::setOptions(const FilterOptions& options) {
  if (!options.Check()) throw std::invalid_argument("invalid filter options");
  options_ = options;
  if (limb_fit_) limb_fit_->setOptions(options.limb_fit);
}

void TreeFilter::reset() {
  particles_.clear();
  scale_ = 0.0;
  bad_frames_ = 0;
  had_pose_ = false;
  turn_ = 0.0;
  tracked_frames_ = 0;
  has_fitted_ = false;
}

std::vector<float> TreeFilter::particleHeadings() const {
  std::vector<float> out;
  for (const Particle& p : particles_) out.push_back(headingOf(p.pose.rotations[0]));
  return out;
}

TreeFilter::Track TreeFilter::saveTrack() const {
  return {particles_, rotations_, log_weights_, scale_, turn_, last_heading_, last_distance_, bad_frames_, had_pose_};
}

void TreeFilter::restoreTrack(const Track& t) {
  particles_ = t.particles;
  rotations_ = t.rotations;
  log_weights_ = t.log_weights;
  scale_ = t.scale;
  turn_ = t.turn;
  last_heading_ = t.last_heading;
  last_distance_ = t.last_distance;
  bad_frames_ = t.bad_frames;
  had_pose_ = t.had_pose;
}

namespace {

// Which edges of the frame the person's box touches: there the box's edge is the frame's, not
// the body's. Where one end of an axis is cut and the other not, align() pins the seen end —
// the head when the feet are cut off, the seen side when one side is — and refine() scales
// about it. Cut at the top or bottom, the box's height is not the body's.
struct Cut {
  bool top, bottom, left, right;
  explicit Cut(const Observation& obs)
      : top(obs.person.y <= 0), bottom(obs.person.y + obs.person.height >= obs.working.height),
        left(obs.person.x <= 0), right(obs.person.x + obs.person.width >= obs.working.width) {}
  bool any() const { return top || bottom || left || right; }
  bool headsTogether() const { return bottom && !top; }  // else the feet together
  bool rightSidesTogether() const { return left && !right; }
  bool leftSidesTogether() const { return right && !left; }  // neither: the centroids together
  bool height() const { return top || bottom; }
};

}  // namespace

void TreeFilter::setBody(const BodyModel& body) {
  body_ = std::make_unique<BodyModel>(body);
  limb_fit_ = std::make_unique<LimbFit>(*body_, camera_, options_.limb_fit);
}

Estimate TreeFilter::step(const Observation& obs, const std::array<bool, kNumBodyParts>* hidden_parts) {
  Estimate e = stepTree(obs, hidden_parts);
  e.tree_pose = e.pose;
  if (!e.has_pose || !options_.fit_limbs || !limb_fit_) {
    has_fitted_ = false;
    return e;
  }
  const int level = std::max(0, static_cast<int>(obs.levels.size()) - 1 - options_.limb_fit.coarser);
  // The full fit every fit_interval frames; between, the last fit's limbs carried alone.
  const bool full = !has_fitted_ || ++frames_since_fit_ >= options_.fit_interval;
  const Pose start = has_fitted_ && (options_.fit_from_last || !full)
                         ? limb_fit_->carryLimbs(e.pose, last_fitted_, e.placement, obs, level, &e.evaluated)
                         : e.pose;
  if (full) {
    LimbFitResult fit;
    e.pose = limb_fit_->fit(start, e.placement, obs, level, options_.likelihood_sigma, &fit);
    e.evaluated += fit.evaluations;
    frames_since_fit_ = 0;
  } else {
    e.pose = start;
  }
  last_fitted_ = e.pose;
  has_fitted_ = true;
  fillJoints(e, obs.working);
  return e;
}

Estimate TreeFilter::stepTree(const Observation& obs, const std::array<bool, kNumBodyParts>* hidden_parts) {
  const bool redetect = options_.redetect_interval > 0 && !particles_.empty() &&
                        ++tracked_frames_ % options_.redetect_interval == 0;
  if (!redetect) return filterStep(obs, hidden_parts, nullptr);
  // The track's frame, then a detection near its heading from the same state but the particles.
  const Track before = saveTrack();
  Estimate tracked = filterStep(obs, hidden_parts, nullptr);
  if (!tracked.has_pose) return tracked;
  const Track after = saveTrack();
  restoreTrack(before);
  particles_.clear();
  scale_ = 0.0;
  turn_ = 0.0;
  const float center = headingOf(tracked.pose.rotations[0]);
  Estimate found = filterStep(obs, nullptr, &center);
  const float found_heading = found.has_pose ? headingOf(found.pose.rotations[0]) : center;
  auto turned = [](float a, float b) { return std::fabs(headingChange(a, b)); };
  // A detection that puts the person more than redetect_depth nearer or further must fit much
  // better: a box made shorter by a crouch also fits a standing body further away.
  const bool moves_in_depth =
      found.has_pose && std::fabs(std::log(found.placement.scale / tracked.placement.scale)) > options_.redetect_depth;
  const double ratio = moves_in_depth ? options_.redetect_depth_ratio : options_.redetect_ratio;
  // A track turning lags the person (the tree holds each configuration at headings ~40° apart);
  // a detection further round the way it turns may be taken, one the other way (where the
  // depth-flipped twin goes) no further than redetect_turn.
  const bool ahead = std::fabs(before.turn) >= options_.redetect_turning &&
                     headingChange(found_heading, center) * before.turn > 0.0;
  if (!found.has_pose || found.distance >= ratio * tracked.distance ||
      turned(found_heading, center) > (ahead ? options_.redetect_turn_ahead : options_.redetect_turn)) {
    restoreTrack(after);
    tracked.evaluated += found.evaluated;
    return tracked;
  }
  // Taken over, without the detection's particles that face another way: its members include
  // the depth-flipped twin of each pose, which casts the same silhouette.
  std::vector<Particle> kept;
  for (const Particle& p : particles_)
    if (turned(headingOf(p.pose.rotations[0]), found_heading) <= options_.redetect_turn) kept.push_back(p);
  normaliseWeights(kept);
  particles_.swap(kept);
  gatherRotations();
  found.state = TrackState::kTracking;
  found.evaluated += tracked.evaluated;
  return found;
}

cv::Point2d TreeFilter::anchor(std::uint32_t node, const Observation& obs, int level) const {
  // The node's box and centroid in canonical working pixels (edges at ±½ of pixel centres).
  const double k = static_cast<double>(canonical_.width) / tree_.level(level).width;
  const NodeBox& b = boxes_[node];
  const Cut cut(obs);
  const double x = cut.rightSidesTogether() ? k * b.x1 - 0.5
                   : cut.leftSidesTogether()  ? k * b.x0 - 0.5
                                              : k * (b.cx + 0.5) - 0.5;
  return {x, cut.headsTogether() ? k * b.y0 - 0.5 : k * b.y1 - 0.5};
}

double TreeFilter::seenFraction(std::uint32_t node, const Placement& placement, const Observation& obs,
                                int level) const {
  // The observed silhouette's area against the placed node's, both in working pixels.
  const ObservedLevel& ol = obs.levels[level];
  const double observed = ol.area() * (obs.window.width / ol.width()) * (obs.window.height / ol.height());
  const double k = static_cast<double>(canonical_.width) / tree_.level(level).width;
  const double model = boxes_[node].area * k * k * placement.scale * placement.scale;
  return model > 0.0 ? observed / model : 0.0;
}

Placement TreeFilter::align(std::uint32_t node, const Observation& obs, int level) const {
  const TreeLevel& tl = tree_.level(level);
  const double k = static_cast<double>(canonical_.width) / tl.width;
  const NodeBox& b = boxes_[node];
  const double node_height = k * (b.y1 - b.y0);
  // The observed person: its box in working pixels, its centroid from the level's mask.
  const ObservedLevel& ol = obs.levels[level];
  const double obs_height = obs.person.height;
  const Cut cut(obs);
  const cv::Point2d observed(cut.rightSidesTogether() ? obs.person.x + obs.person.width - 0.5
                             : cut.leftSidesTogether() ? obs.person.x - 0.5
                                                       : (ol.centroid().x + 0.5) * obs.window.width / ol.width() - 0.5 + obs.window.x,
                             cut.headsTogether() ? obs.person.y - 0.5 : obs.person.y + obs.person.height - 0.5);

  Placement p;
  double s = node_height > 0 ? obs_height / node_height : 1.0;
  if (scale_ > 0.0) {
    // tracking: the depth changes slowly, so the scale moves towards the box ratio, not to it;
    // with the box cut it stays (refine() still moves it)
    s = cut.height() ? scale_ : std::clamp(0.5 * scale_ + 0.5 * s, 0.85 * scale_, 1.15 * scale_);
  }
  const cv::Point2d a = anchor(node, obs, level);
  p.scale = s;
  p.dx = observed.x - s * a.x;
  p.dy = observed.y - s * a.y;
  return p;
}

// An AVX2 clone (util/target_clones.h), with the span decoder and mappedDistance inlined into
// it: the rounding of every run's mapped ends is then one instruction (SSE4.1's roundsd).
MOCAP_TARGET_CLONES("avx2")
double TreeFilter::evaluate(std::uint32_t node, const Placement& placement, const Observation& obs,
                            int level) const {
  const TreeLevel& tl = tree_.level(level);
  const LevelMap map = LevelMap::make(placement, cv::Size(tl.width, tl.height), canonical_, obs, level);
  const double d = mappedDistance(obs.levels[level], map, [&](auto&& emit) MOCAP_SPANCODE_INLINE_LAMBDA { tree_.forEachSpan(node, emit); });
  // Distances grow with the level's resolution (D(S) is in level pixels); on the scale of the
  // coarsest level one σ serves all levels.
  return d * tree_.level(0).width / tl.width;
}

namespace {

// transitionJoints() but the root, grouped by body part, known when compiling so that
// logPrior's loops unroll: t[first[p]] .. t[first[p + 1] − 1] are the positions in
// transitionJoints() of part p's joints, joint[i] the joint of position t[i].
struct PartJoints {
  std::array<int, kNumJoints> t{}, joint{};
  std::array<int, kNumBodyParts + 1> first{};
  constexpr PartJoints() {
    int n = 0;
    for (int p = 0; p < kNumBodyParts; ++p) {
      first[p] = n;
      int position = 0;
      for (int j = 0; j < kNumJoints; ++j) {
        if (!isTransitionJoint(j)) continue;
        if (j != 0 && index(kJointParts[j]) == p) {
          t[n] = position;
          joint[n] = j;
          ++n;
        }
        ++position;
      }
    }
    first[kNumBodyParts] = n;
  }
};
constexpr PartJoints kPartJoints;

// The order logPrior sums the parts in: the limbs, which are the most often far from the
// particles' (and so put a pose at the whole-body floor soonest), first.
constexpr std::array<int, kNumBodyParts> kPartOrder = {
    index(BodyPart::LEFT_UPPER_ARM), index(BodyPart::RIGHT_UPPER_ARM), index(BodyPart::LEFT_THIGH),
    index(BodyPart::RIGHT_THIGH),    index(BodyPart::LEFT_LOWER_ARM),  index(BodyPart::RIGHT_LOWER_ARM),
    index(BodyPart::LEFT_SHIN),      index(BodyPart::RIGHT_SHIN),      index(BodyPart::TORSO),
    index(BodyPart::HEAD),           index(BodyPart::LEFT_HAND),       index(BodyPart::RIGHT_HAND),
    index(BodyPart::LEFT_FOOT),      index(BodyPart::RIGHT_FOOT)};

// 1 − |a·q| from the dot products a·q of unit quaternions: eq. 8's θ²/8 (partDistances2).
MOCAP_LANES_INLINE Lanes gapOfDot(Lanes dot) {
  const Lanes one = broadcast(1.0f);
  return one - minimum(absolute(dot), one);
}

// The same against eight particles k .. k + 7, of the joint whose rotations' components are
// components[0..3] (TreeFilter::rotations_ from 4·t on).
MOCAP_LANES_INLINE Lanes rotationGap(const glm::quat& a, const std::array<float, 64>* components, int k) {
  return gapOfDot(a.w * load(&components[0][k]) + a.x * load(&components[1][k]) + a.y * load(&components[2][k]) +
                  a.z * load(&components[3][k]));
}

}  // namespace

// An AVX2 clone (util/target_clones.h): the loops over the particles run eight lanes wide.
MOCAP_TARGET_CLONES("avx2")
double TreeFilter::logPrior(const Pose& pose, std::uint32_t node) const {
  if (particles_.empty()) return 0.0;
  // eq. 2 with eq. 8 (and 9): Σ_k w_k N(x; x_k, Λ), Λ widened by the node's own spread of poses
  // (a node stands for all its members) and by the tree's spacing of poses.
  //
  // Made robust for a tree of poses some 10° apart: in eq. 8 as it stands every pose but the
  // particles' own is many σ away on some of its ~20 joints, and the prior is flat. So each body
  // part's factor gets a floor (a part may jump to where the silhouette puts it), and so does
  // the product of them (the whole body may), while the root's rotation — which way the person
  // faces, the one thing a silhouette cannot tell from its mirror image — keeps its Gaussian:
  // the prior is what keeps the track from flipping front to back. log((1 − f)·e^(−x) + f) is
  // taken as max(log(1 − f) − x, log f), within log 2.
  //
  // The squared distances are partDistances2's (θ² ≈ 8·(1 − |q·q'|)), for eight particles at
  // once in SIMD lanes, part by part so that each part's sum stays in a register.
  // frame_sigma2_: eq. 8's (or 9's) σ² for this frame, with the tree's spacing, set by step()
  const PartValues* spread2 = nullptr;
  if (node != kNoTreeNode && node - tree_.level(0).first_node < top_spread2_.size())
    spread2 = &top_spread2_[node - tree_.level(0).first_node];
  PartValues own{};
  if (node != kNoTreeNode && !spread2) {
    for (int p = 0; p < kNumBodyParts; ++p) {
      const float spread = tree_.poseSpread(node, static_cast<BodyPart>(p));
      own[p] = spread * spread;
    }
    const float root_spread = tree_.rootRotationSpread(node);
    own[kNumBodyParts] = root_spread * root_spread;
  }
  if (!spread2) spread2 = &own;
  alignas(32) float inv[16];  // 8 / σ², per part, then the root's
  for (int h = 0; h < 16; h += kLanes) {
    const Lanes v = 8.0f / (load(&frame_sigma2_[h]) + load(&(*spread2)[h]));
    std::memcpy(&inv[h], &v, sizeof v);
  }
  const float keep = log_floors_[0];
  const Lanes floor = broadcast(log_floors_[1]);
  const Lanes body_floor = broadcast(log_floors_[2]);
  // joint j, the t-th of transitionJoints(), against lanes [k, k + 8)
  auto gap = [&](int t, int j, int k) MOCAP_LANES_INLINE_LAMBDA {
    return rotationGap(pose.rotations[j], &rotations_[4 * t], k);
  };
  const int count = static_cast<int>(particles_.size());
  alignas(32) float terms[64];
  int k = 0;
  do {
    Lanes body = broadcast(0.0f);
#pragma GCC unroll 16
    for (int o = 0; o < kNumBodyParts; ++o) {
      const int p = kPartOrder[o];
      Lanes part = broadcast(0.0f);
#pragma GCC unroll 8
      for (int i = kPartJoints.first[p]; i < kPartJoints.first[p + 1]; ++i)
        part += inv[p] * gap(kPartJoints.t[i], kPartJoints.joint[i], k);
      body += maximum(keep - 0.5f * part, floor);
      // Each part adds at most log(1 − f): once the parts left cannot lift any lane above the
      // whole-body floor, the body term is that floor.
      if ((o == 3 || o == 7) && allTrue(body + static_cast<float>(kNumBodyParts - 1 - o) * keep <= body_floor)) {
        body = body_floor;
        break;
      }
    }
    const Lanes term = load(&log_weights_[k]) - 0.5f * (inv[kNumBodyParts] * gap(0, 0, k)) + maximum(body, body_floor);
    std::memcpy(&terms[k], &term, sizeof term);
    k += kLanes;
  } while (k < count);
  // Σ_k w_k·(...) as a log-sum-exp over the particles (the lanes beyond the last are −∞)
  return logSumExp<double>(terms, count);
}

void TreeFilter::gatherRotations() {
  const std::vector<int>& joints = transitionJoints();
  // (the lanes beyond the last particle, up to a multiple of eight, weigh nothing)
  log_weights_.fill(-std::numeric_limits<float>::infinity());
  for (size_t k = 0; k < particles_.size(); ++k) log_weights_[k] = static_cast<float>(particles_[k].log_weight);
  // (zero beyond the last particle: as far from every pose as can be, so that logPrior's lanes
  // there reach the whole-body floor with the others)
  rotations_.assign(4 * joints.size(), {});
  for (size_t k = 0; k < particles_.size(); ++k)
    for (size_t t = 0; t < joints.size(); ++t) {
      const glm::quat& q = particles_[k].pose.rotations[joints[t]];
      rotations_[4 * t][k] = q.w;
      rotations_[4 * t + 1][k] = q.x;
      rotations_[4 * t + 2][k] = q.y;
      rotations_[4 * t + 3][k] = q.z;
    }
}

// An AVX2 clone, as logPrior; eight top-level nodes at a time, in the lanes.
MOCAP_TARGET_CLONES("avx2")
void TreeFilter::rootTerms(std::vector<float>& terms) const {
  // log Σ_k w_k·e^(−½·θ²_root/σ²) of each top-level node, with θ² as logPrior takes it
  const std::size_t n = top_poses_.size();
  terms.resize(top_roots_[0].size());  // padded to whole lanes, cut back at the end
  const int count = static_cast<int>(particles_.size());
  const Lanes sigma2 = broadcast(frame_sigma2_[kNumBodyParts]);
  Lanes term[64];
  for (std::size_t i = 0; i < terms.size(); i += kLanes) {
    const Lanes w = load(&top_roots_[0][i]), x = load(&top_roots_[1][i]), y = load(&top_roots_[2][i]),
                z = load(&top_roots_[3][i]);
    const Lanes half_inv = 4.0f / (sigma2 + load(&top_roots_[4][i]));  // ½ · 8/σ²
    Lanes top = broadcast(-std::numeric_limits<float>::infinity());
    for (int k = 0; k < count; ++k) {
      const Lanes d = w * rotations_[0][k] + x * rotations_[1][k] + y * rotations_[2][k] + z * rotations_[3][k];
      term[k] = log_weights_[k] - half_inv * gapOfDot(d);
      top = maximum(top, term[k]);
    }
    Lanes sum = broadcast(0.0f);
    for (int k = 0; k < count; ++k) sum += exponential(term[k] - top);
    const Lanes r = top + logarithm(sum);
    std::memcpy(&terms[i], &r, sizeof r);
  }
  terms.resize(n);
}

void TreeFilter::topCandidates(std::vector<Candidate>& candidates) const {
  // The prior of a node is a log-sum-exp over the particles k of log w_k − ½·θ²_root/σ² plus a
  // body term between the whole-body floor and every part at its best (logPrior). With R the
  // log-sum-exp of the root's terms alone, the prior lies between R + body floor and R + best
  // body. Only the nodes whose upper bound reaches the max_prior_candidates-th best lower bound
  // can be among the best: the prior is computed for those alone — the nodes that face
  // another way are most of the tree and fall out here.
  const TreeLevel& top = tree_.level(0);
  const std::size_t n = top.node_count;
  const std::size_t keep = std::min<std::size_t>(n, options_.max_prior_candidates);
  // log_floors_: log(1 − part floor), ..., log(prior floor), as logPrior uses them; each bound a
  // little wider for the rounding of float sums and the polynomial exponential
  const double body_floor = log_floors_[2];
  const double body_max = std::max(kNumBodyParts * static_cast<double>(log_floors_[0]), body_floor) + 1e-3;
  std::vector<float> root_term;
  rootTerms(root_term);
  std::vector<float> sorted = root_term;
  std::nth_element(sorted.begin(), sorted.begin() + (keep - 1), sorted.end(), std::greater<float>());
  const double threshold = sorted[keep - 1] + body_floor - 1e-3;  // the keep-th best lower bound
  std::vector<std::pair<double, std::uint32_t>> priors;
  for (std::size_t i = 0; i < n; ++i) {
    if (root_term[i] + body_max < threshold) continue;
    const std::uint32_t node = top.first_node + static_cast<std::uint32_t>(i);
    priors.emplace_back(logPrior(top_poses_[i], node), node);
  }
  const std::size_t kept = std::min(priors.size(), keep);
  std::nth_element(priors.begin(), priors.begin() + (kept - 1), priors.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; i < kept; ++i) candidates.push_back({priors[i].second, {}, 0.0, priors[i].first, 0.0});
}

double TreeFilter::detectionPrior(float heading) const {
  if (options_.facing_sigma <= 0.0) return 0.0;
  // the heading's distance from facing the camera (0), in (−π, π]
  double h = std::fmod(heading, 2.0 * M_PI);
  if (h > M_PI) h -= 2.0 * M_PI;
  return -0.5 * h * h / (options_.facing_sigma * options_.facing_sigma);
}

void TreeFilter::prune(std::vector<Candidate>& candidates, const Observation& obs, int level, double sigma) const {
  if (candidates.empty()) return;
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.log_post > b.log_post; });
  // The clustering bounds how much better a child can match than its parent (DESIGN.md §1.2):
  // at most radius·(level pixels) pixels differ between them, each costing about the mean
  // weight of a mismatch. Keep the nodes whose optimistic bound still reaches the best, up to
  // max_survivors.
  const double best = candidates.front().log_post;
  const TreeLevel& tl = tree_.level(level);
  const ObservedLevel& ol = obs.levels[level];
  const double mean_weight = ol.area() > 0 ? ol.insideSum() / ol.area() : 1.0;
  const double level_factor = static_cast<double>(tree_.level(0).width) / tl.width;
  std::vector<Candidate> kept;
  for (const Candidate& c : candidates) {
    if (static_cast<int>(kept.size()) >= options_.max_survivors) break;
    const double area_factor = c.placement.scale * c.placement.scale * ol.width() * ol.height() /
                               (obs.window.width * obs.window.height) *
                               (static_cast<double>(canonical_.width) * canonical_.height) /
                               (static_cast<double>(tl.width) * tl.height);
    const double pixels = tree_.radius(c.node) * tl.width * tl.height * area_factor;
    const double reach = pixels * mean_weight / (static_cast<double>(ol.width()) * ol.height()) * level_factor;
    const double optimistic = std::max(0.0, c.distance - reach);
    const double bound = c.log_prior - 0.5 * optimistic * optimistic / (sigma * sigma);
    if (kept.empty() || bound >= best) kept.push_back(c);
  }
  candidates.swap(kept);
}

Placement TreeFilter::refine(std::uint32_t node, Placement placement, const Observation& obs,
                             int level, double& distance) const {
  // A small search over the placement: shifts of a working pixel and 2% of scale, then halved.
  // With the person cut by the frame the scale grows or shrinks about the point align() pinned,
  // which stays: the end of the body the frame shows. Otherwise about the canonical frame's
  // origin, the shifts kept, as it has been tuned.
  double step_xy = 1.0, step_s = 0.02;
  const cv::Point2d pinned = Cut(obs).any() ? anchor(node, obs, level) : cv::Point2d();
  const auto rescaled = [&](const Placement& p, double f) {
    const double s = p.scale * f;
    return Placement{s, p.dx + (p.scale - s) * pinned.x, p.dy + (p.scale - s) * pinned.y};
  };
  distance = evaluate(node, placement, obs, level);
  for (int round = 0; round < 3; ++round) {
    bool improved = true;
    while (improved) {
      improved = false;
      const Placement base = placement;
      const Placement tries[] = {
          {base.scale, base.dx + step_xy, base.dy}, {base.scale, base.dx - step_xy, base.dy},
          {base.scale, base.dx, base.dy + step_xy}, {base.scale, base.dx, base.dy - step_xy},
          rescaled(base, 1 + step_s), rescaled(base, 1 - step_s),
      };
      for (const Placement& t : tries) {
        const double d = evaluate(node, t, obs, level);
        if (d < distance - 1e-9) {
          distance = d;
          placement = t;
          improved = true;
        }
      }
    }
    step_xy *= 0.5;
    step_s *= 0.5;
  }
  return placement;
}

double TreeFilter::fitDistance(std::uint32_t node, const Observation& obs, bool refined) const {
  const int finest = tree_.levelCount() - 1;
  const Placement placement = align(node, obs, finest);
  if (!refined) return evaluate(node, placement, obs, finest);
  double distance = 0.0;
  refine(node, placement, obs, finest, distance);
  return distance;
}

Estimate TreeFilter::filterStep(const Observation& obs, const std::array<bool, kNumBodyParts>* hidden_parts,
                                const float* window_center) {
  Estimate estimate;
  const int levels = tree_.levelCount();
  if (obs.empty()) {
    // Nobody in view: no pose, whatever came before.
    particles_.clear();
    scale_ = 0.0;
    estimate.state = had_pose_ ? TrackState::kLost : TrackState::kInitialising;
    return estimate;
  }
  if (static_cast<int>(obs.levels.size()) != levels)
    throw std::invalid_argument("the observation has " + std::to_string(obs.levels.size()) +
                                " levels, the tree " + std::to_string(levels));
  std::array<bool, kNumBodyParts> hidden{};
  if (hidden_parts && options_.dynamics == Dynamics::kDm2) hidden = *hidden_parts;
  const bool had_prior = !particles_.empty();
  const Cut cut(obs);
  if (!had_prior && !window_center && (cut.left || cut.right)) {
    // A person the frame cuts at a side is not detected afresh: a part of a body fits a whole
    // body far smaller. Once tracked, a track follows them out (align pins the seen side).
    estimate.state = had_pose_ ? TrackState::kLost : TrackState::kInitialising;
    return estimate;
  }
  {
    // eq. 8's σ (eq. 9's for DM2's hidden parts) for one frame, widened by the tree's spacing
    const std::array<double, kNumBodyParts> sigma = frameSigmas(
        options_.transition, 1.0 / options_.frame_rate, options_.dynamics, hidden, options_.occlusion_factor);
    for (int p = 0; p < kNumBodyParts; ++p) {
      frame_sigma2_[p] =
          static_cast<float>(sigma[p] * sigma[p] + options_.pose_quantum * options_.pose_quantum);
    }
    const double root = sigma[index(kJointParts[0])];
    log_floors_ = {static_cast<float>(std::log1p(-options_.part_floor)),
                   static_cast<float>(std::log(options_.part_floor)),
                   static_cast<float>(std::log(options_.prior_floor))};
    frame_sigma2_[kNumBodyParts] =
        static_cast<float>(root * root + options_.heading_quantum * options_.heading_quantum);
    for (std::size_t h = kNumBodyParts + 1; h < frame_sigma2_.size(); ++h) frame_sigma2_[h] = 1.0f;  // padding
  }
  // eq. 3's σ, relaxed when tracking after a frame that nothing fitted well
  const double sigma =
      had_prior ? std::max(options_.likelihood_sigma, options_.likelihood_relax * (last_distance_ - options_.relax_from))
                : options_.likelihood_sigma;
  const double inv_2s2 = 0.5 / (sigma * sigma);

  // Level 0: every node when there is no prior (detection), else the nodes the prior favours.
  std::vector<Candidate> candidates;
  const TreeLevel& top = tree_.level(0);
  if (particles_.empty()) {
    candidates.reserve(top.node_count);
    for (std::uint32_t i = 0; i < top.node_count; ++i) {
      const float heading = tree_.heading(top.first_node + i);
      if (window_center && std::fabs(headingChange(heading, *window_center)) > options_.redetect_window) continue;
      candidates.push_back({top.first_node + i, {}, 0.0, detectionPrior(heading), 0.0});
    }
  } else {
    topCandidates(candidates);
  }
  int evaluated = 0;
  for (int level = 0; level < levels; ++level) {
    if (level > 0) {
      std::vector<Candidate> children;
      for (const Candidate& parent : candidates) {
        const std::uint32_t first = tree_.firstChild(parent.node), count = tree_.childCount(parent.node);
        for (std::uint32_t c = first; c < first + count; ++c) {
          const double lp = particles_.empty() ? detectionPrior(tree_.heading(c)) : logPrior(tree_.pose(c), c);
          children.push_back({c, {}, 0.0, lp, 0.0});
        }
      }
      candidates.swap(children);
    }
    // Where a prune follows, a node whose prior is below the best posterior found so far is
    // not evaluated: its posterior is at most its prior, so the prune would drop it. The
    // candidates come best parent first (prune sorts them), so the best is found early.
    const bool prunes = level < levels - 1;
    double best_post = kNegInf;
    std::size_t kept = 0;
    for (Candidate& c : candidates) {
      if (prunes && c.log_prior < best_post) continue;
      c.placement = align(c.node, obs, level);
      c.distance = evaluate(c.node, c.placement, obs, level);
      c.log_post = c.log_prior - c.distance * c.distance * inv_2s2;  // eq. 1 with eq. 3
      best_post = std::max(best_post, c.log_post);
      ++evaluated;
      candidates[kept++] = c;
    }
    candidates.resize(kept);
    if (candidates.empty()) break;
    if (level < levels - 1) prune(candidates, obs, level, sigma);
  }

  if (candidates.empty()) {
    particles_.clear();
    estimate.state = TrackState::kLost;
    return estimate;
  }
  // The posterior over the poses of the surviving leaves (eq. 1, 2), carried to the next frame.
  // A leaf's members share its silhouette (within its radius) and so its likelihood, but not
  // their poses: the prior picks among them — a pose facing the camera and one facing away can
  // share a leaf (docs/tree.md) — and each is a pose of the database, without the spread of a
  // cluster.
  const int finest = levels - 1;
  std::vector<Member> members;
  for (const Candidate& c : candidates) {
    const double log_likelihood = c.log_post - c.log_prior;
    const std::uint32_t count = tree_.memberCount(c.node);
    for (std::uint32_t i = 0; i < count; ++i) {
      Member m{c.node, i, tree_.memberPose(c.node, i), c.placement, c.distance, 0.0};
      const double prior = had_prior ? logPrior(m.pose, kNoTreeNode) : detectionPrior(tree_.memberHeading(c.node, i));
      m.log_post = prior + log_likelihood;
      members.push_back(std::move(m));
    }
  }
  // sorted by reference: a member carries a whole pose
  std::vector<Member*> ranked(members.size());
  for (std::size_t i = 0; i < members.size(); ++i) ranked[i] = &members[i];
  std::sort(ranked.begin(), ranked.end(), [](const Member* a, const Member* b) { return a->log_post > b->log_post; });
  Member& best = *ranked.front();
  best.placement = refine(best.node, best.placement, obs, finest, best.distance);
  evaluated += 40;

  last_distance_ = best.distance;
  const bool fits = best.distance <= options_.lost_distance;
  bad_frames_ = fits ? 0 : bad_frames_ + 1;
  // Too little of the body in view (a person almost out of the picture: the silhouette much
  // smaller than the pose's at its scale), or a person cut at the top and the bottom (closer
  // than the frame's height holds: neither end pins them): what the frame does not show fits
  // any pose, so none is given, as for an empty frame.
  const bool in_view = seenFraction(best.node, best.placement, obs, finest) >= options_.min_seen &&
                       !(cut.top && cut.bottom);
  if (bad_frames_ >= options_.lost_frames || !in_view) {
    // Nothing in the tree fits, or nothing can be told: report lost and detect afresh next frame.
    particles_.clear();
    scale_ = 0.0;
    estimate.state = in_view || had_pose_ ? TrackState::kLost : TrackState::kInitialising;
    estimate.distance = best.distance;
    estimate.evaluated = evaluated;
    return estimate;
  }

  particles_.clear();
  const double top_post = best.log_post;
  // When tracking, only the members facing the best one's way (within particle_turn) are
  // carried: one facing far round is the depth-flipped twin's side, which a light particle
  // there would open to the next frame at the cost of its weight alone.
  const float best_heading = headingOf(best.pose.rotations[0]);
  for (const Member* ranked_member : ranked) {
    const Member& m = *ranked_member;
    if (static_cast<int>(particles_.size()) >= options_.max_particles) break;
    const double w = std::exp(m.log_post - top_post);
    if (w < 1e-6) break;
    if (had_prior && std::fabs(headingChange(headingOf(m.pose.rotations[0]), best_heading)) > options_.particle_turn)
      continue;
    particles_.push_back({m.node, m.pose, m.placement, w, 0.0});
  }
  normaliseWeights(particles_);
  scale_ = best.placement.scale;
  // The turn about the vertical continues (a constant rate, smoothed): the one part of the
  // motion that the first-order model of eq. 8 is extended for, because a silhouette turning
  // one way looks like one turning the other, and without it the track drifts back to facing
  // the camera (docs/elements/treefilter.md).
  if (had_prior && options_.turn_smoothing > 0.0) {
    const double change = headingChange(best_heading, last_heading_);
    turn_ = std::clamp((1.0 - options_.turn_smoothing) * turn_ + options_.turn_smoothing * change, -0.35, 0.35);
  } else {
    turn_ = 0.0;
  }
  last_heading_ = best_heading;
  if (turn_ != 0.0) {
    const glm::quat turn = glm::angleAxis(static_cast<float>(turn_), glm::vec3(0.0f, 1.0f, 0.0f));
    for (Particle& p : particles_) p.pose.rotations[0] = glm::normalize(turn * p.pose.rotations[0]);
  }
  gatherRotations();

  estimate.state = had_prior ? TrackState::kTracking : TrackState::kInitialising;
  had_pose_ = true;
  estimate.has_pose = true;
  estimate.node = best.node;
  estimate.member = best.member;
  estimate.pose = best.pose;
  estimate.placement = best.placement;
  estimate.distance = best.distance;
  estimate.confidence = std::clamp(1.0 - best.distance / options_.lost_distance, 0.0, 1.0) *
                        particles_.front().weight;
  estimate.evaluated = evaluated;
  fillJoints(estimate, obs.working);
  return estimate;
}

void TreeFilter::fillJoints(Estimate& e, cv::Size working) const {
  // The pose in the tree's world, seen by the tree camera, put where the placement has it in the
  // observing camera.
  const JointTransforms world = forwardKinematics(skeleton_, e.pose);
  const ObservedPlacement seen = ObservedPlacement::make(camera_, world.positions[0], e.placement, working);
  e.root_camera = seen.root_camera;
  for (int j = 0; j < kNumJoints; ++j) {
    e.joints_camera[j] = seen.toObserved(camera_.toCamera(world.positions[j]));
    e.joints_working[j] = seen.observer.projectCamera(e.joints_camera[j]);
  }
  const glm::quat cam_rotation = glm::quat_cast(glm::mat3(camera_.camFromWorld()));
  e.rotations = e.pose.rotations;
  e.rotations[0] = glm::normalize(cam_rotation * e.pose.rotations[0]);
}

}  // namespace mocap
