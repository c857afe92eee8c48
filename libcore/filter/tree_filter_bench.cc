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
//                     [--seed N] [--trace FILE]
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
};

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
    else {
      const bool help = a == "--help" || a == "-h";
      std::fprintf(help ? stdout : stderr, "usage: %s [--tree FILE] [--motion NAME|BVH] [--frames N] [--skip N] "
                   "[--repeat N] [--distance MM] [--survivors N] [--candidates N] [--turn-smoothing W] "
                   "[--heading-quantum RAD] [--prior-floor F] [--part-floor F] [--from N] [--seed N] "
                   "[--trace FILE] [--fit-limbs]\n", argv[0]);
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
