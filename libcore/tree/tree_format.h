// The tree file's on-disk records (docs/tree.md, "File layout"). Little-endian, every section
// 8-byte aligned, read in place from an mmap: the loader checks everything once, after which
// Tree's accessors read these records directly.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>

// The records are read in place: the host must be little-endian, as the file is.
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "tree files are little-endian and read in place; this host is big-endian"
#endif

namespace mocap {
namespace treefile {

inline constexpr char kMagic[8] = {'M', 'O', 'C', 'A', 'P', 'T', 'R', 'E'};
inline constexpr std::uint32_t kVersion = 2;
inline constexpr int kMaxLevels = 4;
inline constexpr std::size_t kBodyNameBytes = 32;
/// The second half of every level is the first half's mirror image (tree.h).
inline constexpr std::uint32_t kFlagMirrored = 1u;

struct Section {
  std::uint64_t offset;
  std::uint64_t bytes;
};

struct LevelRecord {
  std::uint32_t width, height;
  std::uint32_t first_node;    ///< global index of the level's first node
  std::uint32_t node_count;    ///< mirror images included
  std::uint32_t stored_first;  ///< index of its first record in the node section
  std::uint32_t stored_count;  ///< records stored: node_count, or half of it when mirrored
  float cluster_distance;      ///< the clustering's threshold, d_XOR (eq. 4)
  std::uint32_t reserved;
};

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::uint64_t file_bytes;
  std::uint64_t checksum;  ///< treefile::checksum of the file with these 8 bytes zero
  char body[kBodyNameBytes];
  std::int32_t camera_width, camera_height;
  float fx, fy, cx, cy;
  float camera_height_mm, camera_distance_mm, camera_tilt_deg, camera_lateral_mm;
  std::uint32_t level_count;
  std::uint32_t flags;
  std::uint32_t node_count;
  std::uint32_t stored_node_count;
  std::uint32_t config_count;
  std::uint32_t pose_count;    ///< poses of the database the tree was built from
  std::uint32_t motion_count;  ///< the first strings are the motions; the rest "key=value" notes
  std::uint32_t string_count;
  LevelRecord levels[kMaxLevels];
  Section nodes;        ///< NodeRecord per stored node
  Section spreads;      ///< SpreadRecord per stored node
  Section configs;      ///< ConfigRecord per configuration
  Section silhouettes;  ///< the span codes (span_code.h), one after another in node order
  Section strings;      ///< per string: uint32 length, bytes, zero padding to 4
  Section members;      ///< MemberRecord per stored pose, grouped by stored leaf in node order
  Section member_index; ///< per stored leaf its first member, then the member count: uint32s
  std::uint8_t reserved[24];
};
static_assert(sizeof(Header) == 400, "the header's layout is part of the file format");

struct NodeRecord {
  std::uint32_t silhouette_offset;  ///< into the silhouette section, non-decreasing in node order
  std::uint32_t first_child;        ///< global index (a stored node), kNoTreeNode for leaves
  std::uint32_t parent;             ///< global index, kNoTreeNode at level 0
  std::uint32_t config;             ///< index into the configurations
  float radius;                     ///< d_XOR (eq. 4) at the node's level
  std::uint32_t area;               ///< foreground pixels
  std::uint16_t heading;            ///< the pose's heading, 2π/65536 a unit
  std::uint16_t child_count;
  std::uint16_t top, bottom;        ///< silhouette rows [top, bottom)
};
static_assert(sizeof(NodeRecord) == 32, "the node record's layout is part of the file format");

/// A pose of the database: a member of a leaf (its configuration turned to its heading).
struct MemberRecord {
  std::uint32_t config;   ///< index into the configurations
  std::uint16_t heading;  ///< 2π/65536 a unit
  std::uint16_t reserved; ///< zero
};
static_assert(sizeof(MemberRecord) == 8, "the member record's layout is part of the file format");

inline constexpr int kSpreadParts = 14;
/// Spreads quantised upwards, so that they never understate: angles in π/255 rad, height in 4 mm.
struct SpreadRecord {
  std::uint8_t parts[kSpreadParts];
  std::uint8_t root_rotation;
  std::uint8_t root_height;
};
static_assert(sizeof(SpreadRecord) == 16, "the spread record's layout is part of the file format");
inline constexpr float kSpreadAngleUnit = 3.14159265358979f / 255.0f;
inline constexpr float kSpreadHeightUnit = 4.0f;

inline constexpr int kConfigJoints = 27;
struct ConfigRecord {
  float height;                          ///< the root's height, mm
  std::uint32_t rotations[kConfigJoints];  ///< packQuat; the root's without its heading
};
static_assert(sizeof(ConfigRecord) == 112, "the configuration record's layout is part of the file format");

/// @brief A unit quaternion in 32 bits, "smallest three": the index of the largest component
/// (2 bits) and the other three in 10 bits each, scaled from [−1/√2, 1/√2]; the largest is
/// made positive (q and −q are one rotation) and recovered from the unit norm. About 0.1° of
/// error.
inline std::uint32_t packQuat(const glm::quat& q_in) {
  const glm::quat q = glm::normalize(q_in);
  const float c[4] = {q.w, q.x, q.y, q.z};
  int largest = 0;
  for (int i = 1; i < 4; ++i)
    if (std::fabs(c[i]) > std::fabs(c[largest])) largest = i;
  const float sign = c[largest] < 0.0f ? -1.0f : 1.0f;
  std::uint32_t bits = static_cast<std::uint32_t>(largest) << 30;
  int shift = 20;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const float v = sign * c[i] * 0.70710678f;  // to [−½, ½]
    const long k = std::lround((v + 0.5f) * 1023.0f);
    bits |= static_cast<std::uint32_t>(k < 0 ? 0 : (k > 1023 ? 1023 : k)) << shift;
    shift -= 10;
  }
  return bits;
}

namespace detail {
// A stored component's value for each of its 1,024 codes, as unpackQuat computes it.
struct QuatComponents {
  float value[1024];
  constexpr QuatComponents() : value() {
    for (int i = 0; i < 1024; ++i) value[i] = ((static_cast<float>(i) / 1023.0f) - 0.5f) * 1.41421356f;
  }
};
inline constexpr QuatComponents kQuatComponents;
}  // namespace detail

/// @brief The three stored components' squared norm must not exceed 1 by more than rounding.
inline float packedQuatSmallNorm(std::uint32_t bits) {
  float s = 0.0f;
  for (int shift = 20; shift >= 0; shift -= 10) {
    const float v = detail::kQuatComponents.value[(bits >> shift) & 1023u];
    s += v * v;
  }
  return s;
}

inline glm::quat unpackQuat(std::uint32_t bits) {
  // the three stored components, in order, and the largest one's place among the four
  const float a = detail::kQuatComponents.value[(bits >> 20) & 1023u];
  const float b = detail::kQuatComponents.value[(bits >> 10) & 1023u];
  const float c = detail::kQuatComponents.value[bits & 1023u];
  const float s = a * a + b * b + c * c;
  const float l = std::sqrt(s < 1.0f ? 1.0f - s : 0.0f);
  switch (bits >> 30) {
    case 0: return glm::normalize(glm::quat(l, a, b, c));
    case 1: return glm::normalize(glm::quat(a, l, b, c));
    case 2: return glm::normalize(glm::quat(a, b, l, c));
    default: return glm::normalize(glm::quat(a, b, c, l));
  }
}

/// @brief The file's checksum: a 64-bit multiply–xorshift hash over 8-byte words in four
/// lanes (a few GB/s), seeded with the length. It detects corruption; it is not cryptographic.
std::uint64_t checksum(const std::uint8_t* data, std::size_t bytes, std::size_t zero_from, std::size_t zero_bytes);

}  // namespace treefile
}  // namespace mocap
