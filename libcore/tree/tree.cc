#include "tree.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "tree/pose_database.h"
#include "util/data_path.h"

namespace mocap {

namespace treefile {

std::uint64_t checksum(const std::uint8_t* data, std::size_t bytes, std::size_t zero_from, std::size_t zero_bytes) {
  constexpr std::uint64_t kMul = 0x9E3779B97F4A7C15ull;
  std::uint64_t lane[4] = {0x243F6A8885A308D3ull ^ bytes, 0x13198A2E03707344ull, 0xA4093822299F31D0ull,
                           0x082EFA98EC4E6C89ull};
  auto mix = [](std::uint64_t h, std::uint64_t w) {
    h = (h ^ w) * kMul;
    return h ^ (h >> 29);
  };
  const std::size_t words = bytes / 8;
  const std::size_t zero_first = zero_from / 8, zero_end = (zero_from + zero_bytes + 7) / 8;
  std::size_t i = 0;
  for (; i < words; ++i) {
    std::uint64_t w;
    std::memcpy(&w, data + 8 * i, 8);
    if (i >= zero_first && i < zero_end) w = 0;
    lane[i & 3] = mix(lane[i & 3], w);
  }
  std::uint64_t tail = 0;
  for (std::size_t k = 8 * words; k < bytes; ++k) tail |= std::uint64_t{data[k]} << (8 * (k - 8 * words));
  lane[i & 3] = mix(lane[i & 3], tail ^ 0xFF);
  std::uint64_t h = 0;
  for (int k = 0; k < 4; ++k) h = mix(h, mix(lane[k], static_cast<std::uint64_t>(k + 1)));
  return h;
}

}  // namespace treefile

// ---------------------------------------------------------------------------------------------
// Loading

struct Tree::Mapping {
  void* address = nullptr;
  std::size_t bytes = 0;
  ~Mapping() {
    if (address) munmap(address, bytes);
  }
};

namespace {

using treefile::Header;
using treefile::LevelRecord;
using treefile::NodeRecord;

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw TreeError(path + ": " + what); }

std::string str(std::uint64_t v) { return std::to_string(v); }

// A section must lie inside the file, after the header, 8-byte aligned, `bytes` long.
void checkSection(const std::string& path, const char* name, const treefile::Section& s,
                  std::uint64_t file_bytes, std::uint64_t expected_bytes) {
  if (s.offset % 8 != 0 || s.offset < sizeof(Header) || s.offset > file_bytes || s.bytes > file_bytes - s.offset)
    fail(path, std::string("corrupt: the ") + name + " section lies outside the file");
  if (expected_bytes != ~std::uint64_t{0} && s.bytes != expected_bytes)
    fail(path, std::string("corrupt: the ") + name + " section has " + str(s.bytes) + " bytes, its records need " +
                   str(expected_bytes));
}

}  // namespace

Tree Tree::load(const std::string& path, const std::string& expected_body) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, std::string("cannot open the tree file: ") + std::strerror(errno));
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    fail(path, std::string("cannot read the tree file: ") + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    fail(path, "not a regular file");
  }
  const std::uint64_t size = static_cast<std::uint64_t>(st.st_size);
  if (size < sizeof(Header)) {
    ::close(fd);
    fail(path, "truncated: " + str(size) + " bytes, shorter than a tree file's header (" + str(sizeof(Header)) +
                   "); rebuild it with mocap-tree build");
  }
  auto mapping = std::make_shared<Mapping>();
  mapping->address = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  const int map_errno = errno;
  ::close(fd);
  if (mapping->address == MAP_FAILED) {
    mapping->address = nullptr;
    fail(path, std::string("cannot map the tree file: ") + std::strerror(map_errno));
  }
  mapping->bytes = size;
  const auto* base = static_cast<const std::uint8_t*>(mapping->address);
  Header h;
  std::memcpy(&h, base, sizeof h);

  if (std::memcmp(h.magic, treefile::kMagic, sizeof h.magic) != 0) fail(path, "not a tree file (bad magic)");
  if (h.version != treefile::kVersion)
    fail(path, "tree file version " + str(h.version) + ", this build reads version " + str(treefile::kVersion) +
                   "; rebuild it with mocap-tree build");
  if (h.header_bytes != sizeof(Header)) fail(path, "corrupt: header size " + str(h.header_bytes));
  if (h.file_bytes != size)
    fail(path, (size < h.file_bytes ? "truncated: " : "corrupt: ") + str(size) + " bytes, the header says " +
                   str(h.file_bytes));
  const std::uint64_t sum = treefile::checksum(base, size, offsetof(Header, checksum), sizeof h.checksum);
  if (sum != h.checksum) fail(path, "corrupt: checksum mismatch");

  Tree tree;
  tree.path_ = path;
  tree.file_bytes_ = size;
  // Body name: NUL-terminated, printable.
  const void* nul = std::memchr(h.body, 0, sizeof h.body);
  if (!nul || nul == h.body) fail(path, "corrupt: no body name");
  tree.body_.assign(h.body, static_cast<std::size_t>(static_cast<const char*>(nul) - h.body));
  for (const char c : tree.body_)
    if (c < 0x21 || c > 0x7e) fail(path, "corrupt: the body name is not printable");
  if (!expected_body.empty() && expected_body != tree.body_)
    fail(path, "the tree is for body '" + tree.body_ + "', not '" + expected_body + "'");

  Camera& cam = tree.camera_;
  cam.intrinsics.width = h.camera_width;
  cam.intrinsics.height = h.camera_height;
  cam.intrinsics.fx = h.fx;
  cam.intrinsics.fy = h.fy;
  cam.intrinsics.cx = h.cx;
  cam.intrinsics.cy = h.cy;
  cam.placement.height = h.camera_height_mm;
  cam.placement.distance = h.camera_distance_mm;
  cam.placement.tilt = h.camera_tilt_deg;
  cam.placement.lateral = h.camera_lateral_mm;
  if (!cam.Check()) fail(path, "corrupt: invalid camera");

  // Levels.
  if (h.level_count < 1 || h.level_count > static_cast<std::uint32_t>(treefile::kMaxLevels))
    fail(path, "corrupt: " + str(h.level_count) + " levels");
  if (h.flags & ~treefile::kFlagMirrored) fail(path, "corrupt: unknown flags");
  tree.mirrored_ = (h.flags & treefile::kFlagMirrored) != 0;
  if (h.node_count == 0 || h.node_count >= kNoTreeNode) fail(path, "corrupt: node count " + str(h.node_count));
  std::uint64_t first = 0, stored_first = 0;
  for (std::uint32_t l = 0; l < h.level_count; ++l) {
    const LevelRecord& r = h.levels[l];
    const std::string which = "level " + str(l);
    if (r.width < 1 || r.width > static_cast<std::uint32_t>(spancode::kMaxWidth) || r.height < 1 ||
        r.height > 0xffffu)
      fail(path, "corrupt: " + which + " is " + str(r.width) + "x" + str(r.height));
    if (r.first_node != first || r.stored_first != stored_first || r.node_count == 0 ||
        r.node_count != (tree.mirrored_ ? 2ull : 1ull) * r.stored_count)
      fail(path, "corrupt: " + which + "'s node counts");
    if (!(std::isfinite(r.cluster_distance) && r.cluster_distance >= 0.0f && r.cluster_distance <= 1.0f))
      fail(path, "corrupt: " + which + "'s cluster distance");
    first += r.node_count;
    stored_first += r.stored_count;
    tree.records_.push_back(r);
    tree.levels_.push_back({static_cast<int>(r.width), static_cast<int>(r.height), r.first_node, r.node_count,
                            r.cluster_distance});
  }
  if (first != h.node_count || stored_first != h.stored_node_count) fail(path, "corrupt: the levels' node counts do not add up");
  const LevelRecord& finest = h.levels[h.level_count - 1];
  if (finest.width != static_cast<std::uint32_t>(h.camera_width) ||
      finest.height != static_cast<std::uint32_t>(h.camera_height))
    fail(path, "corrupt: the finest level is not the camera's size");
  tree.node_count_ = h.node_count;
  tree.pose_count_ = h.pose_count;

  // Sections.
  const std::uint64_t stored = h.stored_node_count;
  checkSection(path, "node", h.nodes, size, stored * sizeof(NodeRecord));
  checkSection(path, "spread", h.spreads, size, stored * sizeof(treefile::SpreadRecord));
  if (h.config_count == 0) fail(path, "corrupt: no pose configurations");
  checkSection(path, "configuration", h.configs, size, std::uint64_t{h.config_count} * sizeof(treefile::ConfigRecord));
  checkSection(path, "silhouette", h.silhouettes, size, ~std::uint64_t{0});
  checkSection(path, "string", h.strings, size, ~std::uint64_t{0});
  if (h.silhouettes.bytes >= 0xffffffffull || h.silhouettes.bytes < spancode::kReadPastEnd)
    fail(path, "corrupt: silhouette section size");
  // The section ends in padding that the decoder may read past a code (span_code.h).
  const std::uint64_t codes_end = h.silhouettes.bytes - spancode::kReadPastEnd;
  tree.nodes_ = reinterpret_cast<const NodeRecord*>(base + h.nodes.offset);
  tree.spreads_ = reinterpret_cast<const treefile::SpreadRecord*>(base + h.spreads.offset);
  tree.configs_ = reinterpret_cast<const treefile::ConfigRecord*>(base + h.configs.offset);
  tree.silhouettes_ = base + h.silhouettes.offset;

  // Configurations: finite heights, quaternions that unpack.
  for (std::uint32_t c = 0; c < h.config_count; ++c) {
    const treefile::ConfigRecord& r = tree.configs_[c];
    if (!std::isfinite(r.height) || std::fabs(r.height) > 1e5f) fail(path, "corrupt: configuration " + str(c) + "'s height");
    for (const std::uint32_t q : r.rotations)
      if (treefile::packedQuatSmallNorm(q) > 1.01f) fail(path, "corrupt: configuration " + str(c) + "'s rotation");
  }
  // ... unpacked once: the tracker decodes some hundreds of poses a frame.
  tree.rotations_.resize(h.config_count);
  for (std::uint32_t c = 0; c < h.config_count; ++c)
    for (int j = 0; j < kNumJoints; ++j) tree.rotations_[c][j] = treefile::unpackQuat(tree.configs_[c].rotations[j]);

  // Nodes: the hierarchy, the references, the silhouettes.
  std::uint32_t previous_offset = 0;
  for (std::uint32_t l = 0; l < h.level_count; ++l) {
    const LevelRecord& r = h.levels[l];
    const bool leaf_level = l + 1 == h.level_count;
    std::uint64_t next_child = leaf_level ? 0 : h.levels[l + 1].first_node;
    for (std::uint32_t i = 0; i < r.stored_count; ++i) {
      const std::uint32_t s = r.stored_first + i;
      const std::uint32_t global = r.first_node + i;
      const NodeRecord& n = tree.nodes_[s];
      const std::string which = "node " + str(global);
      if (l == 0) {
        if (n.parent != kNoTreeNode) fail(path, "corrupt: " + which + " at level 0 has a parent");
      } else {
        const LevelRecord& up = h.levels[l - 1];
        if (n.parent < up.first_node || n.parent >= up.first_node + up.stored_count)
          fail(path, "corrupt: " + which + "'s parent is out of range");
        const NodeRecord& p = tree.nodes_[up.stored_first + (n.parent - up.first_node)];
        if (global < p.first_child || global >= std::uint64_t{p.first_child} + p.child_count)
          fail(path, "corrupt: " + which + " is not among its parent's children");
      }
      if (leaf_level) {
        if (n.child_count != 0 || n.first_child != kNoTreeNode) fail(path, "corrupt: leaf " + which + " has children");
      } else if (n.child_count == 0 || n.first_child != next_child) {
        fail(path, "corrupt: " + which + "'s children are not where its level's order puts them");
      } else {
        next_child += n.child_count;
      }
      if (n.config >= h.config_count) fail(path, "corrupt: " + which + "'s pose is out of range");
      if (!(std::isfinite(n.radius) && n.radius >= 0.0f && n.radius <= 1.0f)) fail(path, "corrupt: " + which + "'s radius");
      if (n.top > n.bottom || n.bottom > r.height || n.area > std::uint64_t{r.width} * r.height)
        fail(path, "corrupt: " + which + "'s silhouette bounds");
      if (n.silhouette_offset < previous_offset || n.silhouette_offset > codes_end)
        fail(path, "corrupt: " + which + "'s silhouette offset");
      previous_offset = n.silhouette_offset;
      const std::uint64_t end = s + 1 < stored ? tree.nodes_[s + 1].silhouette_offset : codes_end;
      if (end < n.silhouette_offset || end > codes_end) fail(path, "corrupt: " + which + "'s silhouette offset");
      std::uint64_t area = 0;
      const bool ok = spancode::decode<true, false>(tree.silhouettes_ + n.silhouette_offset, end - n.silhouette_offset,
                                                    n.top, n.bottom, static_cast<int>(r.width),
                                                    [&](int, int x0, int x1) { area += static_cast<std::uint64_t>(x1 - x0); });
      if (!ok || area != n.area) fail(path, "corrupt: " + which + "'s silhouette does not decode");
    }
    if (!leaf_level && next_child != std::uint64_t{h.levels[l + 1].first_node} + h.levels[l + 1].stored_count)
      fail(path, "corrupt: level " + str(l + 1) + " has nodes without a parent");
  }

  // Members: every stored pose in exactly one stored leaf, each leaf at least one.
  {
    const LevelRecord& leaves = h.levels[h.level_count - 1];
    const std::uint64_t stored_poses = tree.mirrored_ ? h.pose_count / 2 : h.pose_count;
    if (h.pose_count == 0 || (tree.mirrored_ && h.pose_count % 2)) fail(path, "corrupt: pose count " + str(h.pose_count));
    checkSection(path, "member", h.members, size, stored_poses * sizeof(treefile::MemberRecord));
    checkSection(path, "member index", h.member_index, size, (std::uint64_t{leaves.stored_count} + 1) * 4);
    tree.members_ = reinterpret_cast<const treefile::MemberRecord*>(base + h.members.offset);
    tree.member_index_ = reinterpret_cast<const std::uint32_t*>(base + h.member_index.offset);
    if (tree.member_index_[0] != 0 || tree.member_index_[leaves.stored_count] != stored_poses)
      fail(path, "corrupt: the member index does not cover the poses");
    for (std::uint32_t i = 0; i < leaves.stored_count; ++i)
      if (tree.member_index_[i + 1] <= tree.member_index_[i]) fail(path, "corrupt: leaf " + str(leaves.first_node + i) + "'s members");
    for (std::uint64_t m = 0; m < stored_poses; ++m)
      if (tree.members_[m].config >= h.config_count || tree.members_[m].reserved != 0)
        fail(path, "corrupt: member pose " + str(m));
  }

  // Strings: the motions, then "key=value" notes.
  {
    const std::uint8_t* p = base + h.strings.offset;
    std::uint64_t left = h.strings.bytes;
    if (h.motion_count > h.string_count) fail(path, "corrupt: string counts");
    for (std::uint32_t i = 0; i < h.string_count; ++i) {
      std::uint32_t length;
      if (left < 4) fail(path, "corrupt: the string section ends early");
      std::memcpy(&length, p, 4);
      const std::uint64_t padded = (std::uint64_t{length} + 3) / 4 * 4;
      if (padded > left - 4) fail(path, "corrupt: the string section ends early");
      std::string s(reinterpret_cast<const char*>(p + 4), length);
      if (s.find('\0') != std::string::npos) fail(path, "corrupt: a string holds a NUL");
      p += 4 + padded;
      left -= 4 + padded;
      if (i < h.motion_count) {
        tree.motions_.push_back(std::move(s));
      } else {
        const std::size_t eq = s.find('=');
        if (eq == std::string::npos) fail(path, "corrupt: a note without '='");
        tree.notes_.emplace_back(s.substr(0, eq), s.substr(eq + 1));
      }
    }
  }
  tree.mapping_ = std::move(mapping);
  return tree;
}

// ---------------------------------------------------------------------------------------------
// Accessors

namespace {

float headingRadians(std::uint16_t h, bool mirrored) {
  // a mirror image turns the other way: its heading is negated
  const std::uint16_t k = mirrored ? static_cast<std::uint16_t>(65536u - h) : h;
  return static_cast<float>(k) * (6.28318530718f / 65536.0f);
}

}  // namespace

Pose Tree::decode(std::uint32_t config_index, std::uint16_t heading, bool mirrored) const {
  PoseConfig config;
  config.height = configs_[config_index].height;
  config.rotations = rotations_[config_index];
  const Pose pose = toPose(config, static_cast<float>(heading) * (6.28318530718f / 65536.0f));
  return mirrored ? mirrorPose(pose) : pose;
}

Pose Tree::pose(std::uint32_t n) const {
  const Ref r = ref(n);
  return decode(r.rec->config, r.rec->heading, r.mirrored);
}

float Tree::heading(std::uint32_t n) const {
  const Ref r = ref(n);
  return headingRadians(r.rec->heading, r.mirrored);
}

const treefile::MemberRecord& Tree::member(std::uint32_t n, std::uint32_t i, bool* mirrored) const {
  const Ref r = ref(n);
  if (r.level + 1 != levelCount()) throw std::out_of_range("node " + std::to_string(n) + " is not a leaf");
  const std::uint32_t leaf = r.stored - records_.back().stored_first;
  if (i >= member_index_[leaf + 1] - member_index_[leaf])
    throw std::out_of_range("leaf " + std::to_string(n) + " has no member " + std::to_string(i));
  *mirrored = r.mirrored;
  return members_[member_index_[leaf] + i];
}

Pose Tree::memberPose(std::uint32_t n, std::uint32_t i) const {
  bool mirrored = false;
  const treefile::MemberRecord& m = member(n, i, &mirrored);
  return decode(m.config, m.heading, mirrored);
}

float Tree::memberHeading(std::uint32_t n, std::uint32_t i) const {
  bool mirrored = false;
  const std::uint16_t heading = member(n, i, &mirrored).heading;  // sets `mirrored` first
  return headingRadians(heading, mirrored);
}

float Tree::poseSpread(std::uint32_t n, BodyPart p) const {
  const Ref r = ref(n);
  const BodyPart part = r.mirrored ? mirrorPart(p) : p;
  return static_cast<float>(spreads_[r.stored].parts[index(part)]) * treefile::kSpreadAngleUnit;
}

float Tree::rootRotationSpread(std::uint32_t n) const {
  return static_cast<float>(spreads_[ref(n).stored].root_rotation) * treefile::kSpreadAngleUnit;
}

float Tree::rootHeightSpread(std::uint32_t n) const {
  return static_cast<float>(spreads_[ref(n).stored].root_height) * treefile::kSpreadHeightUnit;
}

cv::Mat Tree::silhouetteMask(std::uint32_t n) const {
  const TreeLevel& l = level(nodeLevel(n));
  cv::Mat mask = cv::Mat::zeros(l.height, l.width, CV_8U);
  forEachSpan(n, [&](int y, int x0, int x1) {
    std::memset(mask.ptr<std::uint8_t>(y) + x0, 255, static_cast<std::size_t>(x1 - x0));
  });
  return mask;
}

std::uint32_t Tree::mirrorOf(std::uint32_t n) const {
  if (!mirrored_) return kNoTreeNode;
  const Ref r = ref(n);
  const std::uint32_t s = records_[static_cast<std::size_t>(r.level)].stored_count;
  return r.mirrored ? n - s : n + s;
}

std::string Tree::note(const std::string& key) const {
  for (const auto& [k, v] : notes_)
    if (k == key) return v;
  return {};
}

// ---------------------------------------------------------------------------------------------

std::string defaultTreePath(const std::string& body) {
  const std::string file = body + ".mtree";
  if (const char* dir = std::getenv("MOCAP_TREE_DIR"); dir && *dir) return (std::filesystem::path(dir) / file).string();
  std::error_code ec;
  const std::string data = dataDirectory();
  if (std::filesystem::equivalent(data, MOCAP_SOURCE_DATA_DIR, ec) && access(data.c_str(), W_OK) == 0)
    return dataPath("trees/" + file);
  std::filesystem::path cache;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    cache = xdg;
  else if (const char* home = std::getenv("HOME"); home && *home)
    cache = std::filesystem::path(home) / ".cache";
  else
    cache = std::filesystem::temp_directory_path(ec);
  const std::filesystem::path user = cache / "gst-mocap" / "trees" / file;
  const std::string installed = dataPath("trees/" + file);
  if (!std::filesystem::exists(user, ec) && std::filesystem::exists(installed, ec)) return installed;
  return user.string();
}

void RowPrefixSums::assign(const cv::Mat& map) {
  CV_Assert(map.type() == CV_32F);
  width_ = map.cols;
  height_ = map.rows;
  sums_.resize(static_cast<std::size_t>(height_) * (width_ + 1));
  for (int y = 0; y < height_; ++y) {
    const float* in = map.ptr<float>(y);
    float* out = sums_.data() + static_cast<std::size_t>(y) * (width_ + 1);
    float s = 0.0f;
    out[0] = 0.0f;
    for (int x = 0; x < width_; ++x) out[x + 1] = (s += in[x]);
  }
}

cv::Mat signedWeightMap(const cv::Mat& weight, const cv::Mat& observed_mask) {
  CV_Assert(weight.type() == CV_32F && observed_mask.type() == CV_8U && weight.size() == observed_mask.size());
  cv::Mat v(weight.size(), CV_32F);
  for (int y = 0; y < weight.rows; ++y) {
    const float* w = weight.ptr<float>(y);
    const std::uint8_t* m = observed_mask.ptr<std::uint8_t>(y);
    float* out = v.ptr<float>(y);
    for (int x = 0; x < weight.cols; ++x) out[x] = m[x] ? -w[x] : w[x];
  }
  return v;
}

double spanWeightedXor(const Tree& tree, std::uint32_t n, const RowPrefixSums& v_sums, double observed_weight_sum) {
  // The sums' base and stride copied into the callback: read through v_sums, they would be
  // reloaded at every run (the decoder's int stores might alias the int width, as far as the
  // compiler knows).
  const float* const base = v_sums.row(0);
  const std::ptrdiff_t stride = v_sums.width() + 1;
  double inside = 0.0;
  tree.forEachSpan(n, [&inside, base, stride](int y, int x0, int x1) {
    const float* row = base + y * stride;
    inside += static_cast<double>(row[x1] - row[x0]);
  });
  return observed_weight_sum + inside;
}

double denseWeightedXor(const cv::Mat& node_mask, const cv::Mat& observed_mask, const cv::Mat& weight) {
  CV_Assert(node_mask.type() == CV_8U && observed_mask.type() == CV_8U && weight.type() == CV_32F &&
            node_mask.size() == observed_mask.size() && node_mask.size() == weight.size());
  double sum = 0.0;
  for (int y = 0; y < weight.rows; ++y) {
    const std::uint8_t* a = node_mask.ptr<std::uint8_t>(y);
    const std::uint8_t* b = observed_mask.ptr<std::uint8_t>(y);
    const float* w = weight.ptr<float>(y);
    for (int x = 0; x < weight.cols; ++x)
      if ((a[x] != 0) != (b[x] != 0)) sum += w[x];
  }
  return sum;
}

}  // namespace mocap
