// The tree's numbers (docs/tree.md, "Figures"): build time per phase, nodes per level, file size
// and what it is made of, resident memory of a loaded tree, and what a node's silhouette costs
// the tracker — forEachSpan alone and spanWeightedXor against a prefix-summed weight map — at
// each level, against the dense weighted XOR. A benchmark, not a test: it prints numbers.
//
//   tree_bench [--tree FILE | --poses N] [--keep FILE] [--png FILE] [--seconds S]
//
// Without --tree it builds the default tree (or one of N poses) first, like `mocap-tree build`,
// into a temporary file (or --keep FILE). --png writes a picture of the levels: rows of
// level-0 nodes, each with children at level 1 and grandchildren at level 2.
#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "silhouette/pyramid.h"
#include "tree/tree.h"
#include "tree/tree_builder.h"
#include "tree/tree_format.h"

using namespace mocap;

namespace {

using Clock = std::chrono::steady_clock;

double rssMegabytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  return 0.0;
}

std::string machine() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads";
}

// An observed silhouette for timing: a node's silhouette from another part of the tree, shifted
// a little, with its nwXOR weight map (silhouette/pyramid.h), as the tracker sees one.
PyramidLevel observedLevel(const Tree& tree, int l) {
  const TreeLevel& lv = tree.level(l);
  const std::uint32_t n = lv.first_node + lv.node_count / 3;
  cv::Mat mask = tree.silhouetteMask(n);
  cv::Mat shifted = cv::Mat::zeros(mask.size(), CV_8U);
  const int dx = std::max(1, lv.width / 80);
  mask(cv::Rect(0, 0, mask.cols - dx, mask.rows)).copyTo(shifted(cv::Rect(dx, 0, mask.cols - dx, mask.rows)));
  PyramidLevel level;
  level.allocate(mask.size());
  shifted.copyTo(level.mask);
  PyramidOptions options;
  computeLevel(level, options);
  return level;
}

void printSizes(const std::string& path, const Tree& tree) {
  treefile::Header h;
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(&h), sizeof h);
  const double mb = 1e6;
  std::printf("file %s: %.2f MB\n", path.c_str(), static_cast<double>(h.file_bytes) / mb);
  std::printf("  node records    %7.2f MB  (%u stored nodes of %u, 32 bytes each)\n", h.nodes.bytes / mb,
              h.stored_node_count, h.node_count);
  std::printf("  spreads         %7.2f MB  (16 bytes a stored node)\n", h.spreads.bytes / mb);
  std::printf("  configurations  %7.2f MB  (%u, 112 bytes each)\n", h.configs.bytes / mb, h.config_count);
  std::printf("  silhouettes     %7.2f MB\n", h.silhouettes.bytes / mb);
  std::printf("  strings         %7.3f MB\n", h.strings.bytes / mb);
  // Bytes per silhouette by level, from the offsets.
  std::vector<treefile::NodeRecord> nodes(h.stored_node_count);
  in.seekg(static_cast<std::streamoff>(h.nodes.offset));
  in.read(reinterpret_cast<char*>(nodes.data()), static_cast<std::streamsize>(nodes.size() * sizeof nodes[0]));
  for (int l = 0; l < tree.levelCount(); ++l) {
    const treefile::LevelRecord& r = h.levels[l];
    std::uint64_t bytes = 0, runs = 0, rows = 0;
    for (std::uint32_t i = r.stored_first; i < r.stored_first + r.stored_count; ++i) {
      const std::uint64_t end = i + 1 < h.stored_node_count ? nodes[i + 1].silhouette_offset : h.silhouettes.bytes - spancode::kReadPastEnd;
      bytes += end - nodes[i].silhouette_offset;
      rows += nodes[i].bottom - nodes[i].top;
    }
    for (std::uint32_t n = tree.level(l).first_node; n < tree.level(l).first_node + r.stored_count; ++n)
      tree.forEachSpan(n, [&](int, int, int) { ++runs; });
    std::printf("  level %dx%d: %u stored silhouettes, %.1f bytes each (%.1f rows, %.1f runs; %.2f bits a run end)\n",
                r.width, r.height, r.stored_count, static_cast<double>(bytes) / r.stored_count,
                static_cast<double>(rows) / r.stored_count, static_cast<double>(runs) / r.stored_count,
                8.0 * bytes / (2.0 * runs));
  }
}

// This thread's CPU time: what a node costs, whatever else the machine runs meanwhile.
double threadSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Times fn over all nodes of level l until `seconds` of CPU time pass; returns ns per node.
template <class F>
double timePerNode(const Tree& tree, int l, double seconds, F&& fn) {
  const TreeLevel& lv = tree.level(l);
  std::uint64_t calls = 0;
  const double start = threadSeconds();
  double elapsed = 0.0;
  do {
    for (std::uint32_t n = lv.first_node; n < lv.first_node + lv.node_count; ++n) fn(n);
    calls += lv.node_count;
    elapsed = threadSeconds() - start;
  } while (elapsed < seconds);
  return 1e9 * elapsed / static_cast<double>(calls);
}

void timeSpans(const Tree& tree, double seconds) {
  std::printf("\nper node, one thread's CPU time (%s):\n", machine().c_str());
  std::printf("  level      runs/node  forEachSpan         spanWeightedXor     plain 16-bit spans  dense weighted XOR\n");
  for (int l = 0; l < tree.levelCount(); ++l) {
    const TreeLevel& lv = tree.level(l);
    const PyramidLevel observed = observedLevel(tree, l);
    const RowPrefixSums sums(signedWeightMap(observed.weight, observed.mask));
    std::uint64_t runs = 0;
    for (std::uint32_t n = lv.first_node; n < lv.first_node + lv.node_count; ++n)
      tree.forEachSpan(n, [&](int, int, int) { ++runs; });
    const double per_node_runs = static_cast<double>(runs) / lv.node_count;
    volatile std::uint64_t sink = 0;
    const double decode = timePerNode(tree, l, seconds, [&](std::uint32_t n) {
      std::uint64_t s = 0;
      tree.forEachSpan(n, [&](int y, int x0, int x1) { s += static_cast<std::uint64_t>(y + x1 - x0); });
      sink = sink + s;
    });
    volatile double total = 0.0;
    const double weighted = timePerNode(tree, l, seconds, [&](std::uint32_t n) {
      total = total + spanWeightedXor(tree, n, sums, observed.inside_weight_sum);
    });
    // The same sum over plain 16-bit spans (per node: top, bottom; per row: a run count and
    // the runs' ends), the uncompressed format the code is measured against.
    std::vector<std::uint16_t> plain;
    std::vector<std::size_t> plain_at;
    for (std::uint32_t n = lv.first_node; n < lv.first_node + lv.node_count; ++n) {
      plain_at.push_back(plain.size());
      const int top = tree.silhouetteTop(n), bottom = tree.silhouetteBottom(n);
      plain.push_back(static_cast<std::uint16_t>(top));
      plain.push_back(static_cast<std::uint16_t>(bottom));
      std::vector<std::vector<std::uint16_t>> rows(static_cast<std::size_t>(bottom - top));
      tree.forEachSpan(n, [&](int y, int x0, int x1) {
        rows[static_cast<std::size_t>(y - top)].push_back(static_cast<std::uint16_t>(x0));
        rows[static_cast<std::size_t>(y - top)].push_back(static_cast<std::uint16_t>(x1));
      });
      for (const auto& r : rows) {
        plain.push_back(static_cast<std::uint16_t>(r.size() / 2));
        plain.insert(plain.end(), r.begin(), r.end());
      }
    }
    const double plain_ns = timePerNode(tree, l, seconds, [&](std::uint32_t n) {
      const std::uint16_t* p = plain.data() + plain_at[n - lv.first_node];
      const int top = p[0], bottom = p[1];
      p += 2;
      double inside = 0.0;
      for (int y = top; y < bottom; ++y) {
        const int runs = *p++;
        const float* row = sums.row(y);
        for (int i = 0; i < runs; ++i, p += 2) inside += static_cast<double>(row[p[1]] - row[p[0]]);
      }
      total = total + observed.inside_weight_sum + inside;
    });
    // The dense distance on a sample of nodes (it is ~100 times slower).
    const std::uint32_t sample = std::min<std::uint32_t>(lv.node_count, 400);
    std::vector<cv::Mat> masks;
    for (std::uint32_t k = 0; k < sample; ++k) masks.push_back(tree.silhouetteMask(lv.first_node + k * (lv.node_count / sample)));
    const double start = threadSeconds();
    int reps = 0;
    double elapsed = 0.0;
    do {
      for (const cv::Mat& m : masks) total = total + denseWeightedXor(m, observed.mask, observed.weight);
      ++reps;
      elapsed = threadSeconds() - start;
    } while (elapsed < seconds);
    const double dense = 1e9 * elapsed / (static_cast<double>(reps) * sample);
    char size[24];
    std::snprintf(size, sizeof size, "%dx%d", lv.width, lv.height);
    std::printf("  %-9s  %8.1f  %7.0f ns (%4.1f/run)  %7.0f ns (%4.1f/run)  %7.0f ns (%4.1f/run)  %9.0f ns\n", size,
                per_node_runs, decode, decode / per_node_runs, weighted, weighted / per_node_runs, plain_ns,
                plain_ns / per_node_runs, dense);
  }
}

// Rows of level-0 nodes, each with three children and three grandchildren under the first
// child; each silhouette shown as the middle half of its canonical frame (where the body is),
// at the finest level's scale (nearest-neighbour, so the coarse levels show their pixels).
void writePicture(const Tree& tree, const std::string& path) {
  const int fine_w = tree.level(tree.levelCount() - 1).width, fine_h = tree.level(tree.levelCount() - 1).height;
  const int cell_w = fine_w / 2, cell_h = fine_h, pad = 6, header = 40;
  const int rows = 5, cols = 7;
  cv::Mat canvas(header + rows * (cell_h + pad) + pad, cols * (cell_w + pad) + pad, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar ink(40, 40, 40);
  cv::putText(canvas, "Each row: a level-0 node (80x60, blue), three of its children (level 1, 160x120, green),", {pad, 16},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  cv::putText(canvas, "and three children of the first child (level 2, 320x240, red). r: the node's radius (d_XOR).",
              {pad, 34}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  const cv::Scalar colours[3] = {cv::Scalar(150, 80, 30), cv::Scalar(60, 140, 40), cv::Scalar(40, 60, 190)};
  auto draw = [&](int r, int c, std::uint32_t n) {
    const int l = tree.nodeLevel(n);
    const TreeLevel& lv = tree.level(l);
    const cv::Mat mask = tree.silhouetteMask(n)(cv::Rect(lv.width / 4, 0, lv.width / 2, lv.height));
    cv::Mat big;
    cv::resize(mask, big, {cell_w, cell_h}, 0, 0, cv::INTER_NEAREST);
    cv::Mat cell = canvas(cv::Rect(pad + c * (cell_w + pad), header + pad + r * (cell_h + pad), cell_w, cell_h));
    cell.setTo(cv::Scalar(236, 236, 236));
    cell.setTo(colours[std::min(l, 2)], big);
    char text[48];
    std::snprintf(text, sizeof text, "#%u r=%.4f", n, tree.radius(n));
    cv::putText(cell, text, {4, cell_h - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  };
  // Level-0 nodes with three children of which one has three, spread over the level.
  const TreeLevel& top = tree.level(0);
  std::vector<std::uint32_t> picked;
  if (tree.levelCount() >= 3)
    for (std::uint32_t k = 0; k < top.node_count && static_cast<int>(picked.size()) < rows;
         k += std::max(1u, top.node_count / 23)) {
      const std::uint32_t n = top.first_node + k;
      if (tree.childCount(n) < 3) continue;
      for (std::uint32_t c = 0; c < tree.childCount(n); ++c)
        if (tree.childCount(tree.firstChild(n) + c) >= 3) {
          picked.push_back(n);
          break;
        }
    }
  for (int r = 0; r < static_cast<int>(picked.size()); ++r) {
    const std::uint32_t n = picked[static_cast<std::size_t>(r)];
    draw(r, 0, n);
    std::uint32_t parent = kNoTreeNode;
    for (std::uint32_t c = 0; c < tree.childCount(n) && parent == kNoTreeNode; ++c)
      if (tree.childCount(tree.firstChild(n) + c) >= 3) parent = tree.firstChild(n) + c;
    std::vector<std::uint32_t> children = {parent};
    for (std::uint32_t c = 0; c < tree.childCount(n) && children.size() < 3; ++c)
      if (tree.firstChild(n) + c != parent) children.push_back(tree.firstChild(n) + c);
    for (std::size_t c = 0; c < children.size(); ++c) draw(r, 1 + static_cast<int>(c), children[c]);
    for (std::uint32_t g = 0; g < 3; ++g) draw(r, 4 + static_cast<int>(g), tree.firstChild(parent) + g);
  }
  cv::imwrite(path, canvas);
  std::printf("\nwrote %s\n", path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string tree_path, keep, png;
  int poses = 0;
  double seconds = 0.5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--tree") tree_path = value();
    else if (a == "--keep") keep = value();
    else if (a == "--png") png = value();
    else if (a == "--poses") poses = std::atoi(value().c_str());
    else if (a == "--seconds") seconds = std::atof(value().c_str());
    else {
      std::fprintf(stderr, "usage: tree_bench [--tree FILE | --poses N] [--keep FILE] [--png FILE] [--seconds S]\n");
      return 2;
    }
  }
  std::printf("machine: %s\n", machine().c_str());
  bool remove_after = false;
  if (tree_path.empty()) {
    setenv("LP_NUM_THREADS", "0", 0);
    TreeBuildOptions options;
    if (poses > 0) options.database.poses = poses;
    const auto start = Clock::now();
    BuiltTree built = buildTree(options);
    tree_path = keep.empty() ? (std::filesystem::temp_directory_path() / ("tree_bench." + std::to_string(getpid()) + ".mtree")).string() : keep;
    remove_after = keep.empty();
    const std::size_t bytes = writeTree(built, tree_path);
    const double total = std::chrono::duration<double>(Clock::now() - start).count();
    const BuiltTree::Seconds& s = built.seconds;
    std::printf("build %s, %zu poses (%zu configurations; %zu clip frames -> %zu, %zu sweep poses -> %zu; %s)\n",
                built.body.c_str(), built.database.size(), built.database.configs.size(), built.database.clip_frames,
                built.database.clip_configs, built.database.sweep_candidates, built.database.sweep_configs,
                built.database.mirrored ? "mirrored" : "not mirrored");
    std::printf("  pose database %6.2f s\n  render        %6.2f s\n  cluster       %6.2f s\n  write         %6.2f s\n  total         %6.2f s\n",
                s.poses, s.render, s.cluster, s.write, total);
    for (const BuiltTree::LevelInfo& l : built.levels)
      std::printf("  level %dx%d: %u nodes (cluster distance %.4f = %u px)\n", l.options.width, l.options.height,
                  (built.database.mirrored ? 2 : 1) * l.count, l.options.cluster_distance, l.threshold_pixels);
    std::printf("  file %.2f MB; 30 bodies' trees at this size: %.0f MB\n", bytes / 1e6, 30.0 * bytes / 1e6);
    std::printf("  build memory: %.0f MB resident at the end\n", rssMegabytes());
  }

  const double before = rssMegabytes();
  const auto load_start = Clock::now();
  const Tree tree = Tree::load(tree_path);
  const double load_ms = std::chrono::duration<double, std::milli>(Clock::now() - load_start).count();
  const double loaded = rssMegabytes();
  std::uint64_t runs = 0;
  for (std::uint32_t n = 0; n < tree.nodeCount(); ++n) tree.forEachSpan(n, [&](int, int, int) { ++runs; });
  const double touched = rssMegabytes();
  std::printf("\nload: %.1f ms (mmap and check everything); resident %.1f MB before, %.1f MB after (+%.1f MB), "
              "%.1f MB after reading every silhouette (+%.1f MB)\n",
              load_ms, before, loaded, loaded - before, touched, touched - before);
  printSizes(tree_path, tree);
  timeSpans(tree, seconds);
  if (!png.empty()) writePicture(tree, png);
  if (remove_after) std::filesystem::remove(tree_path);
  return 0;
}
