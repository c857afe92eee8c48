// Writes the move clips of models/motions/moves: one BVH per move of the game and all-moves.bvh,
// the six one after the other, keyframed on the default body's rest skeleton (move_clips.h).
//
//   build/libcore/make_move_clips [directory]     (default: models/motions/moves of the source)
#include <cstdio>
#include <exception>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "gesture/move_clips.h"
#include "util/data_path.h"

namespace {

void write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2) {
    std::fprintf(stderr, "usage: %s [directory]\n", argv[0]);
    return 2;
  }
  const std::string directory = argc > 1 ? argv[1] : std::string(MOCAP_SOURCE_DATA_DIR) + "/motions/moves";
  try {
    const mocap::BodyModel body = mocap::loadBodyModel(mocap::kDefaultBodyName);
    struct Clip {
      std::string name;
      std::vector<mocap::KeyFrame> keys;
    };
    std::vector<Clip> clips;
    for (int m = 0; m < mocap::kNumMoves; ++m) {
      const auto move = static_cast<mocap::Move>(m);
      clips.push_back({mocap::moveName(move), mocap::moveKeys(move)});
    }
    clips.push_back({"all-moves", mocap::allMovesKeys()});
    for (const Clip& clip : clips) {
      const std::vector<mocap::Pose> poses = mocap::animate(body.skeleton, clip.keys, mocap::kMoveClipFps);
      const std::string path = directory + "/" + clip.name + ".bvh";
      write(path, mocap::moveClipBvh(body.skeleton, poses, mocap::kMoveClipFps));
      std::printf("%s: %zu frames, %.2f s\n", path.c_str(), poses.size(),
                  (poses.size() - 1) / mocap::kMoveClipFps);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return 0;
}
