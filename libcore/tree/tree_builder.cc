#include "tree_builder.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <opencv2/core.hpp>

#include "render/renderer.h"
#include "silhouette/pyramid.h"
#include "tree/clustering.h"
#include "tree/span_code.h"
#include "tree/tree_format.h"

namespace mocap {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr int kRenderBatch = 32;
// A medoid is looked for among at most this many members of a cluster (the children's medoids
// and an even sample of the rest): the exact medoid of a cluster of thousands of poses would
// cost millions of distances and move the radius little.
constexpr std::size_t kMedoidCandidates = 256;

std::string formatFloat(double v, int digits = 4) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

// ---------------------------------------------------------------------------------------------
// Rendering

std::vector<SilhouetteStore> renderDatabase(const BodyModel& body, const PoseDatabase& db,
                                            const std::vector<TreeLevelOptions>& levels, const Camera& camera,
                                            int threads, const TreeProgress& progress) {
  const std::size_t n = db.poses.size();
  const std::size_t batches = (n + kRenderBatch - 1) / kRenderBatch;
  std::vector<std::vector<SilhouetteStore>> results(batches);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex error_mutex;
  std::string error;
  auto work = [&](int t) {
    try {
      Renderer renderer;
      PosedBody posed;
      std::vector<RenderMesh> meshes(kRenderBatch);
      for (RenderMesh& m : meshes) {
        m.triangles = body.triangles;
        m.triangle_parts = body.triangle_parts;
      }
      std::vector<cv::Mat> shrunk;
      for (const TreeLevelOptions& l : levels) shrunk.emplace_back(l.height, l.width, CV_8U);
      for (;;) {
        const std::size_t b = next.fetch_add(1);
        if (b >= batches) return;
        const std::size_t begin = b * kRenderBatch, end = std::min(n, begin + kRenderBatch);
        std::vector<const RenderMesh*> group;
        for (std::size_t i = begin; i < end; ++i) {
          poseBody(body, db.pose(i), posed);
          RenderMesh& m = meshes[i - begin];
          m.vertices = posed.vertices;
          group.push_back(&m);
        }
        const std::vector<cv::Mat> masks = renderer.renderSilhouettes(group, camera);
        std::vector<SilhouetteStore> stores;
        for (const TreeLevelOptions& l : levels) stores.emplace_back(l.width, l.height);
        const std::size_t finest = levels.size() - 1;
        for (const cv::Mat& mask : masks) {
          for (std::size_t l = 0; l < finest; ++l) {
            // The observed pyramid's own resampling (silhouette/pyramid.h), so that model and
            // observed silhouettes shrink alike.
            resampleWindow(mask, cv::Rect(0, 0, mask.cols, mask.rows), shrunk[l]);
            stores[l].add(shrunk[l]);
          }
          stores[finest].add(mask);
        }
        results[b] = std::move(stores);
        const std::size_t now = done.fetch_add(end - begin) + (end - begin);
        if (t == 0 && progress) progress("render", now, n);
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (error.empty()) error = e.what();
      next = batches;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error("rendering the tree's silhouettes: " + error);
  if (progress) progress("render", n, n);
  std::vector<SilhouetteStore> out;
  for (const TreeLevelOptions& l : levels) out.emplace_back(l.width, l.height);
  for (const std::vector<SilhouetteStore>& r : results)
    for (std::size_t l = 0; l < levels.size(); ++l) out[l].append(r[l]);
  return out;
}

// How far a flipped silhouette is from its mirror image's render, on a sample.
double mirrorAsymmetry(const BodyModel& body, const PoseDatabase& db, const SilhouetteStore& finest,
                       const Camera& camera) {
  Renderer renderer;
  PosedBody posed;
  RenderMesh mesh{{}, body.triangles, body.triangle_parts, {}};
  const std::size_t samples = std::min<std::size_t>(24, db.poses.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < samples; ++k) {
    const std::size_t i = k * db.poses.size() / samples;
    poseBody(body, mirrorPose(db.pose(i)), posed);
    mesh.vertices = posed.vertices;
    cv::Mat mask = renderer.renderSilhouette(mesh, camera);
    cv::Mat flipped;
    cv::flip(mask, flipped, 1);
    SilhouetteStore one(finest.width(), finest.height());
    one.add(flipped);
    sum += xorDistance(one.get(0), finest.get(i));
  }
  return samples ? sum / static_cast<double>(samples) : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Clustering

struct Cluster {
  std::uint32_t medoid = 0;                 // a pose
  std::uint32_t radius = 0;                 // XOR pixels at the cluster's level
  std::vector<std::uint32_t> members;       // poses
  std::vector<std::uint32_t> children;      // clusters of the next finer level
};

// The member whose largest distance to all members is least, among the candidates.
void chooseMedoid(const SilhouetteStore& store, Cluster& c, const std::vector<std::uint32_t>& preferred) {
  std::vector<std::uint32_t> candidates;
  if (c.members.size() <= kMedoidCandidates) {
    candidates.assign(c.members.begin(), c.members.end());
  } else {
    candidates.assign(preferred.begin(), preferred.end());
    const std::size_t room = kMedoidCandidates > candidates.size() ? kMedoidCandidates - candidates.size() : 0;
    for (std::size_t k = 0; k < room; ++k) candidates.push_back(c.members[k * c.members.size() / room]);
  }
  std::uint32_t best = 0xffffffffu, best_pose = candidates.front();
  for (const std::uint32_t cand : candidates) {
    const BitSilhouette s = store.get(cand);
    std::uint32_t worst = 0;
    for (const std::uint32_t m : c.members) {
      worst = std::max(worst, xorDistance(s, store.get(m), best));
      if (worst > best) break;
    }
    if (worst < best || (worst == best && cand < best_pose)) best = worst, best_pose = cand;
  }
  c.medoid = best_pose;
  c.radius = best;
}

// One level: items (a pose each at the finest level, a finer cluster each above it) into
// clusters.
std::vector<Cluster> clusterLevel(const SilhouetteStore& store, const std::vector<Cluster>& items,
                                  std::uint32_t threshold, int threads, const std::string& phase,
                                  const TreeProgress& progress) {
  std::vector<BitSilhouette> silhouettes;
  silhouettes.reserve(items.size());
  for (const Cluster& item : items) silhouettes.push_back(store.get(item.medoid));
  const auto graph = neighbourGraph(silhouettes, threshold, threads, [&](std::size_t done, std::size_t total) {
    if (progress) progress(phase, done, total);
  });
  // Each item's own spread at this level (its members' silhouettes around its medoid's), so
  // that a cluster's centre is within the threshold of every pose below it, not only of the
  // items' medoids.
  std::vector<std::uint32_t> slack(items.size(), 0);
  parallelFor(items.size(), threads, [&](std::size_t i) {
    const BitSilhouette m = store.get(items[i].medoid);
    for (const std::uint32_t p : items[i].members) slack[i] = std::max(slack[i], xorDistance(m, store.get(p)));
  });
  const std::vector<std::uint32_t> centre = coverClusters(graph, slack, threshold);
  std::map<std::uint32_t, std::uint32_t> index_of_centre;
  std::vector<Cluster> clusters;
  for (std::uint32_t i = 0; i < centre.size(); ++i) {
    auto [it, inserted] = index_of_centre.emplace(centre[i], static_cast<std::uint32_t>(clusters.size()));
    if (inserted) clusters.emplace_back();
    clusters[it->second].children.push_back(i);
  }
  parallelFor(clusters.size(), threads, [&](std::size_t k) {
    Cluster& c = clusters[k];
    std::vector<std::uint32_t> preferred;
    for (const std::uint32_t child : c.children) {
      c.members.insert(c.members.end(), items[child].members.begin(), items[child].members.end());
      preferred.push_back(items[child].medoid);
    }
    std::sort(c.members.begin(), c.members.end());
    chooseMedoid(store, c, preferred);
  });
  return clusters;
}

float angleBetween(const glm::quat& a, const glm::quat& b) {
  return 2.0f * std::acos(std::min(1.0f, std::fabs(glm::dot(a, b))));
}

void computeSpreads(const PoseDatabase& db, BuiltTree::Node& node) {
  const Pose m = db.pose(node.pose);
  node.part_spread.fill(0.0f);
  node.root_spread = node.height_spread = 0.0f;
  for (const std::uint32_t i : node.members) {
    const Pose p = db.pose(i);
    for (int j = 1; j < kNumJoints; ++j) {
      float& s = node.part_spread[static_cast<std::size_t>(index(kJointParts[j]))];
      s = std::max(s, angleBetween(m.rotations[j], p.rotations[j]));
    }
    node.root_spread = std::max(node.root_spread, angleBetween(m.rotations[0], p.rotations[0]));
    node.height_spread = std::max(node.height_spread, std::fabs(m.root.y - p.root.y));
  }
}

}  // namespace

std::vector<TreeLevelOptions> defaultTreeLevels() {
  return {{80, 60, 0.018f}, {160, 120, 0.0092f}, {320, 240, 0.0047f}};
}

bool TreeBuildOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& what) {
    if (why) *why = what;
    return false;
  };
  if (body.empty()) return fail("no body name");
  if (!database.Check(why)) return false;
  if (levels.empty() || levels.size() > static_cast<std::size_t>(treefile::kMaxLevels))
    return fail("a tree has 1 to " + std::to_string(treefile::kMaxLevels) + " levels");
  const TreeLevelOptions& finest = levels.back();
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const TreeLevelOptions& level = levels[l];
    const std::string which = "level " + std::to_string(l);
    if (level.width < 4 || level.height < 4 || level.width > spancode::kMaxWidth || level.height > spancode::kMaxWidth)
      return fail(which + ": sizes must be 4 to " + std::to_string(spancode::kMaxWidth) + " pixels");
    if (!(level.cluster_distance >= 0.0f && level.cluster_distance < 1.0f))
      return fail(which + ": the cluster distance must be in [0, 1)");
    if (l + 1 < levels.size()) {
      if (level.width >= levels[l + 1].width || level.height >= levels[l + 1].height)
        return fail(which + ": levels must grow from coarse to fine");
      if (std::abs(level.width * finest.height - level.height * finest.width) > finest.height)
        return fail(which + ": every level must have the finest level's aspect ratio");
    }
  }
  if (threads < 0) return fail("threads must be 0 (one per processor) or more");
  return true;
}

BuiltTree buildTree(const TreeBuildOptions& options, const TreeProgress& progress) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("tree options: " + why);
  const int threads = options.threads > 0 ? options.threads
                                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  BuiltTree tree;
  tree.body = options.body;
  const TreeLevelOptions& finest = options.levels.back();
  tree.camera = Camera::standard(finest.width, finest.height);

  // 1. Poses.
  auto start = Clock::now();
  if (progress) progress("poses", 0, 0);
  const BodyModel body = loadBodyModel(options.body);
  const double distance_scale =
      options.scale_distances_to_body ? std::pow(body.size.height_cm / kReferenceHeightCm, 2.0) : 1.0;
  tree.database = buildPoseDatabase(body.skeleton, options.database);
  const PoseDatabase& db = tree.database;
  tree.seconds.poses = secondsSince(start);
  if (progress) progress("poses", db.size(), db.size());

  // 2. Silhouettes.
  start = Clock::now();
  tree.silhouettes = renderDatabase(body, db, options.levels, tree.camera, threads, progress);
  if (db.mirrored) tree.mirror_asymmetry_pixels = mirrorAsymmetry(body, db, tree.silhouettes.back(), tree.camera);
  tree.seconds.render = secondsSince(start);

  // 3. Clusters, finest level first.
  start = Clock::now();
  const int levels = static_cast<int>(options.levels.size());
  std::vector<std::vector<Cluster>> clusters(static_cast<std::size_t>(levels));
  std::vector<Cluster> items(db.poses.size());
  for (std::uint32_t i = 0; i < items.size(); ++i) items[i] = {i, 0, {i}, {}};
  tree.levels.resize(static_cast<std::size_t>(levels));
  for (int l = levels - 1; l >= 0; --l) {
    TreeLevelOptions lo = options.levels[static_cast<std::size_t>(l)];
    lo.cluster_distance = static_cast<float>(std::min(0.999, lo.cluster_distance * distance_scale));
    const std::uint32_t threshold =
        static_cast<std::uint32_t>(std::floor(lo.cluster_distance * static_cast<double>(lo.width) * lo.height));
    tree.levels[static_cast<std::size_t>(l)].options = lo;
    tree.levels[static_cast<std::size_t>(l)].threshold_pixels = threshold;
    const std::string phase = "cluster " + std::to_string(lo.width) + "x" + std::to_string(lo.height);
    clusters[static_cast<std::size_t>(l)] =
        clusterLevel(tree.silhouettes[static_cast<std::size_t>(l)], items, threshold, threads, phase, progress);
    items = clusters[static_cast<std::size_t>(l)];
    for (Cluster& c : items) c.children.clear();
  }

  // Nodes in file order: level 0 as clustered, then each level's nodes grouped by parent.
  std::vector<std::uint32_t> order;  // clusters of the current level, in node order
  for (std::uint32_t k = 0; k < clusters[0].size(); ++k) order.push_back(k);
  for (int l = 0; l < levels; ++l) {
    const std::vector<Cluster>& cs = clusters[static_cast<std::size_t>(l)];
    const TreeLevelOptions& lo = tree.levels[static_cast<std::size_t>(l)].options;
    BuiltTree::LevelInfo& info = tree.levels[static_cast<std::size_t>(l)];
    info.first = static_cast<std::uint32_t>(tree.nodes.size());
    info.count = static_cast<std::uint32_t>(order.size());
    for (const std::uint32_t k : order) {
      BuiltTree::Node node;
      node.level = l;
      node.pose = cs[k].medoid;
      node.radius_pixels = cs[k].radius;
      node.radius = static_cast<float>(static_cast<double>(cs[k].radius) / (static_cast<double>(lo.width) * lo.height));
      node.members = cs[k].members;
      tree.nodes.push_back(std::move(node));
    }
    if (l + 1 == levels) break;
    std::vector<std::uint32_t> next;
    const std::uint32_t next_first = info.first + info.count;
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      BuiltTree::Node& parent = tree.nodes[info.first + i];
      std::vector<std::uint32_t> children = cs[order[i]].children;
      std::sort(children.begin(), children.end());
      parent.first_child = next_first + static_cast<std::uint32_t>(next.size());
      parent.child_count = static_cast<std::uint32_t>(children.size());
      next.insert(next.end(), children.begin(), children.end());
    }
    order = std::move(next);
  }
  for (std::uint32_t i = 0; i < tree.nodes.size(); ++i)
    for (std::uint32_t c = 0; c < tree.nodes[i].child_count; ++c) tree.nodes[tree.nodes[i].first_child + c].parent = i;
  parallelFor(tree.nodes.size(), threads, [&](std::size_t i) { computeSpreads(db, tree.nodes[i]); });
  tree.leaf_of_pose.assign(db.poses.size(), kNoTreeNode);
  const BuiltTree::LevelInfo& leaves = tree.levels.back();
  for (std::uint32_t i = leaves.first; i < leaves.first + leaves.count; ++i)
    for (const std::uint32_t p : tree.nodes[i].members) tree.leaf_of_pose[p] = i;
  tree.seconds.cluster = secondsSince(start);

  // Notes for `mocap-tree info`.
  auto note = [&](const std::string& k, const std::string& v) { tree.notes.emplace_back(k, v); };
  const PoseDatabaseOptions& dbo = options.database;
  note("poses", std::to_string(db.size()));
  note("poses-stored", std::to_string(db.poses.size()));
  note("configurations", std::to_string(db.configs.size()));
  note("clip-frames", std::to_string(db.clip_frames));
  note("clip-configurations", std::to_string(db.clip_configs));
  note("sweep-poses", std::to_string(db.sweep_candidates));
  note("sweep-configurations", std::to_string(db.sweep_configs));
  {
    std::size_t lo = 0, hi = 0;
    std::vector<std::size_t> per(db.configs.size(), 0);
    for (const PoseDatabase::Entry& e : db.poses) ++per[e.config];
    if (!per.empty()) lo = *std::min_element(per.begin(), per.end()), hi = *std::max_element(per.begin(), per.end());
    note("headings-per-configuration", lo == hi ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi));
  }
  note("mirrored", db.mirrored ? "yes" : "no");
  note("sweeps", dbo.sweeps ? "yes" : "no");
  note("cluster-distance-scale", formatFloat(distance_scale));
  note("dedup-angle-deg", formatFloat(dbo.dedup_angle_deg));
  note("dedup-height-mm", formatFloat(dbo.dedup_height_mm));
  note("seed", std::to_string(dbo.seed));
  if (dbo.motions.empty()) {
    std::string held;
    for (const std::string& h : heldOutMotionNames()) held += (held.empty() ? "" : ",") + h;
    note("held-out", held);
  } else {
    note("held-out", "none (motions given)");
  }
  if (db.mirrored) note("mirror-asymmetry-px", formatFloat(tree.mirror_asymmetry_pixels, 3));
  note("seconds-poses", formatFloat(tree.seconds.poses, 3));
  note("seconds-render", formatFloat(tree.seconds.render, 3));
  note("seconds-cluster", formatFloat(tree.seconds.cluster, 3));
  note("threads", std::to_string(threads));
  return tree;
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace {

template <class T>
void appendRecord(std::vector<std::uint8_t>& out, const T& record) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&record);
  out.insert(out.end(), p, p + sizeof(T));
}

void align8(std::vector<std::uint8_t>& out) {
  while (out.size() % 8) out.push_back(0);
}

// A heading (radians) in the file's units, 2π/65536.
std::uint16_t headingUnits(float heading) {
  return static_cast<std::uint16_t>(static_cast<std::uint32_t>(std::lround(heading * (65536.0 / 6.283185307179586))) & 0xffffu);
}

std::uint8_t quantiseUp(float value, float unit) {
  const float q = std::ceil(value / unit - 1e-4f);
  return static_cast<std::uint8_t>(std::clamp(q, 0.0f, 255.0f));
}

}  // namespace

std::size_t writeTree(BuiltTree& tree, const std::string& path) {
  const auto start = Clock::now();
  using namespace treefile;
  const bool mirrored = tree.database.mirrored;
  const std::uint32_t factor = mirrored ? 2 : 1;
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof h.magic);
  h.version = kVersion;
  h.header_bytes = sizeof(Header);
  if (tree.body.empty() || tree.body.size() >= kBodyNameBytes)
    throw TreeError(path + ": the body name must have 1 to " + std::to_string(kBodyNameBytes - 1) + " characters");
  std::memcpy(h.body, tree.body.data(), tree.body.size());
  const Camera& cam = tree.camera;
  h.camera_width = cam.intrinsics.width;
  h.camera_height = cam.intrinsics.height;
  h.fx = cam.intrinsics.fx;
  h.fy = cam.intrinsics.fy;
  h.cx = cam.intrinsics.cx;
  h.cy = cam.intrinsics.cy;
  h.camera_height_mm = cam.placement.height;
  h.camera_distance_mm = cam.placement.distance;
  h.camera_tilt_deg = cam.placement.tilt;
  h.camera_lateral_mm = cam.placement.lateral;
  h.level_count = static_cast<std::uint32_t>(tree.levels.size());
  h.flags = mirrored ? kFlagMirrored : 0u;
  h.stored_node_count = static_cast<std::uint32_t>(tree.nodes.size());
  h.node_count = factor * h.stored_node_count;
  h.config_count = static_cast<std::uint32_t>(tree.database.configs.size());
  h.pose_count = static_cast<std::uint32_t>(tree.database.size());
  // Global index of stored node i: its level's first global index plus its place in the level.
  std::vector<std::uint32_t> global_first(tree.levels.size());
  std::uint32_t first = 0;
  for (std::size_t l = 0; l < tree.levels.size(); ++l) {
    const BuiltTree::LevelInfo& li = tree.levels[l];
    LevelRecord& r = h.levels[l];
    r.width = static_cast<std::uint32_t>(li.options.width);
    r.height = static_cast<std::uint32_t>(li.options.height);
    r.first_node = first;
    r.node_count = factor * li.count;
    r.stored_first = li.first;
    r.stored_count = li.count;
    r.cluster_distance = li.options.cluster_distance;
    global_first[l] = first;
    first += r.node_count;
  }
  auto global = [&](std::uint32_t stored) {
    if (stored == kNoTreeNode) return kNoTreeNode;
    const BuiltTree::Node& n = tree.nodes[stored];
    const std::size_t l = static_cast<std::size_t>(n.level);
    return global_first[l] + (stored - tree.levels[l].first);
  };

  // Silhouettes first (the node records point into them).
  std::vector<std::uint8_t> codes;
  std::vector<std::uint32_t> offsets(tree.nodes.size());
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const BuiltTree::Node& n = tree.nodes[i];
    offsets[i] = static_cast<std::uint32_t>(codes.size());
    spancode::encode(tree.silhouettes[static_cast<std::size_t>(n.level)].runs(n.pose), codes);
  }

  std::vector<std::uint8_t> file(sizeof(Header), 0);
  h.nodes.offset = file.size();
  for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
    const BuiltTree::Node& n = tree.nodes[i];
    const BitSilhouette s = tree.silhouettes[static_cast<std::size_t>(n.level)].get(n.pose);
    const PoseDatabase::Entry& e = tree.database.poses[n.pose];
    NodeRecord r{};
    r.silhouette_offset = offsets[i];
    r.first_child = n.child_count ? global(n.first_child) : kNoTreeNode;
    r.parent = global(n.parent);
    r.config = e.config;
    r.radius = n.radius;
    r.area = s.area;
    r.heading = headingUnits(e.heading);
    r.child_count = static_cast<std::uint16_t>(n.child_count);
    if (n.child_count > 0xffffu) throw TreeError(path + ": a node has more than 65535 children; raise the finer level's cluster distance");
    r.top = static_cast<std::uint16_t>(s.top);
    r.bottom = static_cast<std::uint16_t>(s.bottom);
    appendRecord(file, r);
  }
  h.nodes.bytes = file.size() - h.nodes.offset;
  align8(file);
  h.spreads.offset = file.size();
  for (const BuiltTree::Node& n : tree.nodes) {
    SpreadRecord r{};
    for (int p = 0; p < kSpreadParts; ++p) r.parts[p] = quantiseUp(n.part_spread[static_cast<std::size_t>(p)], kSpreadAngleUnit);
    r.root_rotation = quantiseUp(n.root_spread, kSpreadAngleUnit);
    r.root_height = quantiseUp(n.height_spread, kSpreadHeightUnit);
    appendRecord(file, r);
  }
  h.spreads.bytes = file.size() - h.spreads.offset;
  align8(file);
  h.configs.offset = file.size();
  for (const PoseConfig& c : tree.database.configs) {
    ConfigRecord r{};
    r.height = c.height;
    for (int j = 0; j < kConfigJoints; ++j) r.rotations[j] = packQuat(c.rotations[static_cast<std::size_t>(j)]);
    appendRecord(file, r);
  }
  h.configs.bytes = file.size() - h.configs.offset;
  align8(file);
  h.silhouettes.offset = file.size();
  file.insert(file.end(), codes.begin(), codes.end());
  file.insert(file.end(), spancode::kReadPastEnd, 0);  // what the decoder may read past a code
  h.silhouettes.bytes = codes.size() + spancode::kReadPastEnd;
  align8(file);
  h.strings.offset = file.size();
  std::vector<std::string> strings = tree.database.motions;
  for (const auto& [k, v] : tree.notes) strings.push_back(k + "=" + v);
  h.motion_count = static_cast<std::uint32_t>(tree.database.motions.size());
  h.string_count = static_cast<std::uint32_t>(strings.size());
  for (const std::string& s : strings) {
    const std::uint32_t length = static_cast<std::uint32_t>(s.size());
    appendRecord(file, length);
    file.insert(file.end(), s.begin(), s.end());
    while (file.size() % 4) file.push_back(0);
  }
  h.strings.bytes = file.size() - h.strings.offset;
  align8(file);
  // The leaves' members, leaf by leaf, and where each leaf's start.
  const BuiltTree::LevelInfo& leaves = tree.levels.back();
  std::vector<std::uint32_t> member_index;
  member_index.reserve(leaves.count + 1);
  h.members.offset = file.size();
  std::uint32_t member_count = 0;
  for (std::uint32_t i = leaves.first; i < leaves.first + leaves.count; ++i) {
    member_index.push_back(member_count);
    for (const std::uint32_t p : tree.nodes[i].members) {
      const PoseDatabase::Entry& e = tree.database.poses[p];
      MemberRecord m{};
      m.config = e.config;
      m.heading = headingUnits(e.heading);
      appendRecord(file, m);
      ++member_count;
    }
  }
  member_index.push_back(member_count);
  if (member_count != tree.database.poses.size()) throw TreeError(path + ": the leaves do not hold every pose once");
  h.members.bytes = file.size() - h.members.offset;
  align8(file);
  h.member_index.offset = file.size();
  for (const std::uint32_t k : member_index) appendRecord(file, k);
  h.member_index.bytes = file.size() - h.member_index.offset;
  align8(file);
  h.file_bytes = file.size();
  std::memcpy(file.data(), &h, sizeof h);
  h.checksum = checksum(file.data(), file.size(), offsetof(Header, checksum), sizeof h.checksum);
  std::memcpy(file.data(), &h, sizeof h);

  // Atomically: a temporary file beside the target, renamed over it.
  std::error_code ec;
  const std::filesystem::path target(path);
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path(), ec);
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw TreeError(path + ": cannot write the tree file (" + std::strerror(errno) + ")");
    out.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(temporary, ec);
      throw TreeError(path + ": writing the tree file failed");
    }
  }
  std::filesystem::rename(temporary, target, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw TreeError(path + ": cannot write the tree file (" + ec.message() + ")");
  }
  tree.seconds.write = secondsSince(start);
  return file.size();
}

}  // namespace mocap
