// Rendering rates of the OSMesa renderer: silhouettes, part-ID images and shaded images per
// second at 320×240 and 640×480 (and the pyramid's smaller sizes), on one thread and on two (one
// Renderer each), for the real body mesh (MakeHuman proxy741, the default body size, 1,460
// triangles) in changing poses — or with --synthetic the test figure of 1,552 triangles; with
// back-face culling; and batched (the tree builder's case). A benchmark, not a test: it prints
// numbers.
//
//   render_bench [seconds per measurement, default 1] [--synthetic] [--keep-heap]
//
// Rates are wall-clock images per second, summed over the threads; "cpu ms" is the process's
// CPU time (all threads, llvmpipe's included) per image on one thread, which is what to compare
// on a busy machine. Mesa's environment applies (see renderer.h): try LP_NUM_THREADS=0, 1, 2
// and GALLIUM_DRIVER=softpipe. --keep-heap stops glibc from returning freed heap to the system
// (M_TRIM_THRESHOLD), which llvmpipe's per-frame allocations otherwise re-fault every frame
// when a batch bins many triangles.
#include <malloc.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>
#include <thread>
#include <vector>

#include "body/body_model.h"
#include "render/renderer.h"
#include "render/synthetic_figure.h"

using namespace mocap;

namespace {

enum class Kind { kSilhouette, kPartIds, kShaded };

const char* name(Kind kind) {
  switch (kind) {
    case Kind::kSilhouette: return "silhouette";
    case Kind::kPartIds: return "part-ID";
    case Kind::kShaded: return "shaded RGBA";
  }
  return "";
}

// Arm swings, so that every frame uploads new vertices as the tree builder's would.
std::vector<RenderMesh> syntheticPoses(int count) {
  std::vector<RenderMesh> meshes;
  for (int i = 0; i < count; ++i) {
    const float a = 3.14159265f * i / count;
    synthetic::FigureOptions o;
    o.left_upper_arm = glm::vec3(std::sin(a), -std::cos(a), 0.3f);
    o.left_fore_arm = glm::vec3(std::sin(a), -std::cos(a), 0.6f);
    o.right_upper_arm = glm::vec3(-std::sin(0.5f * a), -std::cos(0.5f * a), 0.0f);
    o.right_fore_arm = glm::vec3(-std::sin(a), std::cos(a), 0.4f);
    meshes.push_back(synthetic::figure(o));
  }
  return meshes;
}

std::vector<RenderMesh> bodyPoses(int count) {
  const BodyModel body = loadBodyModel();
  std::vector<RenderMesh> meshes;
  PosedBody posed;
  for (int i = 0; i < count; ++i) {
    const float a = 3.14159265f * i / count;
    Pose pose = Pose::rest(body.skeleton);
    pose.rotations[index(Joint::LEFT_ARM)] = glm::angleAxis(2.0f * a, glm::vec3(0, 0, 1));
    pose.rotations[index(Joint::RIGHT_ARM)] = glm::angleAxis(-a, glm::normalize(glm::vec3(1, 0, 1)));
    pose.rotations[index(Joint::LEFT_UP_LEG)] = glm::angleAxis(-0.8f * a, glm::vec3(1, 0, 0));
    pose.rotations[index(Joint::HIPS)] = glm::angleAxis(0.5f * a, glm::vec3(0, 1, 0));
    poseBody(body, pose, posed);
    meshes.push_back({posed.vertices, body.triangles, body.triangle_parts, posed.normals});
  }
  return meshes;
}

using Clock = std::chrono::steady_clock;

double processCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

struct Rate {
  double images_per_second = 0;
  double cpu_ms_per_image = 0;
};

// Images per second summed over `threads` threads, each with its own Renderer, each rendering
// `batch` images a call (batch 1: one call per image).
Rate measure(Kind kind, const Camera& camera, int threads, int batch,
               const std::vector<RenderMesh>& meshes, double seconds,
               const RendererOptions& options = RendererOptions()) {
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::vector<long> done(threads, 0);
  std::vector<double> elapsed(threads, 0.0);
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] {
      Renderer renderer(options);
      std::vector<const RenderMesh*> group;
      for (int i = 0; i < batch; ++i) group.push_back(&meshes[(t * 7 + i) % meshes.size()]);
      // Warm up: the first draw compiles shader variants.
      renderer.renderSilhouettes(group, camera);
      renderer.renderPartIds(meshes[0], camera);
      renderer.renderShaded(meshes[0], camera);
      ++ready;
      while (!go) std::this_thread::yield();
      const auto start = Clock::now();
      long images = 0;
      size_t next = t;
      std::chrono::duration<double> run{0};
      while (run.count() < seconds) {
        const RenderMesh& mesh = meshes[next++ % meshes.size()];
        if (batch > 1) {
          group.front() = &mesh;
          if (kind == Kind::kSilhouette)
            renderer.renderSilhouettes(group, camera);
          else
            renderer.renderPartIdImages(group, camera);
          images += batch;
        } else {
          if (kind == Kind::kSilhouette)
            renderer.renderSilhouette(mesh, camera);
          else if (kind == Kind::kPartIds)
            renderer.renderPartIds(mesh, camera);
          else
            renderer.renderShaded(mesh, camera);
          ++images;
        }
        run = Clock::now() - start;
      }
      done[t] = images;
      elapsed[t] = run.count();
    });
  }
  while (ready < threads) std::this_thread::yield();
  const double cpu_start = processCpuSeconds();
  go = true;
  for (auto& w : workers) w.join();
  const double cpu = processCpuSeconds() - cpu_start;
  Rate rate;
  long images = 0;
  for (int t = 0; t < threads; ++t) {
    rate.images_per_second += done[t] / elapsed[t];
    images += done[t];
  }
  rate.cpu_ms_per_image = 1e3 * cpu / std::max(images, 1L);
  return rate;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 1.0;
  bool keep_heap = false, synthetic = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--keep-heap")
      keep_heap = true;
    else if (arg == "--synthetic")
      synthetic = true;
    else
      seconds = std::atof(argv[i]);
  }
  if (keep_heap) {
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
  }
  std::vector<RenderMesh> meshes;
  std::string mesh_name = "synthetic figure";
  if (!synthetic) {
    try {
      meshes = bodyPoses(64);
      mesh_name = std::string("body ") + kDefaultBodyName + " (proxy741)";
    } catch (const std::exception& e) {
      std::printf("no body model (%s): using the synthetic figure\n", e.what());
    }
  }
  if (meshes.empty()) meshes = syntheticPoses(64);
  {
    Renderer probe;
    const char* lp = std::getenv("LP_NUM_THREADS");
    const char* gallium = std::getenv("GALLIUM_DRIVER");
    std::printf("driver: %s  (GALLIUM_DRIVER=%s, LP_NUM_THREADS=%s, %u hardware threads)\n",
                probe.driver().c_str(), gallium ? gallium : "unset", lp ? lp : "unset",
                std::thread::hardware_concurrency());
    std::printf("mesh: %s, %zu triangles, %zu vertices, 64 poses; %.1f s a measurement%s\n",
                mesh_name.c_str(), meshes[0].triangles.size(), meshes[0].vertices.size(),
                seconds, keep_heap ? "; --keep-heap" : "");
    // Whether culling is exact for this mesh: a closed mesh loses no pixel.
    RendererOptions culling;
    culling.cull_back_faces = true;
    Renderer culled(culling);
    long lost = 0;
    for (const RenderMesh& m : meshes) {
      cv::Mat diff;
      cv::absdiff(probe.renderSilhouette(m, Camera()), culled.renderSilhouette(m, Camera()), diff);
      lost += cv::countNonZero(diff);
    }
    std::printf("back-face culling changes %ld silhouette pixels over the 64 poses at 320x240\n\n",
                lost);
  }

  const auto row = [&](Kind kind, cv::Size size, int batch, const RendererOptions& options) {
    const Camera camera = Camera::standard(size.width, size.height);
    const Rate one = measure(kind, camera, 1, batch, meshes, seconds, options);
    const Rate two = measure(kind, camera, 2, batch, meshes, seconds, options);
    std::printf("%-12s %4dx%-4d %5d %10.0f %10.3f %10.0f\n", name(kind), size.width, size.height,
                batch, one.images_per_second, one.cpu_ms_per_image, two.images_per_second);
  };
  const auto header = [](const char* title) {
    std::printf("%s\n%-12s %-9s %5s %10s %10s %10s\n", title, "images/s", "size", "batch",
                "1 thread", "cpu ms", "2 threads");
  };

  header("one image a call");
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(640, 480), cv::Size(160, 120), cv::Size(80, 60)})
    for (const Kind kind : {Kind::kSilhouette, Kind::kPartIds, Kind::kShaded})
      row(kind, size, 1, RendererOptions());

  RendererOptions culling;
  culling.cull_back_faces = true;
  header("\nwith RendererOptions::cull_back_faces");
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(640, 480)})
    for (const Kind kind : {Kind::kSilhouette, Kind::kPartIds, Kind::kShaded})
      row(kind, size, 1, culling);

  header("\nbatched: tiles of one framebuffer, one read-back a call");
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(80, 60)})
    for (const int batch : {4, 16})
      for (const Kind kind : {Kind::kSilhouette, Kind::kPartIds}) row(kind, size, batch, RendererOptions());
  return 0;
}
