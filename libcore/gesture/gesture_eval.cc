// Precision and recall of the move recogniser on its test clips (libcore/gesture/test_clips.h):
// the move clips of models/motions/moves and every CMU clip of models/motions/cmu, played on
// several bodies at several frame rates, poses as mocapsrc's ground truth. Prints the tables of
// docs/elements/gesture.md.
//
//   build/libcore/gesture_eval
#include <cstdio>
#include <exception>
#include <random>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "gesture/evaluation.h"
#include "gesture/test_clips.h"
#include "mocap/retarget.h"

namespace {

using namespace mocap;

// `noise_mm`: the standard deviation of Gaussian noise added to every coordinate of every joint,
// independently in every frame (a crude stand-in for an estimate's errors).
GestureScore scoreClips(const BodyModel& body, double fps, const std::vector<test::AnnotatedClip>& clips,
                        std::vector<std::string>* log, float noise_mm = 0.0f) {
  GestureScore total;
  std::mt19937 rng(1);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  for (const test::AnnotatedClip& clip : clips) {
    const Motion motion = loadMotion(clip.path, body.skeleton);
    std::vector<PoseSample> poses = test::poseStream(motion, body.skeleton, fps);
    if (noise_mm > 0.0f)
      for (PoseSample& p : poses)
        for (glm::vec3& j : p.joints) j += noise_mm * glm::vec3(gauss(rng), gauss(rng), gauss(rng));
    const std::vector<Gesture> found = test::recognise(poses);
    const GestureScore score = scoreGestures(clip.moves, found);
    total += score;
    if (log) log->push_back(clip.name + ": " + test::describe(found));
  }
  return total;
}

void printTable(const GestureScore& s) {
  std::printf("| move | performed | recognised | correct | false | missed | precision | recall |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int m = 0; m < kNumMoves; ++m) {
    const Move move = static_cast<Move>(m);
    std::printf("| %s | %d | %d | %d | %d | %d | %.2f | %.2f |\n", moveName(move), s.expected[m],
                s.recognised[m], s.true_positives[m], s.falsePositives(move), s.misses(move),
                s.precision(move), s.recall(move));
  }
  int e = 0, r = 0, t = 0;
  for (int m = 0; m < kNumMoves; ++m) {
    e += s.expected[m];
    r += s.recognised[m];
    t += s.true_positives[m];
  }
  std::printf("| all | %d | %d | %d | %d | %d | %.2f | %.2f |\n\n", e, r, t, r - t, e - t, s.precision(),
              s.recall());
}

}  // namespace

int main() {
  try {
    std::vector<test::AnnotatedClip> clips = test::moveClips();
    for (const test::AnnotatedClip& c : test::cmuClips()) clips.push_back(c);
    const BodyModelLoader loader;

    std::vector<std::string> log;
    const BodyModel a5 = loader.load(kDefaultBodyName);
    std::printf("## Body %s, 30 fps, all clips\n\n", kDefaultBodyName);
    printTable(scoreClips(a5, 30.0, clips, &log));

    std::printf(
        "## Every body and rate\n\n| body | fps | performed | recognised | correct | precision | recall |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (const char* name : {"boy110", "9AR", "A5", "A7"}) {
      const BodyModel body = loader.load(name);
      for (double fps : {15.0, 30.0, 60.0}) {
        const GestureScore s = scoreClips(body, fps, clips, nullptr);
        int e = 0, r = 0, t = 0;
        for (int m = 0; m < kNumMoves; ++m) {
          e += s.expected[m];
          r += s.recognised[m];
          t += s.true_positives[m];
        }
        std::printf("| %s | %.0f | %d | %d | %d | %.2f | %.2f |\n", name, fps, e, r, t, s.precision(),
                    s.recall());
      }
    }
    std::printf(
        "\n## Noise on every joint (%s, 30 fps)\n\n| noise (mm) | performed | recognised | correct | "
        "precision | recall |\n|---|---|---|---|---|---|\n",
        kDefaultBodyName);
    for (float noise : {10.0f, 20.0f, 40.0f, 60.0f}) {
      const GestureScore s = scoreClips(a5, 30.0, clips, nullptr, noise);
      int e = 0, r = 0, t = 0;
      for (int m = 0; m < kNumMoves; ++m) {
        e += s.expected[m];
        r += s.recognised[m];
        t += s.true_positives[m];
      }
      std::printf("| %.0f | %d | %d | %d | %.2f | %.2f |\n", noise, e, r, t, s.precision(), s.recall());
    }
    std::printf("\n## What was recognised (%s, 30 fps)\n\n", kDefaultBodyName);
    for (const std::string& line : log) std::printf("- %s\n", line.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gesture_eval: %s\n", e.what());
    return 1;
  }
  return 0;
}
