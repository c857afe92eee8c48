// LimbFit alone (treefilter's fit-limbs), without the tree: poses of a bundled clip rendered by
// the renderer and cut out as silpyramid would, each fitted from the same pose with its arms and
// legs put off by 12–20°, as the tree leaves them. A benchmark, not a test: it prints numbers —
// the time of a fit and of one try (a limb's silhouette rasterised and compared), and how close
// the fits come. Each fit's time is the fastest of `--repeat`, so that a busy moment of the
// machine does not count.
//
//   limb_fit_bench [--motion NAME|BVH] [--poses N] [--repeat N] [--level N] [--rounds N]
//                  [--passes N] [--floor W]
//
// --level is the pyramid level fitted at, coarse to fine from 0 (default: the middle, as
// treefilter's); --rounds, --passes and --floor set those LimbFitOptions (inside_floor).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "filter/limb_fit.h"
#include "filter/observation.h"
#include "mocap/retarget.h"
#include "render/renderer.h"
#include "tree/pose_database.h"
#include "util/percentile.h"

using namespace mocap;

namespace {

using Clock = std::chrono::steady_clock;

// `pose` with `joint` turned by `angle` (radians) about the line of sight through it.
Pose swung(const BodyModel& body, const Camera& camera, Pose pose, Joint joint, float angle) {
  const JointTransforms t = forwardKinematics(body.skeleton, pose);
  const glm::vec3 sight = glm::normalize(t.positions[index(joint)] - camera.centre());
  const glm::quat parent = t.rotations[kJointParents[index(joint)]];
  pose.rotations[index(joint)] =
      glm::normalize(glm::inverse(parent) * glm::angleAxis(angle, sight) * parent * pose.rotations[index(joint)]);
  return pose;
}

}  // namespace

int main(int argc, char** argv) {
  std::string motion_name = "13_42";
  int poses = 40, repeat = 5, level = -1;
  LimbFitOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--motion" && has_value) motion_name = argv[++i];
    else if (a == "--poses" && has_value) poses = std::max(1, std::atoi(argv[++i]));
    else if (a == "--repeat" && has_value) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--level" && has_value) level = std::atoi(argv[++i]);
    else if (a == "--rounds" && has_value) options.rounds = std::atoi(argv[++i]);
    else if (a == "--passes" && has_value) options.passes = std::atoi(argv[++i]);
    else if (a == "--floor" && has_value) options.inside_floor = std::atof(argv[++i]);
    else {
      const bool help = a == "--help" || a == "-h";
      std::fprintf(help ? stdout : stderr, "usage: %s [--motion NAME|BVH] [--poses N] [--repeat N] [--level N] "
                   "[--rounds N] [--passes N] [--floor W]\n",
                   argv[0]);
      return help ? 0 : 2;
    }
  }
  try {
    const BodyModel body = loadBodyModel();
    const Camera camera = Camera::standard();
    const std::string motion_path =
        motion_name.find('/') != std::string::npos ? motion_name : bundledMotionPath(motion_name);
    const Motion motion = loadMotion(motion_path, body.skeleton, MotionLoadOptions());
    if (motion.poses.empty()) throw std::runtime_error(motion_path + " has no frames");
    Renderer renderer;
    LimbFit fit(body, camera, options);
    const double sigma = 0.005;  // treefilter's default likelihood σ
    std::vector<double> fit_us, try_us;
    double before = 0, after = 0;
    long tries = 0;
    int fitted_level = level;
    for (int n = 0; n < poses; ++n) {
      // the clip's poses at even steps, the root put where the camera sees it whole
      Pose truth = motion.poses[static_cast<std::size_t>(n) * motion.poses.size() / poses];
      truth.root = glm::vec3(0.0f, truth.root.y, 0.0f);
      PosedBody posed;
      poseBody(body, truth, posed);
      RenderMesh mesh{posed.vertices, body.triangles, body.triangle_parts};
      const Observation obs = observeMask(renderer.renderSilhouette(mesh, camera));
      if (obs.empty()) continue;
      const int l = level >= 0 ? std::min(level, static_cast<int>(obs.levels.size()) - 1)
                               : static_cast<int>(obs.levels.size()) - 2;
      fitted_level = l;
      // the limbs off as the tree's nearest pose leaves them
      Pose start = swung(body, camera, truth, Joint::LEFT_ARM, 0.30f);
      start = swung(body, camera, start, Joint::RIGHT_FORE_ARM, -0.35f);
      start = swung(body, camera, start, Joint::LEFT_UP_LEG, 0.21f);
      start = swung(body, camera, start, Joint::RIGHT_LEG, -0.25f);
      // the render is the canonical frame itself: the identity placement
      const Placement placement{1.0, 0.0, 0.0};
      double best = 1e30;
      LimbFitResult r;
      for (int k = 0; k < repeat; ++k) {
        const auto t0 = Clock::now();
        fit.fit(start, placement, obs, l, sigma, &r);
        best = std::min(best, std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      }
      fit_us.push_back(best);
      try_us.push_back(best / std::max(1, r.evaluations));
      before += r.distance_before;
      after += r.distance_after;
      tries += r.evaluations;
    }
    const double m = static_cast<double>(fit_us.size());
    std::printf("%zu poses of %s, fitted at pyramid level %d, the fastest of %d each\n", fit_us.size(),
                motion_name.c_str(), fitted_level, repeat);
    std::printf("fit: median %.0f us, p95 %.0f us; %.0f tries a fit, median %.1f us a try\n",
                percentile(fit_us, 0.5), percentile(fit_us, 0.95), tries / m, percentile(try_us, 0.5));
    std::printf("normalised distance: %.5f before, %.5f after\n", before / m, after / m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "limb_fit_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
