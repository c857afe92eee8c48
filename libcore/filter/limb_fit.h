// Beyond the tree: the limbs of an estimate fitted to the observed silhouette (docs/elements/
// treefilter.md, "Limb fitting"). The tree holds poses some 10° apart and only the configurations
// of its motion data; a golf swing's arms, say, are nowhere in it. Starting from the tree's pose,
// each arm and leg is swung, its upper and its lower bone about two axes each, while its
// silhouette — rasterised here on the CPU from the body mesh, at an observed level, seen in
// perspective from where the person is — fits better than the swing costs under a Gaussian prior
// around the tree's pose.
//
// The cost is the likelihood's (eq. 3, on the normalised weighted XOR of TreeFilter's evaluation,
// each observed pixel weighing at least LimbFitOptions::inside_floor) plus the prior:
// d²/(2σ²) + Σ θ²/(2σ_θ²).  A limb the silhouette does not show (in
// front of the torso) has nothing to gain and stays where the tree put it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "body/body_model.h"
#include "body/pose.h"
#include "filter/observation.h"
#include "render/camera.h"

namespace mocap {

struct LimbFitOptions {
  /// How many levels coarser than the finest TreeFilter fits at: 1, the middle of the default
  /// three (160×120 over the person), fits as well as the finest in the benchmarks at 2/3 of the
  /// cost (docs/benchmarks.md).
  int coarser = 1;
  double prior_sigma = 1.0;         ///< σ_θ (radians) of each swing around the tree's pose
  /// ... but of a swing towards or away from the camera (swing_in_depth), which the silhouette
  /// shows only as foreshortening: at 1 the fit swung spread arms forward to shorten them by a
  /// few pixels, and the move recogniser lost transfigure's spread; at 0.4 the held-out clips
  /// are as close in 2D (4.96 px against 4.94 over five seeds), 1.5 mm closer in 3D, and the
  /// recogniser finds every move (docs/benchmarks.md).
  double depth_prior_sigma = 0.4;
  double first_step = 0.3;          ///< radians; halved each round
  /// Three rounds (17°, 9°, 4°): as close as four (the fourth's 2° is below the level's
  /// pixel), in 3/4 of the tries (docs/benchmarks.md).
  int rounds = 3;
  /// Coordinate passes a round at most. Two: after a bone's swing the other axes' best moves, and
  /// one pass leaves arms 2–6 px off that two bring within 1.5 (limb_fit_test).
  int passes = 2;
  /// The least an observed pixel weighs in the fit. Eq. 7's inner weight falls to nothing at the
  /// contour, and where a limb lies against the torso the contour is the blob's, far from its
  /// skeleton: a limb drawn a few pixels inside the observed one misses almost nothing, and the
  /// fit left the arms there. With the floor, each pixel it leaves uncovered costs as much as
  /// spilling two pixels outside. 0 is eq. 7 as the tree's search has it.
  double inside_floor = 2.0;
  /// After the search a second sweep: each arm's upper bone (and each leg's, with `scan_legs`) is
  /// tried at `scan_directions` directions round the line of sight (the limb straight on from
  /// it), and searched again from one that fits better than where the limb is — a limb further
  /// from the tree's than the search's steps reach (an arm raised where it is spread:
  /// limb_fit_test). 0: no second sweep.
  /// Eight cost 16 tries a frame, the two arms' (docs/benchmarks.md).
  int scan_directions = 8;
  /// The second sweep for the legs too. Off: on the held-out clips it never found a leg (the
  /// same poses to the digit over five seeds without it), and the legs, big in the image, are
  /// the dearer tries: without theirs the fit's instructions are 15 % fewer (docs/benchmarks.md).
  bool scan_legs = false;
  /// Also swing each bone of the arms towards or away from the camera (what its foreshortening
  /// shows), not only within the image: on the held-out clips 0.29 px closer in 2D where within
  /// the image alone gives 0.11, at twice the cost, and 1.7 mm further in 3D (the silhouette does
  /// not tell towards from away; docs/benchmarks.md).
  bool swing_in_depth = true;
  /// The same for the legs. Off: with the fit started from the last frame's, the legs swung in
  /// depth were no closer in 2D (4.95 px on the held-out clips either way) and 7 mm further in
  /// 3D (119 against 112 mm; Figure 4's arm swing 93 against 73 mm), the feet going forward for
  /// back (docs/benchmarks.md).
  bool swing_legs_in_depth = false;
  bool Check() const;
};

/// What a fit did.
struct LimbFitResult {
  /// Normalised as TreeFilter::evaluate, with the inside floor: of the starting pose
  double distance_before = 0.0;
  double distance_after = 0.0;   ///< and of the fitted pose
  int evaluations = 0;
};

/// @brief Fits the limbs of a body's poses to observed silhouettes. Not thread-safe (it keeps
/// its buffers); one per stream.
class LimbFit {
 public:
  /// @brief `camera` is the one the poses are seen by at the canonical frame (the tree's);
  /// `body` must outlive the fit.
  LimbFit(const BodyModel& body, const Camera& camera, const LimbFitOptions& options = LimbFitOptions());

  const LimbFitOptions& options() const { return options_; }
  void setOptions(const LimbFitOptions& options);

  /// @brief The pose with its limbs fitted to `level` of `obs`, for `start` placed by
  /// `placement` (canonical → observed working pixels), with the likelihood's σ (eq. 3).
  Pose fit(const Pose& start, const Placement& placement, const Observation& obs, int level,
           double likelihood_sigma, LimbFitResult* result = nullptr);

  /// @brief `start` with each limb (its upper and lower bones' rotations) taken from `last`
  /// where that fits `level` of `obs` better, limb by limb, with the fit's cost of the
  /// silhouette: the start of a fit that follows a limb from the last frame's fit (`last`)
  /// when the tree's pose (`start`) has it further off. Adds the silhouettes drawn to
  /// `*evaluations` when given.
  Pose carryLimbs(const Pose& start, const Pose& last, const Placement& placement, const Observation& obs,
                  int level, int* evaluations = nullptr);

  /// @brief The normalised distance of a pose, rasterised here, with the inside floor (for tests;
  /// with a floor of 0 and the person on the camera's axis it approximates the tree's rendered
  /// silhouettes' to within their rounding).
  double distance(const Pose& pose, const Placement& placement, const Observation& obs, int level);

 private:
  struct Limb {
    int upper, lower;                       // the joints swung: shoulder or hip, elbow or knee
    int end;                                // the joint the lower bone ends at: wrist or ankle
    bool leg;                               // a leg, else an arm
    std::vector<std::uint32_t> vertices;    // moved by the limb's joints
    std::vector<std::uint32_t> triangles;   // with a vertex moved
    std::vector<std::uint32_t> others;      // the other limbs' triangles (the rest is core_)
    std::vector<int> joints;                // `upper` and the joints under it, parents first
  };
  // The frame being fitted: the observed level and the map onto its pixels.
  struct Frame {
    const ObservedLevel* level = nullptr;
    ObservedPlacement seen;                 // the body in the observing camera
    LevelMap map;                           // observed working pixel → level pixel
    double normaliser = 1;                  // sum → normalised distance
    double inside = 0;                      // Σ over the observed silhouette, floored weights
  };
  void begin(const Pose& pose, const Placement& placement, const Observation& obs, int level);
  void project(const std::vector<std::uint32_t>& vertices);
  // Rasterises `triangles` of the projected vertices; each pixel not yet marked (in the static
  // mask, or with this generation's stamp) is marked and its cost added.
  double rasterise(const std::vector<std::uint32_t>& triangles, bool into_static);
  // The static mask: core_triangles_ (restored from their own, drawn once a fit), then
  // `triangles` over them; returns the sum of all it covers.
  double drawStatic(const std::vector<std::uint32_t>& triangles);
  void skin(const Pose& pose, const std::vector<std::uint32_t>& vertices);
  // skin() for a pose that differs from the one beginLimb() was given only in `limb`'s joints:
  // the forward kinematics and skinning matrices of those joints alone are made again.
  void beginLimb(const JointTransforms& transforms);
  void skinLimb(const Pose& pose, const Limb& limb);
  void clearStatic();
  // The distance of the whole body as skinned and projected now (the frame begun).
  double drawnDistance();

  const BodyModel& body_;
  Camera camera_;
  LimbFitOptions options_;
  std::array<Limb, 4> limbs_;
  std::vector<std::uint32_t> all_vertices_, all_triangles_;
  std::vector<std::uint32_t> core_triangles_;  // with no vertex any limb moves
  Frame frame_;
  std::vector<glm::vec3> world_;    // skinned vertices
  JointTransforms limb_transforms_;                    // skinLimb's pose's
  std::array<glm::mat4, kNumJoints> limb_skinning_{};  // and its skinning matrices
  std::vector<glm::vec2> pixels_;   // and where they are on the level
  // The level grown by half its size on each side (a body beyond it still costs or is free).
  cv::Size level_size_;  // the grids' level
  int grid_w_ = 0, grid_h_ = 0, margin_x_ = 0, margin_y_ = 0;
  std::vector<std::uint8_t> static_;
  std::vector<std::uint32_t> stamps_;
  std::vector<float> costs_;  // what a model pixel there adds to the distance's sum, this frame
  std::uint32_t generation_ = 0;
  int static_y0_ = 0, static_y1_ = 0;  // the rows the static mask has marks on
  std::vector<std::uint8_t> core_static_;  // the static mask of core_triangles_ alone,
  int core_y0_ = 0, core_y1_ = 0;          // its rows,
  double core_sum_ = 0.0;                  // and its sum
};

}  // namespace mocap
