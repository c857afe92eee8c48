// Tree-based Bayesian filtering (DESIGN.md §1.2, the paper's eq. 1-3 and 8-9): each frame the
// posterior over the tree's poses is updated coarse to fine, and the pose comes out.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "body/body_model.h"
#include "body/pose.h"
#include "filter/dynamics.h"
#include "filter/limb_fit.h"
#include "filter/observation.h"
#include "render/camera.h"
#include "tree/tree.h"

namespace mocap {

enum class TrackState { kInitialising, kTracking, kLost };

struct FilterOptions {
  /// σ of the likelihood, eq. 3, for the distance normalised by its level (see tree_filter.cc).
  double likelihood_sigma = 0.005;
  Dynamics dynamics = Dynamics::kDm2;
  double occlusion_factor = 5.0;  ///< m of eq. 9
  double frame_rate = 30.0;       ///< the stream's; scales σ_j of eq. 8 to one frame
  TransitionModel transition = TransitionModel::defaults();
  /// The tree holds poses some 10° apart (its duplicate rule): a σ floor (radians) on eq. 8, so
  /// that the prior reaches the neighbouring poses of a sparse tree. 0.25 (14°) rather than
  /// 0.15: a turning body must change configuration to keep its heading (each is stored at
  /// headings ~40° apart), and the neighbours are then within reach (docs/benchmarks.md).
  double pose_quantum = 0.25;
  /// The same for the root's rotation: the default tree turns each configuration to headings
  /// 40–45° apart, so about half of that.
  double heading_quantum = 0.35;
  /// Each body part's factor of the prior is floored at this (tree_filter.cc): a part may be
  /// anywhere the silhouette puts it, at a price, while the root's rotation stays Gaussian.
  double part_floor = 0.2;
  /// The floor of the whole body's factor (all parts but the root's rotation), so that a body
  /// the likelihood clearly prefers wins however far it is from the last (a robust prior).
  double prior_floor = 0.001;
  /// Weight of the newest frame in the smoothed rate of turning about the vertical, which the
  /// prior carries forward (tree_filter.cc); 0 disables it (eq. 8 alone).
  double turn_smoothing = 0.5;
  int max_survivors = 48;          ///< nodes kept per level
  int max_particles = 16;          ///< poses carried to the next frame (at most 64)
  /// When tracking, the poses carried are the best members facing within this (radians) of the
  /// best one's heading. A member facing far round — the depth-flipped twin's side, whose
  /// silhouette is the same — carried as a light particle costs that side only the particle's
  /// log weight in the next frame's prior instead of the heading Gaussian's tens of nats, and a
  /// frame the track fits badly (a jump the tree lacks) then hands the track over to it
  /// (docs/benchmarks.md, "The tree's headings"). A detection carries both sides. ≥ π: no limit.
  double particle_turn = 1.571;  ///< 90°
  /// When tracking after a frame whose best distance d was above `relax_from`, the likelihood's
  /// σ is at least likelihood_relax · (d − relax_from). When every pose of the tree fits badly
  /// (a jump, a swing the tree lacks), the differences between bad fits are the tree's gaps more
  /// than evidence; at eq. 3's σ they reach tens of nats, outweigh the dynamics, and the
  /// depth-flipped twin, which happens to fill the gap better, takes the track
  /// (docs/benchmarks.md, "The likelihood when nothing fits"). It acts from d = 0.03; a track
  /// lagging a quick move fits up to ~0.023 and keeps eq. 3's σ, which pulls it on. 0: never.
  double likelihood_relax = 0.5;
  double relax_from = 0.02;  ///< normalised finest-level distance
  int max_prior_candidates = 480;  ///< top-level nodes evaluated when tracking, by prior
  /// Normalised finest-level distance above which the person is not where any pose of the tree
  /// fits: after `lost_frames` such frames the state is lost.
  double lost_distance = 0.08;
  int lost_frames = 3;
  /// When the observed silhouette is less than this share of the estimate's, at its scale — a
  /// person almost out of the picture — no pose is given (lost): what is out of view fits any
  /// pose.
  double min_seen = 0.3;
  /// Every this many tracked frames a detection restricted to the top-level poses within
  /// `redetect_window` (radians) of the track's heading runs beside the track, and the track
  /// takes it over when its distance is below `redetect_ratio` of the track's and its heading
  /// within `redetect_turn` of the track's (keeping only its particles that are): the track's
  /// candidates come from its prior, so a pose far from the last — arms spread where they were
  /// forward, the body further round in a turn — is otherwise out of reach however well it fits.
  /// 0 disables it.
  int redetect_interval = 8;
  double redetect_window = 0.785;  ///< 45°
  double redetect_ratio = 0.85;
  double redetect_turn = 0.524;    ///< 30°: never the depth-flipped twin, which fits as well
  /// A detection further round the way the track turns (at `redetect_turning` rad a frame or
  /// more) may face up to `redetect_turn_ahead` from the track's heading instead of
  /// `redetect_turn`: a turning track lags the person, and the twin goes round the other way.
  double redetect_turn_ahead = 1.047;  ///< 60°
  double redetect_turning = 0.02;      ///< 1.1° a frame
  /// A detection that puts the person nearer or further than the track by more than
  /// `redetect_depth` (the log of the ratio of their scales; 0.1: 10 %) is taken over only below
  /// `redetect_depth_ratio` of the track's distance instead of `redetect_ratio`. Without it a
  /// crouch the track lags behind is taken for a standing body further away (its box is as
  /// short), and the track stays there; a far pose at a better depth (the track's arms up where
  /// they are spread, its scale 15 % off) still fits twice as well.
  double redetect_depth = 0.1;
  double redetect_depth_ratio = 0.5;
  /// Detection (no prior): how far (radians, a Gaussian's σ) the person's heading is expected
  /// to be from facing the camera. A silhouette cannot tell front from back — a body seen from
  /// behind looks like its mirror image from the front — and someone who steps in front of a
  /// camera faces it; once tracked, the dynamics carry any turn (DESIGN.md §1.8, Figure 5a).
  /// 0 disables it.
  double facing_sigma = 1.2;
  /// Beyond the tree: the estimate's arms and legs fitted to the observed silhouette
  /// (filter/limb_fit.h), when the filter has the body's mesh (TreeFilter::setBody). The
  /// particles keep the tree's poses; only the pose given out is fitted. Off by default: it
  /// costs more than the rest of the frame (docs/benchmarks.md).
  bool fit_limbs = false;
  /// With fit_limbs, each limb's fit starts from where the last frame's fit left it, when that
  /// fits the silhouette better than the tree's pose does (LimbFit::carryLimbs): a limb the
  /// tree lacks is followed from frame to frame, not looked for afresh from the tree's pose
  /// each time. Held-out clips 5.11 → 4.95 px over five seeds (docs/benchmarks.md).
  bool fit_from_last = true;
  /// With fit_limbs, the full fit runs every this many frames with a pose; on the frames
  /// between, each limb only takes the last fit's bone rotations where they fit the silhouette
  /// better than the tree's pose does (LimbFit::carryLimbs, about a sixth of the fit's work),
  /// whatever fit_from_last says. 1: the full fit every frame.
  int fit_interval = 1;
  LimbFitOptions limb_fit;

  bool Check() const;
};

/// The tracker's answer for one frame.
struct Estimate {
  TrackState state = TrackState::kInitialising;
  bool has_pose = false;
  std::uint32_t node = kNoTreeNode;  ///< the leaf the pose is taken from
  std::uint32_t member = 0;           ///< which of its members (Tree::memberPose)
  /// Canonical: root at x = z = 0 of the tree's world. The member's pose, its limbs fitted when
  /// FilterOptions::fit_limbs (and the filter has the body's mesh).
  Pose pose;
  Pose tree_pose;                     ///< the member's pose as the tree has it (before the fit)
  Placement placement;                ///< canonical → observed working pixels
  double distance = 0.0;              ///< normalised finest-level distance of that leaf
  double confidence = 0.0;            ///< 0..1
  // In the observed camera: the tree camera's focal length, centred on the working frame:
  glm::vec3 root_camera{0.0f};                        ///< mm
  std::array<glm::vec3, kNumJoints> joints_camera{};  ///< mm
  std::array<glm::vec2, kNumJoints> joints_working{}; ///< working-resolution pixels
  std::array<glm::quat, kNumJoints> rotations;        ///< local; the root's in the camera frame
  int evaluated = 0;                                  ///< likelihood evaluations this frame
};

/// @brief The tracker over one tree. Not thread-safe; one per stream.
class TreeFilter {
 public:
  /// @brief `tree` must outlive the filter; `skeleton` is the tree body's rest skeleton (for the
  /// joints of the estimate). Throws std::invalid_argument on bad options.
  TreeFilter(const Tree& tree, const RestSkeleton& skeleton, const FilterOptions& options);

  const FilterOptions& options() const { return options_; }
  void setOptions(const FilterOptions& options);
  /// @brief Forget the posterior: the next frame is a detection over the whole tree.
  void reset();
  /// @brief The tree body's mesh, for fitting the estimate's limbs (FilterOptions::fit_limbs);
  /// copied. Without it the estimate is the tree's pose.
  void setBody(const BodyModel& body);

  /// @brief The headings (radians, headingOf) of the poses carried to the next frame, best first.
  std::vector<float> particleHeadings() const;

  /// @brief How well leaf `node`'s silhouette fits the observation at its best placement: the
  /// normalised finest-level distance the estimate's `distance` is, for any leaf (diagnostics,
  /// tree_filter_bench --floor). Placed as step() places a candidate, at the tracked scale, and
  /// with `refined` the placement searched as the estimate's is.
  double fitDistance(std::uint32_t node, const Observation& observation, bool refined = true) const;

  /// @brief One frame. `hidden_parts` (DM2) are the parts the previous estimate hides — the
  /// caller renders its part-ID image — or null.
  Estimate step(const Observation& observation,
                const std::array<bool, kNumBodyParts>* hidden_parts = nullptr);

 private:
  struct NodeBox {  // a node's silhouette box and centroid at its level, from its spans
    float x0, y0, x1, y1, cx, cy;
    std::uint32_t area;
  };
  struct Candidate {
    std::uint32_t node;
    Placement placement;
    double distance;   // normalised
    double log_prior;
    double log_post;
  };
  struct Member {  // a pose of a leaf at the finest level
    std::uint32_t node, member;
    Pose pose;
    Placement placement;
    double distance;
    double log_post;
  };
  struct Particle {
    std::uint32_t node;
    Pose pose;
    Placement placement;
    double weight;
    double log_weight;
  };

  // What a frame changes, saved and restored around the re-detection (step).
  struct Track {
    std::vector<Particle> particles;
    std::vector<std::array<float, 64>> rotations;
    std::array<float, 64> log_weights;
    double scale, turn, last_heading, last_distance;
    int bad_frames;
    bool had_pose;
  };
  Track saveTrack() const;
  void restoreTrack(const Track& track);
  // step() but for fitting the limbs: the track's frame, with its re-detection.
  Estimate stepTree(const Observation& observation, const std::array<bool, kNumBodyParts>* hidden_parts);
  // One frame of the filter: tracking with the particles, or detection without; a detection
  // with `window_center` set looks only at the top-level poses within redetect_window of it.
  Estimate filterStep(const Observation& observation, const std::array<bool, kNumBodyParts>* hidden_parts,
                      const float* window_center);
  // Where a node's silhouette goes on the observed person's, at a level: its centroid's x on
  // the person's, its feet on the box's bottom — its head on the box's top when the frame cuts
  // the feet off, its seen side on the box's when the frame cuts the other — at the tracked
  // scale moved towards the box's height ratio (kept when the frame cuts the top or bottom).
  Placement align(std::uint32_t node, const Observation& obs, int level) const;
  // The node's point that align() pins, in canonical working pixels: its centroid's x or its
  // box's seen side, and its box's bottom or, with the feet cut off, top; refine() scales about
  // it when the frame cuts the person.
  cv::Point2d anchor(std::uint32_t node, const Observation& obs, int level) const;
  // The observed silhouette's area over a placed node's (a node of `level`): about 1 for a
  // person in full view, the share in view for one the frame cuts.
  double seenFraction(std::uint32_t node, const Placement& placement, const Observation& obs, int level) const;
  double evaluate(std::uint32_t node, const Placement& placement, const Observation& obs,
                  int level) const;
  // The prior of a node standing for its members' poses, or (node kNoTreeNode) of one pose.
  double logPrior(const Pose& pose, std::uint32_t node) const;
  // The top level's candidates when tracking: the max_prior_candidates nodes of highest prior.
  void topCandidates(std::vector<Candidate>& candidates) const;
  // Each top-level node's root terms of the prior, log-summed over the particles (topCandidates).
  void rootTerms(std::vector<float>& terms) const;
  // Copies the particles' joint rotations into rotations_, for logPrior.
  void gatherRotations();
  double detectionPrior(float heading) const;
  // `sigma`: the frame's σ of the likelihood (FilterOptions::likelihood_relax).
  void prune(std::vector<Candidate>& candidates, const Observation& obs, int level, double sigma) const;
  Placement refine(std::uint32_t node, Placement placement, const Observation& obs, int level,
                   double& distance) const;
  void fillJoints(Estimate& estimate, cv::Size working) const;

  const Tree& tree_;
  RestSkeleton skeleton_;
  FilterOptions options_;
  Camera camera_;                  // the tree camera at the canonical 320×240
  cv::Size canonical_;
  std::vector<NodeBox> boxes_;     // per node
  std::vector<Pose> top_poses_;    // decoded poses of the top level, for the prior
  // per body part, then the root's rotation, padded to two SIMD lanes of eight
  using PartValues = std::array<float, 16>;
  static_assert(kNumBodyParts + 1 <= 16, "PartValues holds every part and the root");
  std::vector<PartValues> top_spread2_;  // the top level's spreads², for the prior
  // the top level's root rotations (w, x, y, z) and root spreads², node-major, for rootTerms
  std::array<std::vector<float>, 5> top_roots_;
  std::vector<Particle> particles_;
  // The particles' rotations of the joints eq. 8 compares, component-major — [4·t + c][k]
  // for the t-th joint of transitionJoints(), component c (w, x, y, z), particle k — so that
  // logPrior compares a pose with all particles at once, in SIMD lanes.
  std::vector<std::array<float, 64>> rotations_;
  double scale_ = 0.0;             // tracked placement scale (0: none yet)
  double turn_ = 0.0;              // rad/frame about the vertical, smoothed
  PartValues frame_sigma2_{};      // this frame's σ² of eq. 8/9, per part, then the root's
  std::array<float, 3> log_floors_{};  // log(1 − part floor), log(part floor), log(prior floor)
  std::array<float, 64> log_weights_{};               // the particles' log weights, for logPrior
  double last_heading_ = 0.0;
  double last_distance_ = 0.0;  // the last estimate's finest-level distance
  std::unique_ptr<BodyModel> body_;     // for the limb fit (setBody)
  std::unique_ptr<LimbFit> limb_fit_;
  Pose last_fitted_;          // the last frame's fitted pose (fit_from_last)
  bool has_fitted_ = false;   // it is the last frame's: the filter gave a fitted pose then
  int frames_since_fit_ = 0;  // frames with a pose since the last full fit (fit_interval)
  long tracked_frames_ = 0;  // frames tracked, for redetect_interval
  int bad_frames_ = 0;
  bool had_pose_ = false;
};

}  // namespace mocap
