// Prints how long reading and retargeting the shipped clips (or the BVH files given) takes.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mocap/retarget.h"
#include "mocap/test_skeleton.h"
#include "util/data_path.h"

int main(int argc, char** argv) {
  using Clock = std::chrono::steady_clock;
  std::vector<std::string> clips(argv + 1, argv + argc);
  if (clips.empty()) {
    for (const auto& entry : std::filesystem::directory_iterator(mocap::dataPath("motions/cmu")))
      if (entry.path().extension() == ".bvh") clips.push_back(entry.path().string());
    std::sort(clips.begin(), clips.end());
  }
  const mocap::RestSkeleton skeleton = mocap::test::aPoseSkeleton();
  std::printf("%-16s %9s %7s %10s %12s\n", "clip", "bytes", "frames", "read ms", "retarget ms");
  for (const std::string& path : clips) {
    double read_ms = 1e30, retarget_ms = 1e30;
    int frames = 0;
    for (int run = 0; run < 5; ++run) {  // best of five: the file is in the page cache after the first
      const auto t0 = Clock::now();
      const mocap::Bvh bvh = mocap::readBvh(path);
      const auto t1 = Clock::now();
      const mocap::Motion motion = mocap::retarget(bvh, mocap::detectJointMap(bvh), skeleton);
      const auto t2 = Clock::now();
      read_ms = std::min(read_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
      retarget_ms = std::min(retarget_ms, std::chrono::duration<double, std::milli>(t2 - t1).count());
      frames = bvh.num_frames;
    }
    std::printf("%-16s %9ju %7d %10.1f %12.1f\n", std::filesystem::path(path).filename().c_str(),
                static_cast<std::uintmax_t>(std::filesystem::file_size(path)), frames, read_ms, retarget_ms);
  }
  return 0;
}
