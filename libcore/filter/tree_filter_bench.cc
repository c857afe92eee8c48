// The tracker alone, without GStreamer: TreeFilter::step timed frame by frame on a clip rendered
// by the synthetic scene and cut out by the background model, as mocapsrc ! bgsubtract !
// silpyramid ! treefilter would, with DM2's occlusion test between frames (not timed). A
// benchmark, not a test: it prints numbers. It also times making the observation from the
// pyramid's planes (the prefix sums), which treefilter does each frame before the step, and
// DM2's occlusion test after it. For working on the tracker's speed: the frames are
// made once, then tracked `--repeat` times; each frame's time is the fastest of the repeats, so
// that a busy moment of the machine does not count. It also prints the 2D error against the
// truth and a checksum of the chosen leaves, which a change that should not alter the results
// must leave as it was.
//
//   tree_filter_bench [--tree FILE] [--motion NAME|BVH] [--frames N] [--skip N] [--repeat N]
//                     [--distance MM] [--survivors N] [--candidates N] [--turn-smoothing W]
//                     [--heading-quantum RAD] [--prior-floor F] [--part-floor F] [--from N]
//                     [--seed N] [--trace FILE] [--fit-limbs [--fit-afresh] [--fit-interval N]] [--floor]
//
// --fit-limbs fits the estimate's limbs (FilterOptions::fit_limbs); --fit-afresh from the
// tree's pose every frame, not from the last frame's fit (FilterOptions::fit_from_last);
// --fit-interval N the full fit every N frames, the last fit's limbs carried between
// (FilterOptions::fit_interval).
// --floor (with one run) also prints what the tree allows on the clip, the errors as poseeval
// measures them: each frame, the leaf member nearest to the truth in 3D (the joints after
// aligning the roots) and in the image (the member put at the truth's root), the 3D error of
// the member nearest in the image — a tracker whose 2D error were the tree's least — and how
// well that member's leaf fits the silhouette against the estimate's: where it fits better, the
// search missed it; where worse, the silhouette prefers a pose further from the truth. And the
// estimate's 3D error joint by joint. Then the silhouettes: the whole tree's best-fitting leaf
// (every leaf placed), and the truth's own pose drawn from the tree body's mesh, against the
// estimate's. About 0.2 s a frame.
//
// --from N starts tracking at the clip's frame N (a detection there), not at its first; --seed
// seeds the scene's noise (default 3).
//
// --survivors, --candidates, --turn-smoothing, --heading-quantum, --prior-floor and
// --part-floor set those FilterOptions (max_survivors, max_prior_candidates, ...).
// --trace FILE writes a CSV line a frame (the last run's): the 2D error, and the heading of the
// truth and of the estimate (degrees about the vertical, 0 facing the camera), and their
// roots' x and depth in the camera's frame (mm), and the move recogniser's arm features (how far
// out to the side and forward each wrist is, in arm lengths).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "background/background_model.h"
#include "background/silhouette_mask.h"
#include "body/body_model.h"
#include "filter/evaluation.h"
#include "filter/limb_fit.h"
#include "filter/observation.h"
#include "gesture/features.h"
#include "filter/occlusion.h"
#include "filter/tree_filter.h"
#include "mocap/retarget.h"
#include "render/renderer.h"
#include "silhouette/pyramid.h"
#include "synth/scene.h"
#include "tree/pose_database.h"
#include "tree/tree.h"
#include "util/data_path.h"
#include "util/percentile.h"

using namespace mocap;

namespace {

using Clock = std::chrono::steady_clock;

// What silpyramid attaches to a frame: the window and each level's mask and weights.
struct Frame {
  std::vector<PyramidLevel> levels;
  cv::Rect2d window;
  cv::Size working;
  cv::Rect person;
  std::array<glm::vec2, kNumJoints> truth{};
  glm::quat truth_root{1.0f, 0.0f, 0.0f, 0.0f};  // the root's rotation in the world
  glm::vec3 truth_position{0.0f};                 // the root's position in the camera's frame
  std::array<glm::vec3, kNumJoints> truth_joints{};  // mm, camera frame
  std::array<glm::vec3, kNumJoints> truth_world{};   // mm, world frame
  Pose truth_pose;                                   // world frame
};

// --floor: every leaf member of the tree, its joints that poseeval measures relative to the root
// (world frame, at the member's heading).
struct TreeMembers {
  std::vector<std::uint32_t> node;
  std::vector<glm::vec3> joints;  // evaluatedJoints().size() a member
};

TreeMembers leafMembers(const Tree& tree, const RestSkeleton& skeleton) {
  TreeMembers m;
  const TreeLevel& leaves = tree.level(tree.levelCount() - 1);
  for (std::uint32_t n = leaves.first_node; n < leaves.first_node + leaves.node_count; ++n) {
    for (std::uint32_t i = 0; i < tree.memberCount(n); ++i) {
      const JointTransforms world = forwardKinematics(skeleton, tree.memberPose(n, i));
      for (int j : evaluatedJoints()) m.joints.push_back(world.positions[j] - world.positions[0]);
      m.node.push_back(n);
    }
  }
  return m;
}

// The mean distance of poseeval's joints relative to the root, mm.
double rootAlignedError(const glm::vec3* joints, const Frame& frame) {
  double sum = 0.0;
  const std::vector<int>& evaluated = evaluatedJoints();
  for (std::size_t k = 0; k < evaluated.size(); ++k)
    sum += glm::length(joints[k] - (frame.truth_world[evaluated[k]] - frame.truth_world[0]));
  return sum / static_cast<double>(evaluated.size());
}

// The mean image distance, pixels, of poseeval's joints of a member put at the truth's root.
double imageError(const glm::vec3* joints, const Frame& frame, const Camera& camera) {
  double sum = 0.0;
  const std::vector<int>& evaluated = evaluatedJoints();
  for (std::size_t k = 0; k < evaluated.size(); ++k)
    sum += glm::length(camera.project(frame.truth_world[0] + joints[k]) - frame.truth[evaluated[k]]);
  return sum / static_cast<double>(evaluated.size());
}

struct FloorFrame {
  double err3d_mm = 1e30;      // the member nearest in 3D
  double err2d_px = 1e30;      // the member nearest in the image
  double err3d_of_2d_mm = 0.0; // the 3D error of the member nearest in the image
  std::size_t nearest_2d = 0;
};

FloorFrame treeFloor(const TreeMembers& members, const Frame& frame, const Camera& camera) {
  const std::size_t n = evaluatedJoints().size();
  FloorFrame best;
  for (std::size_t m = 0; m < members.node.size(); ++m) {
    const glm::vec3* r = &members.joints[m * n];
    const double e3 = rootAlignedError(r, frame);
    const double e2 = imageError(r, frame, camera);
    best.err3d_mm = std::min(best.err3d_mm, e3);
    if (e2 < best.err2d_px) {
      best.err2d_px = e2;
      best.err3d_of_2d_mm = e3;
      best.nearest_2d = m;
    }
  }
  return best;
}

// What --floor adds up over the posed frames.
struct FloorSums {
  int frames = 0, nearest_fits_better = 0, best_leaf_fits_better = 0, truth_fits_worse = 0;
  double tracked_2d = 0, tracked_3d = 0, turned_3d = 0, heading_off_deg = 0;
  double floor_3d = 0, floor_2d = 0, floor_3d_of_2d = 0;
  double tracked_distance = 0, nearest_distance = 0, best_leaf_distance = 0, best_leaf_2d = 0;
  double drawn_estimate = 0, drawn_truth = 0;
  double own_3d = 0, truth_torso_3d = 0, truth_torso_legs_3d = 0;
  std::array<double, kNumJoints> joint_3d{};
};

// The least distance of a pose's silhouette, drawn by `fit` at the finest level, over
// placements near `start` (the search TreeFilter's refine makes, from coarser steps).
double drawnDistance(LimbFit& fit, const Pose& pose, Placement placement, const Observation& obs) {
  const int level = static_cast<int>(obs.levels.size()) - 1;
  double distance = fit.distance(pose, placement, obs, level);
  for (double step : {4.0, 2.0, 1.0, 0.5}) {
    for (bool improved = true; improved;) {
      improved = false;
      const Placement b = placement;
      const Placement tries[] = {{b.scale, b.dx + step, b.dy}, {b.scale, b.dx - step, b.dy},
                                 {b.scale, b.dx, b.dy + step}, {b.scale, b.dx, b.dy - step},
                                 {b.scale * (1 + 0.01 * step), b.dx, b.dy}, {b.scale * (1 - 0.01 * step), b.dx, b.dy}};
      for (const Placement& t : tries) {
        const double d = fit.distance(pose, t, obs, level);
        if (d < distance - 1e-9) {
          distance = d;
          placement = t;
          improved = true;
        }
      }
    }
  }
  return distance;
}

void addFloorFrame(const Estimate& e, const Frame& frame, const Observation& obs, const TreeFilter& filter,
                   const Tree& tree, const TreeMembers& members, const RestSkeleton& skeleton, const Camera& camera,
                   LimbFit& fit, FloorSums& fs) {
  const std::vector<int>& evaluated = evaluatedJoints();
  JointSet estimate, truth;
  estimate.camera = e.joints_camera;
  estimate.image = e.joints_working;
  truth.camera = frame.truth_joints;
  truth.image = frame.truth;
  estimate.width = truth.width = static_cast<float>(frame.working.width);
  const FrameAccuracy a = frameAccuracy(estimate, truth);
  ++fs.frames;
  fs.tracked_2d += a.err2d_px;
  fs.tracked_3d += a.mpjpe_mm;
  for (int j : evaluated)
    fs.joint_3d[j] += glm::length((e.joints_camera[j] - e.joints_camera[0]) - (frame.truth_joints[j] - frame.truth_joints[0]));
  // the estimate in the world frame turned about the vertical to the truth's heading
  const JointTransforms world = forwardKinematics(skeleton, e.pose);
  const float off = headingOf(frame.truth_root) - headingOf(e.pose.rotations[0]);
  const glm::quat turn = glm::angleAxis(off, glm::vec3(0.0f, 1.0f, 0.0f));
  std::vector<glm::vec3> turned;
  for (int j : evaluated) turned.push_back(turn * (world.positions[j] - world.positions[0]));
  fs.turned_3d += rootAlignedError(turned.data(), frame);
  fs.heading_off_deg += std::abs(glm::degrees(std::remainder(off, glm::two_pi<float>())));
  // The 3D error were the torso known — the root's rotation and the spine's, neck's, head's and
  // shoulders', what a silhouette seen from the front shows least (their lean towards or away
  // from the camera) — on the estimate's limbs; and were the legs known too.
  const auto error3d = [&](const Pose& pose) {
    const JointTransforms t = forwardKinematics(skeleton, pose);
    std::vector<glm::vec3> rel;
    for (int j : evaluated) rel.push_back(t.positions[j] - t.positions[0]);
    return rootAlignedError(rel.data(), frame);
  };
  Pose known = e.pose;
  for (const Joint j : {Joint::HIPS, Joint::LOWER_BACK, Joint::SPINE, Joint::SPINE1, Joint::NECK, Joint::NECK1,
                        Joint::HEAD, Joint::LEFT_SHOULDER, Joint::RIGHT_SHOULDER})
    known.rotations[index(j)] = frame.truth_pose.rotations[index(j)];
  fs.own_3d += error3d(e.pose);
  fs.truth_torso_3d += error3d(known);
  for (const Joint j : {Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT, Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG,
                        Joint::RIGHT_FOOT})
    known.rotations[index(j)] = frame.truth_pose.rotations[index(j)];
  fs.truth_torso_legs_3d += error3d(known);

  const FloorFrame f = treeFloor(members, frame, camera);
  fs.floor_3d += f.err3d_mm;
  fs.floor_2d += f.err2d_px;
  fs.floor_3d_of_2d += f.err3d_of_2d_mm;
  const double nearest_distance = filter.fitDistance(members.node[f.nearest_2d], obs);
  fs.tracked_distance += e.distance;
  fs.nearest_distance += nearest_distance;
  fs.nearest_fits_better += nearest_distance < e.distance;

  // The whole tree's best-fitting leaf: every leaf placed, the 30 best refined.
  const TreeLevel& leaves = tree.level(tree.levelCount() - 1);
  std::vector<std::pair<double, std::uint32_t>> fits;
  for (std::uint32_t n = leaves.first_node; n < leaves.first_node + leaves.node_count; ++n)
    fits.emplace_back(filter.fitDistance(n, obs, false), n);
  const std::size_t refined = std::min<std::size_t>(30, fits.size());
  std::partial_sort(fits.begin(), fits.begin() + static_cast<std::ptrdiff_t>(refined), fits.end());
  double best_distance = 1e30;
  std::uint32_t best_leaf = 0;
  for (std::size_t q = 0; q < refined; ++q) {
    const double d = filter.fitDistance(fits[q].second, obs);
    if (d < best_distance) {
      best_distance = d;
      best_leaf = fits[q].second;
    }
  }
  double best_leaf_2d = 1e30;  // its member nearest in the image
  for (std::size_t m = 0; m < members.node.size(); ++m)
    if (members.node[m] == best_leaf)
      best_leaf_2d = std::min(best_leaf_2d, imageError(&members.joints[m * evaluated.size()], frame, camera));
  fs.best_leaf_distance += best_distance;
  fs.best_leaf_2d += best_leaf_2d;
  fs.best_leaf_fits_better += best_distance < e.distance - 1e-9;

  // The estimate's pose and the truth's own, drawn from the tree body's mesh: does the silhouette
  // prefer the truth?
  Pose truth_pose = frame.truth_pose;
  truth_pose.root.x = truth_pose.root.z = 0.0f;  // where the tree's poses stand
  const double drawn_estimate = drawnDistance(fit, e.pose, e.placement, obs);
  const double drawn_truth = drawnDistance(fit, truth_pose, e.placement, obs);
  fs.drawn_estimate += drawn_estimate;
  fs.drawn_truth += drawn_truth;
  fs.truth_fits_worse += drawn_truth > drawn_estimate;
}

// The observation of a frame as treefilter makes it from the metas: into `obs`, whose memory
// the last frame's levels leave (reuse), or afresh.
void observe(const Frame& frame, Observation& obs, bool reuse) {
  if (!reuse) obs = Observation();
  obs.window = frame.window;
  obs.working = frame.working;
  obs.person = frame.person;
  obs.blobs = 1;
  obs.levels.resize(frame.levels.size());
  for (std::size_t l = 0; l < frame.levels.size(); ++l) obs.levels[l].assign(frame.levels[l].mask, frame.levels[l].weight, obs.window, obs.working);
}

}  // namespace

int run(int argc, char** argv) {
  std::string tree_path = defaultTreePath(kDefaultBodyName), motion_name = "01_01";
  int frames = 240, skip = 40, repeat = 3, from = 0;
  std::uint32_t seed = 3;
  double distance = 6000.0;
  FilterOptions filter_options;
  std::string trace_path;
  bool floor = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--tree" && has_value) tree_path = argv[++i];
    else if (a == "--motion" && has_value) motion_name = argv[++i];
    else if (a == "--frames" && has_value) frames = std::atoi(argv[++i]);
    else if (a == "--skip" && has_value) skip = std::atoi(argv[++i]);
    else if (a == "--repeat" && has_value) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--distance" && has_value) distance = std::atof(argv[++i]);
    else if (a == "--survivors" && has_value) filter_options.max_survivors = std::atoi(argv[++i]);
    else if (a == "--candidates" && has_value) filter_options.max_prior_candidates = std::atoi(argv[++i]);
    else if (a == "--trace" && has_value) trace_path = argv[++i];
    else if (a == "--turn-smoothing" && has_value) filter_options.turn_smoothing = std::atof(argv[++i]);
    else if (a == "--heading-quantum" && has_value) filter_options.heading_quantum = std::atof(argv[++i]);
    else if (a == "--from" && has_value) from = std::atoi(argv[++i]);
    else if (a == "--seed" && has_value) seed = static_cast<std::uint32_t>(std::atoi(argv[++i]));
    else if (a == "--prior-floor" && has_value) filter_options.prior_floor = std::atof(argv[++i]);
    else if (a == "--part-floor" && has_value) filter_options.part_floor = std::atof(argv[++i]);
    else if (a == "--fit-limbs") filter_options.fit_limbs = true;
    else if (a == "--fit-afresh") filter_options.fit_from_last = false;
    else if (a == "--fit-interval" && has_value) filter_options.fit_interval = std::max(1, std::atoi(argv[++i]));
    else if (a == "--floor") floor = true;
    else {
      const bool help = a == "--help" || a == "-h";
      std::fprintf(help ? stdout : stderr, "usage: %s [--tree FILE] [--motion NAME|BVH] [--frames N] [--skip N] "
                   "[--repeat N] [--distance MM] [--survivors N] [--candidates N] [--turn-smoothing W] "
                   "[--heading-quantum RAD] [--prior-floor F] [--part-floor F] [--from N] [--seed N] "
                   "[--trace FILE] [--fit-limbs [--fit-afresh] [--fit-interval N]] [--floor]\n", argv[0]);
      return help ? 0 : 2;
    }
  }
  const Tree tree = Tree::load(tree_path);
  BodyModel body = loadBodyModel(tree.body());
  const std::string motion_path =
      motion_name.find('/') != std::string::npos ? motion_name : bundledMotionPath(motion_name);
  Motion motion = loadMotion(motion_path, body.skeleton, MotionLoadOptions());

  // The frames: mocapsrc's defaults of the speed benchmark (lead-in 1 s, noise 3, the street).
  SceneOptions scene_options;
  scene_options.lead_in = 1.0;
  scene_options.sensor_noise = 3.0f;
  scene_options.seed = seed;
  const cv::Mat background = cv::imread(dataPath("scenes/vtest/background.png"), cv::IMREAD_COLOR);
  cv::Mat background_rgb;
  cv::cvtColor(background, background_rgb, cv::COLOR_BGR2RGB);
  SyntheticScene scene(body, std::move(motion), background_rgb, scene_options);
  Camera camera = Camera::standard(320, 240);
  camera.placement.distance = static_cast<float>(distance);
  Renderer renderer;
  BackgroundOptions background_options;
  background_options.learn_frames = 30;
  BackgroundModel model(cv::Size(320, 240), background_options);
  const MaskCleanupOptions cleanup;
  std::vector<Frame> clip;
  cv::Mat rgb, bgr, classes;
  for (int f = 0; static_cast<int>(clip.size()) < frames; ++f) {
    SceneTruth truth;
    if (!scene.render(f / 30.0, static_cast<std::uint64_t>(f), camera, renderer, rgb, truth)) break;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    if (!model.learned()) {
      model.addLearningFrame(bgr);
      continue;
    }
    model.classify(bgr, classes);
    cv::Mat mask = cv::Mat::zeros(bgr.size(), CV_8U);
    extractSilhouette(classes, cleanup, mask);
    classes.setTo(static_cast<int>(PixelClass::kForeground), mask);
    model.adapt(bgr, classes);
    if (!truth.present) continue;
    if (from > 0) {
      --from;
      continue;
    }
    Frame frame;
    frame.working = mask.size();
    frame.person = cv::boundingRect(mask);
    if (frame.person.area() == 0) continue;
    const PyramidOptions pyramid;
    const cv::Rect window = pyramidWindow(frame.person, pyramid.levels[0], pyramid.margin);
    frame.window = window;
    frame.levels = computePyramid(mask, window, pyramid);
    frame.truth = truth.joints_image;
    frame.truth_root = truth.pose.rotations[0];
    frame.truth_position = truth.root_camera;
    frame.truth_joints = truth.joints_camera;
    frame.truth_world = truth.world.positions;
    frame.truth_pose = truth.pose;
    clip.push_back(std::move(frame));
  }
  std::printf("tree %s: %u nodes; %zu frames of %s, the first %d not timed, best of %d runs\n",
              tree_path.c_str(), tree.nodeCount(), clip.size(), motion_name.c_str(), skip, repeat);

  std::vector<double> best(clip.size(), 1e30), fresh(clip.size(), 1e30), reused(clip.size(), 1e30),
      occluded(clip.size(), 1e30);
  Observation obs;
  double error = 0.0, error_swapped = 0.0;
  unsigned long long checksum = 0;
  int evaluated = 0, posed = 0;
  OcclusionTest occlusion(body, tree.camera());
  std::string trace;
  if (floor) repeat = 1;
  const TreeMembers members = floor ? leafMembers(tree, body.skeleton) : TreeMembers();
  FloorSums fs;
  LimbFitOptions drawn;
  drawn.inside_floor = 0.0;  // the likelihood's weights, as the tree's search has them
  LimbFit fit(body, tree.camera(), drawn);
  for (int r = 0; r < repeat; ++r) {
    trace = "frame,err2d_px,err2d_swapped_px,truth_heading_deg,estimate_heading_deg,node,member,truth_x_mm,truth_z_mm,"
            "estimate_x_mm,estimate_z_mm,truth_out_left,truth_out_right,estimate_out_left,estimate_out_right,"
            "truth_forward_left,truth_forward_right,estimate_forward_left,estimate_forward_right\n";
    TreeFilter filter(tree, body.skeleton, filter_options);
    filter.setBody(body);
    std::array<bool, kNumBodyParts> hidden{};
    error = error_swapped = 0.0;
    checksum = 0;
    evaluated = posed = 0;
    for (std::size_t i = 0; i < clip.size(); ++i) {
      auto ms = [](Clock::time_point since) {
        return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
      };
      auto start = Clock::now();
      observe(clip[i], obs, false);
      fresh[i] = std::min(fresh[i], ms(start));
      start = Clock::now();
      observe(clip[i], obs, true);
      reused[i] = std::min(reused[i], ms(start));
      start = Clock::now();
      const Estimate e = filter.step(obs, &hidden);
      best[i] = std::min(best[i], ms(start));
      start = Clock::now();
      hidden = e.has_pose ? occlusion.hiddenParts(e.tree_pose) : std::array<bool, kNumBodyParts>{};
      occluded[i] = std::min(occluded[i], ms(start));
      checksum = checksum * 1000003ULL + e.node * 131ULL + e.member;
      if (!e.has_pose) continue;
      ++posed;
      evaluated += e.evaluated;
      double sum = 0.0, swapped = 0.0;
      for (int j = 0; j < kNumJoints; ++j) {
        sum += glm::length(e.joints_working[j] - clip[i].truth[j]);
        swapped += glm::length(e.joints_working[j] - clip[i].truth[mirrorJoint(j)]);
      }
      error += sum / kNumJoints;
      error_swapped += std::min(sum, swapped) / kNumJoints;
      if (floor) addFloorFrame(e, clip[i], obs, filter, tree, members, body.skeleton, camera, fit, fs);
      // the move recogniser's arm features (gesture/features.h), each pose by its own dimensions
      const glm::vec3 up(0.0f, -1.0f, 0.0f);
      const PoseFeatures t = poseFeatures(clip[i].truth_joints, measureBody(clip[i].truth_joints), up);
      const PoseFeatures f = poseFeatures(e.joints_camera, measureBody(e.joints_camera), up);
      char line[320];
      std::snprintf(line, sizeof line,
                    "%zu,%.3f,%.3f,%.1f,%.1f,%u,%u,%.0f,%.0f,%.0f,%.0f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f\n", i,
                    sum / kNumJoints, swapped / kNumJoints, glm::degrees(headingOf(clip[i].truth_root)),
                    glm::degrees(headingOf(e.pose.rotations[0])), e.node, e.member, clip[i].truth_position.x,
                    clip[i].truth_position.z, e.root_camera.x, e.root_camera.z, t.arms[0].lateral, t.arms[1].lateral,
                    f.arms[0].lateral, f.arms[1].lateral, t.arms[0].forward, t.arms[1].forward, f.arms[0].forward,
                    f.arms[1].forward);
      trace += line;
    }
  }
  auto timed_part = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + std::min<std::size_t>(skip, v.size()), v.end());
  };
  std::printf("observation from the levels: median %.3f ms afresh, %.3f ms in the last frame's memory\n",
              percentile(timed_part(fresh), 0.5), percentile(timed_part(reused), 0.5));
  const std::vector<double> occlusion_ms = timed_part(occluded);
  std::printf("DM2's occlusion test (a part-ID render of the estimate, unless the pose is the last "
              "frame's): mean %.3f ms, p95 %.3f ms\n",
              std::accumulate(occlusion_ms.begin(), occlusion_ms.end(), 0.0) / std::max<std::size_t>(1, occlusion_ms.size()),
              percentile(occlusion_ms, 0.95));
  const std::vector<double> timed = timed_part(best);
  std::printf("step: median %.3f ms, p95 %.3f ms, mean %.3f ms over %zu frames\n", percentile(timed, 0.5),
              percentile(timed, 0.95),
              timed.empty() ? 0.0 : std::accumulate(timed.begin(), timed.end(), 0.0) / timed.size(), timed.size());
  std::printf("posed %d of %zu, mean 2D error %.3f px, %.0f likelihoods a frame, checksum %016llx\n", posed,
              clip.size(), posed ? error / posed : 0.0, posed ? static_cast<double>(evaluated) / posed : 0.0,
              checksum);
  std::printf("mean 2D error, each frame against the truth or its left-right swap, whichever is nearer (the "
              "silhouette's depth-flipped twin): %.3f px\n", posed ? error_swapped / posed : 0.0);
  if (floor) {
    const double k = std::max(1, fs.frames);
    std::printf("--floor, over the %d posed frames, poseeval's joints (2D px at 320 wide, 3D mm after aligning the "
                "roots), %zu leaf members:\n", fs.frames, members.node.size());
    std::printf("  the estimate: 2D %.2f px, 3D %.1f mm; turned to the truth's heading %.1f mm (it is %.1f deg off)\n",
                fs.tracked_2d / k, fs.tracked_3d / k, fs.turned_3d / k, fs.heading_off_deg / k);
    std::printf("  the estimate's limbs on the truth's torso (root, spine, neck, head, shoulders): 3D %.1f mm, with the truth's "
                "legs too %.1f mm (the estimate's own, computed the same way: %.1f mm)\n",
                fs.truth_torso_3d / k, fs.truth_torso_legs_3d / k, fs.own_3d / k);
    std::printf("  the member nearest in 3D: %.1f mm\n", fs.floor_3d / k);
    std::printf("  the member nearest in the image: 2D %.2f px, 3D %.1f mm\n", fs.floor_2d / k, fs.floor_3d_of_2d / k);
    std::printf("  silhouette distance (the tree's leaves, as the search has it): the estimate's %.4f; the leaf of the "
                "member nearest in the image %.4f, better in %d frames; the whole tree's best leaf %.4f, better in %d "
                "frames, its member nearest in the image 2D %.2f px\n", fs.tracked_distance / k, fs.nearest_distance / k,
                fs.nearest_fits_better, fs.best_leaf_distance / k, fs.best_leaf_fits_better, fs.best_leaf_2d / k);
    std::printf("  silhouette distance (the tree body's mesh drawn): the estimate's pose %.4f, the truth's own pose "
                "%.4f, worse in %d frames\n", fs.drawn_estimate / k, fs.drawn_truth / k, fs.truth_fits_worse);
    std::printf("  the estimate's 3D error by joint (mm):");
    for (int j : evaluatedJoints())
      std::printf(" %s %.0f", std::string(kJointNames[j]).c_str(), fs.joint_3d[j] / k);
    std::printf("\n");
  }
  if (!trace_path.empty()) {
    std::FILE* f = std::fopen(trace_path.c_str(), "w");
    if (!f || std::fputs(trace.c_str(), f) < 0 || std::fclose(f) != 0) {
      std::fprintf(stderr, "cannot write %s\n", trace_path.c_str());
      return 1;
    }
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}
