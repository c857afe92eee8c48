// mocap-tree: builds tree files and tells what is in one (docs/tree.md).
//
//   mocap-tree build [--output FILE] [--body NAME] [--motion BVH]... [--poses N] [options]
//   mocap-tree info FILE [--body NAME]
//
// `mocap-tree --help` documents every option. Errors go to stderr with a non-zero exit status.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <thread>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "tree/pose_database.h"
#include "tree/tree.h"
#include "tree/tree_builder.h"

using namespace mocap;

namespace {

const char kUsage[] =
    "Usage:\n"
    "  mocap-tree build [--output FILE] [--body NAME] [--motion BVH]... [--poses N] [options]\n"
    "  mocap-tree info FILE [--body NAME]\n"
    "  mocap-tree path [--body NAME]\n"
    "  mocap-tree --help\n"
    "\n"
    "build: makes the tree of a body model (DESIGN.md §1.3; docs/tree.md): a pose database from\n"
    "motion capture, rendered as silhouettes at every level, clustered level by level, written as a\n"
    "tree file. Uses every processor; shows a progress bar on a terminal, plain lines otherwise.\n"
    "  --output FILE          where to write (default: the default tree path of the body, where\n"
    "                         treefilter looks: $MOCAP_TREE_DIR/<body>.mtree, else models/trees/ of\n"
    "                         the source tree, else ~/.cache/gst-mocap/trees/ unless only the\n"
    "                         installed data has the tree; `mocap-tree path` prints it)\n"
    "  --body NAME            the body size (default A5; `mocap-tree build --body list` lists them)\n"
    "  --motion BVH           take poses from this BVH file (a path, or a bundled clip's name such\n"
    "                         as 13_29); repeatable. Default: the bundled CMU clips but the held-out\n"
    "                         ones (01_01, cmuGolf, 12_03, 13_42)\n"
    "  --all-clips            with no --motion: use every bundled clip, holding none out\n"
    "  --poses N              the database size (default 57000; rounded up to even when mirrored)\n"
    "  --levels WxH,...       the levels, coarse to fine (default 80x60,160x120,320x240); the last\n"
    "                         is rendered, the others shrunk from it\n"
    "  --cluster-distance D,...  the largest within-cluster distance of each level, coarse to fine,\n"
    "                         as d_XOR (eq. 4: the fraction of the level's pixels that differ;\n"
    "                         default 0.018,0.0092,0.0047), for a 170 cm body: a body of height h\n"
    "                         uses them x (h / 170 cm)^2 (silhouette areas grow so)\n"
    "  --absolute-distances   use the cluster distances as given, whatever the body's height\n"
    "  --dedup-angle DEG      the paper's duplicate rule: a pose is kept only if some joint angle\n"
    "                         differs from every kept pose by more than this (default 10)\n"
    "  --dedup-height MM      ... or the root's height by more than this (default 50)\n"
    "  --no-mirror            no left/right mirror images\n"
    "  --no-sweeps            no systematic sweeps for the game's moves, clips only\n"
    "  --seed N               seed of the headings' phases (default 1; builds are deterministic)\n"
    "  --threads N            threads to use (default: one per processor)\n"
    "  --quiet                no progress, only errors\n"
    "\n"
    "path: prints where build writes a body's tree by default and treefilter looks for it\n"
    "\n"
    "info: prints a tree file's body, camera, levels (node counts, cluster distances, radii), file\n"
    "size, memory once loaded, the motions it was built from and the clips held out.\n"
    "  --body NAME            fail unless the tree is for this body\n"
    "\n"
    "Environment: MOCAP_TREE_DIR (where trees go by default), MOCAP_DATA_DIR (the data directory),\n"
    "LP_NUM_THREADS (Mesa's rasteriser threads; mocap-tree sets 0, the fastest here, unless set).\n";

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "mocap-tree: %s\n", message.c_str());
  std::exit(1);
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

double parseNumber(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) die(option + ": not a number: '" + text + "'");
  return v;
}

long parseInteger(const std::string& option, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || v < lo || v > hi)
    die(option + ": expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" +
        text + "'");
  return v;
}

double rssMegabytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  return 0.0;
}

std::string megabytes(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f MB", bytes / 1e6);
  return b;
}

// Progress: a bar redrawn in place on a terminal; otherwise a line when a phase starts, at
// every quarter, and when it ends.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), terminal_(isatty(STDERR_FILENO) == 1) {}
  ~Progress() { finish(); }

  void operator()(const std::string& phase, std::size_t done, std::size_t total) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (phase != phase_) {
      finish();
      phase_ = phase;
      start_ = now;
      quarter_ = -1;
      last_draw_ = {};
      open_ = true;
    }
    const double fraction = total ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total)) : 0.0;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (terminal_) {
      if (now - last_draw_ < std::chrono::milliseconds(100) && done < total) return;
      last_draw_ = now;
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(fraction * kWidth);
      std::fprintf(stderr, "\r%-18s [%s%s] %3.0f%% %6.1f s", phase.c_str(), std::string(filled, '#').c_str(),
                   std::string(kWidth - filled, '.').c_str(), 100.0 * fraction, elapsed);
      std::fflush(stderr);
    } else {
      const int quarter = total ? static_cast<int>(fraction * 4.0) : 0;
      if (quarter > quarter_) {
        quarter_ = quarter;
        if (total)
          std::fprintf(stderr, "%s: %zu/%zu (%.0f%%) %.1f s\n", phase.c_str(), done, total, 100.0 * fraction, elapsed);
        else
          std::fprintf(stderr, "%s ...\n", phase.c_str());
      }
    }
  }
  void finish() {
    if (!open_) return;
    open_ = false;
    if (terminal_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, terminal_;
  bool open_ = false;
  std::string phase_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int quarter_ = -1;
};

int build(const std::vector<std::string>& args) {
  TreeBuildOptions options;
  std::string output;
  bool quiet = false, all_clips = false;
  std::vector<std::pair<int, int>> sizes;
  std::vector<float> distances;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) die(a + " needs a value (see mocap-tree --help)");
      return args[++i];
    };
    if (a == "--output" || a == "-o") {
      output = value();
    } else if (a == "--body") {
      options.body = value();
    } else if (a == "--motion") {
      std::string m = value();
      if (m.find('/') == std::string::npos && m.find(".bvh") == std::string::npos) {
        const auto names = bundledMotionNames();
        if (std::find(names.begin(), names.end(), m) == names.end())
          die("--motion " + m + ": no such file or bundled clip");
        m = bundledMotionPath(m);
      }
      if (!std::filesystem::is_regular_file(m)) die("--motion " + m + ": no such file");
      options.database.motions.push_back(m);
    } else if (a == "--all-clips") {
      all_clips = true;
    } else if (a == "--poses") {
      options.database.poses = static_cast<int>(parseInteger(a, value(), 1, 2000000));
    } else if (a == "--levels") {
      for (const std::string& s : splitList(value())) {
        int w = 0, h = 0;
        char extra = 0;
        if (std::sscanf(s.c_str(), "%dx%d%c", &w, &h, &extra) != 2) die("--levels: '" + s + "' is not WxH");
        sizes.push_back({w, h});
      }
    } else if (a == "--cluster-distance") {
      for (const std::string& s : splitList(value())) distances.push_back(static_cast<float>(parseNumber(a, s)));
    } else if (a == "--dedup-angle") {
      options.database.dedup_angle_deg = static_cast<float>(parseNumber(a, value()));
    } else if (a == "--dedup-height") {
      options.database.dedup_height_mm = static_cast<float>(parseNumber(a, value()));
    } else if (a == "--absolute-distances") {
      options.scale_distances_to_body = false;
    } else if (a == "--no-mirror") {
      options.database.mirror = false;
    } else if (a == "--no-sweeps") {
      options.database.sweeps = false;
    } else if (a == "--seed") {
      options.database.seed = static_cast<std::uint32_t>(parseInteger(a, value(), 0, 0xffffffffL));
    } else if (a == "--threads") {
      options.threads = static_cast<int>(parseInteger(a, value(), 1, 256));
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else {
      die("build: unknown option '" + a + "' (see mocap-tree --help)");
    }
  }
  if (options.body == "list") {
    for (const std::string& name : bodySizeNames()) std::printf("%s\n", name.c_str());
    return 0;
  }
  {
    const std::vector<std::string> names = bodySizeNames();
    if (std::find(names.begin(), names.end(), options.body) == names.end()) {
      std::string list;
      for (const std::string& n : names) list += " " + n;
      die("--body " + options.body + ": no such body size; the sizes are" + list);
    }
  }
  if (all_clips) {
    if (!options.database.motions.empty()) die("--all-clips and --motion exclude each other");
    for (const std::string& name : bundledMotionNames()) options.database.motions.push_back(bundledMotionPath(name));
  }
  if (!sizes.empty() || !distances.empty()) {
    std::vector<TreeLevelOptions> levels = defaultTreeLevels();
    if (!sizes.empty()) {
      if (distances.empty() && sizes.size() != levels.size())
        die("--levels with other than 3 levels needs --cluster-distance for each");
      levels.resize(sizes.size());
      for (std::size_t l = 0; l < sizes.size(); ++l) levels[l].width = sizes[l].first, levels[l].height = sizes[l].second;
    }
    if (!distances.empty()) {
      if (distances.size() != levels.size())
        die("--cluster-distance needs one value per level (" + std::to_string(levels.size()) + ")");
      for (std::size_t l = 0; l < levels.size(); ++l) levels[l].cluster_distance = distances[l];
    }
    options.levels = levels;
  }
  std::string why;
  if (!options.Check(&why)) die(why);
  if (output.empty()) output = defaultTreePath(options.body);
  {
    // Fail now rather than after the build when the file cannot be written.
    std::error_code ec;
    const std::filesystem::path target(output);
    if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path(), ec);
    const std::string probe = output + ".probe." + std::to_string(getpid());
    std::ofstream test(probe, std::ios::binary);
    if (!test) die(output + ": cannot write there (" + std::strerror(errno) + ")");
    test.close();
    std::filesystem::remove(probe, ec);
  }
  setenv("LP_NUM_THREADS", "0", 0);  // renderer.h: the fastest for many small renders

  Progress progress(quiet);
  BuiltTree tree = buildTree(options, [&](const std::string& phase, std::size_t done, std::size_t total) {
    progress(phase, done, total);
  });
  progress("write", 0, 1);
  const std::size_t bytes = writeTree(tree, output);
  progress("write", 1, 1);
  progress.finish();
  if (quiet) return 0;
  const BuiltTree::Seconds& s = tree.seconds;
  std::printf("wrote %s: %s (%zu bytes)\n", output.c_str(), megabytes(static_cast<double>(bytes)).c_str(), bytes);
  std::printf("body %s, %zu poses (%zu configurations × headings%s), %zu threads\n", tree.body.c_str(),
              tree.database.size(), tree.database.configs.size(), tree.database.mirrored ? ", × 2 mirrored" : "",
              static_cast<std::size_t>(options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency())));
  std::printf("time: poses %.1f s, render %.1f s, cluster %.1f s, write %.2f s, total %.1f s\n", s.poses, s.render,
              s.cluster, s.write, s.poses + s.render + s.cluster + s.write);
  const std::uint32_t factor = tree.database.mirrored ? 2 : 1;
  for (const BuiltTree::LevelInfo& l : tree.levels)
    std::printf("level %dx%d: %u nodes, cluster distance %.5f (%u px)\n", l.options.width, l.options.height,
                factor * l.count, l.options.cluster_distance, l.threshold_pixels);
  return 0;
}

int info(const std::vector<std::string>& args) {
  std::string path, body;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--body") {
      if (i + 1 >= args.size()) die("--body needs a value");
      body = args[++i];
    } else if (!args[i].empty() && args[i][0] == '-') {
      die("info: unknown option '" + args[i] + "' (see mocap-tree --help)");
    } else if (path.empty()) {
      path = args[i];
    } else {
      die("info: one tree file at a time");
    }
  }
  if (path.empty()) die("info: which tree file? (mocap-tree info FILE)");
  const double rss_before = rssMegabytes();
  const Tree tree = Tree::load(path, body);
  const double rss_loaded = rssMegabytes();
  // Touch every silhouette as a frame of detection would, to count what a tracker holds.
  std::uint64_t runs = 0;
  for (std::uint32_t n = 0; n < tree.nodeCount(); ++n) tree.forEachSpan(n, [&](int, int, int) { ++runs; });
  const double rss_used = rssMegabytes();

  std::printf("file        %s\n", path.c_str());
  std::printf("size        %s (%zu bytes), format version %u\n", megabytes(static_cast<double>(tree.fileBytes())).c_str(),
              tree.fileBytes(), treefile::kVersion);
  std::printf("memory      %.1f MB resident after loading (+%.1f MB), %.1f MB after reading every silhouette (+%.1f MB)\n",
              rss_loaded, rss_loaded - rss_before, rss_used, rss_used - rss_before);
  std::printf("body        %s\n", tree.body().c_str());
  const Camera& c = tree.camera();
  std::printf("camera      %dx%d, f %.1f/%.1f px, c (%.2f, %.2f); %.0f mm high, %.0f mm away, tilt %.1f°, lateral %.0f mm\n",
              c.intrinsics.width, c.intrinsics.height, c.intrinsics.fx, c.intrinsics.fy, c.intrinsics.cx, c.intrinsics.cy,
              c.placement.height, c.placement.distance, c.placement.tilt, c.placement.lateral);
  std::printf("poses       %u%s\n", tree.poseCount(), tree.mirrored() ? " (half of them mirror images)" : "");
  std::printf("nodes       %u, %llu runs\n", tree.nodeCount(), static_cast<unsigned long long>(runs));
  std::printf("levels      size      nodes   cluster distance      radius min / mean / max (d_XOR)   children mean\n");
  for (int l = 0; l < tree.levelCount(); ++l) {
    const TreeLevel& lv = tree.level(l);
    double lo = 1e9, hi = 0, sum = 0, children = 0;
    for (std::uint32_t n = lv.first_node; n < lv.first_node + lv.node_count; ++n) {
      const double r = tree.radius(n);
      lo = std::min(lo, r), hi = std::max(hi, r), sum += r;
      children += tree.childCount(n);
    }
    char size[24];
    std::snprintf(size, sizeof size, "%dx%d", lv.width, lv.height);
    // The clustering's pixel threshold: dist ≤ d_XOR·|W| (tree_builder.cc floors it).
    std::printf("  %d         %-9s %6u   %.4f (%5.0f px)      %.4f / %.4f / %.4f        %s\n", l, size, lv.node_count,
                lv.cluster_distance, std::floor(static_cast<double>(lv.cluster_distance) * lv.width * lv.height), lo,
                sum / lv.node_count, hi,
                l + 1 < tree.levelCount() ? std::to_string(children / lv.node_count).substr(0, 4).c_str() : "-");
  }
  std::string motions;
  for (const std::string& m : tree.motions()) motions += (motions.empty() ? "" : " ") + m;
  std::printf("motions     %s\n", motions.c_str());
  std::printf("held out    %s\n", tree.note("held-out").empty() ? "(not recorded)" : tree.note("held-out").c_str());
  std::printf("notes      ");
  int column = 11;
  for (const auto& [k, v] : tree.notes()) {
    if (k == "held-out") continue;
    const std::string item = " " + k + "=" + v;
    if (column + item.size() > 100) std::printf("\n           "), column = 11;
    std::printf("%s", item.c_str());
    column += static_cast<int>(item.size());
  }
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fprintf(stderr, "%s", kUsage);
    return 2;
  }
  for (const std::string& a : args)
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
  const std::string command = args.front();
  args.erase(args.begin());
  try {
    if (command == "build") return build(args);
    if (command == "info") return info(args);
    if (command == "path") {
      std::string body = kDefaultBodyName;
      for (std::size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--body" && i + 1 < args.size())
          body = args[++i];
        else
          die("path: unknown option '" + args[i] + "' (see mocap-tree --help)");
      }
      std::printf("%s\n", defaultTreePath(body).c_str());
      return 0;
    }
    if (command == "help") {
      std::printf("%s", kUsage);
      return 0;
    }
    die("unknown command '" + command + "' (build, info or path; see mocap-tree --help)");
  } catch (const std::exception& e) {
    die(e.what());
  }
}
