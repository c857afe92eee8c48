#include "bit_silhouette.h"

#include <algorithm>
#include <cstring>

#include "util/target_clones.h"

namespace mocap {

namespace {

// Eight mask bytes (each 0 or not) to eight bits, byte k to bit k: fold each byte's bits onto
// its bit 0, then gather the bytes' bit 0 with one multiplication (the products of the
// multiplier's bytes land on distinct bits, so nothing carries).
inline std::uint64_t packEight(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  v |= (v & 0xF0F0F0F0F0F0F0F0ull) >> 4;
  v |= (v & 0x0C0C0C0C0C0C0C0Cull) >> 2;
  v |= (v & 0x0202020202020202ull) >> 1;
  return ((v & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56;
}

inline bool bitAt(const std::uint64_t* row, int x) { return (row[x >> 6] >> (x & 63)) & 1u; }

// The first x ≥ from in [0, width) whose bit is `value`, or width.
int nextWith(const std::uint64_t* row, int from, int width, bool value) {
  const int words = (width + 63) / 64;
  int w = from >> 6;
  if (w >= words) return width;
  std::uint64_t word = value ? row[w] : ~row[w];
  word &= ~std::uint64_t{0} << (from & 63);
  while (word == 0) {
    if (++w >= words) return width;
    word = value ? row[w] : ~row[w];
  }
  return std::min(width, w * 64 + __builtin_ctzll(word));
}

}  // namespace

std::size_t SilhouetteStore::add(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8U && mask.cols == width_ && mask.rows == height_);
  const int wpr = words_per_row_;
  std::vector<std::uint64_t> packed(static_cast<std::size_t>(height_) * wpr, 0);
  int top = height_, bottom = 0;
  std::uint32_t area = 0;
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* p = mask.ptr<std::uint8_t>(y);
    std::uint64_t* row = packed.data() + static_cast<std::size_t>(y) * wpr;
    int x = 0;
    for (; x + 8 <= width_; x += 8) row[x >> 6] |= packEight(p + x) << (x & 63);
    for (; x < width_; ++x)
      if (p[x]) row[x >> 6] |= std::uint64_t{1} << (x & 63);
    std::uint32_t count = 0;
    for (int w = 0; w < wpr; ++w) count += static_cast<std::uint32_t>(__builtin_popcountll(row[w]));
    if (count) {
      top = std::min(top, y);
      bottom = y + 1;
      area += count;
    }
  }
  if (area == 0) top = bottom = 0;
  offset_.push_back(words_.size());
  words_.insert(words_.end(), packed.begin() + static_cast<std::ptrdiff_t>(top) * wpr,
                packed.begin() + static_cast<std::ptrdiff_t>(bottom) * wpr);
  top_.push_back(top);
  bottom_.push_back(bottom);
  area_.push_back(area);
  return top_.size() - 1;
}

void SilhouetteStore::append(const SilhouetteStore& other) {
  CV_Assert(other.width_ == width_ && other.height_ == height_);
  const std::size_t base = words_.size();
  words_.insert(words_.end(), other.words_.begin(), other.words_.end());
  for (const std::size_t o : other.offset_) offset_.push_back(base + o);
  top_.insert(top_.end(), other.top_.begin(), other.top_.end());
  bottom_.insert(bottom_.end(), other.bottom_.begin(), other.bottom_.end());
  area_.insert(area_.end(), other.area_.begin(), other.area_.end());
}

std::vector<std::vector<std::uint16_t>> SilhouetteStore::runs(std::size_t i) const {
  const BitSilhouette s = get(i);
  std::vector<std::vector<std::uint16_t>> out(static_cast<std::size_t>(s.bottom - s.top));
  for (int y = s.top; y < s.bottom; ++y) {
    const std::uint64_t* row = s.rows + static_cast<std::size_t>(y - s.top) * s.words_per_row;
    std::vector<std::uint16_t>& ends = out[static_cast<std::size_t>(y - s.top)];
    for (int x = nextWith(row, 0, width_, true); x < width_;) {
      const int x1 = nextWith(row, x, width_, false);
      ends.push_back(static_cast<std::uint16_t>(x));
      ends.push_back(static_cast<std::uint16_t>(x1));
      x = nextWith(row, x1, width_, true);
    }
  }
  return out;
}

cv::Mat SilhouetteStore::mask(std::size_t i, bool mirrored) const {
  const BitSilhouette s = get(i);
  cv::Mat out = cv::Mat::zeros(height_, width_, CV_8U);
  for (int y = s.top; y < s.bottom; ++y) {
    const std::uint64_t* row = s.rows + static_cast<std::size_t>(y - s.top) * s.words_per_row;
    std::uint8_t* p = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < width_; ++x)
      if (bitAt(row, x)) p[mirrored ? width_ - 1 - x : x] = 255;
  }
  return out;
}

// popcnt is not in the x86-64 baseline; without it __builtin_popcountll is a dozen
// instructions. The clone is chosen once, when the program starts.
MOCAP_TARGET_CLONES("popcnt")
std::uint32_t xorDistance(const BitSilhouette& a, const BitSilhouette& b, std::uint32_t limit) {
  const std::uint32_t area_gap = a.area > b.area ? a.area - b.area : b.area - a.area;
  if (area_gap > limit) return area_gap;
  const int w = a.words_per_row;
  const int lo = std::max(a.top, b.top), hi = std::min(a.bottom, b.bottom);
  std::uint32_t count = 0;
  auto rowsAlone = [&](const BitSilhouette& s, int from, int to) {
    const std::uint64_t* p = s.rows + static_cast<std::size_t>(from - s.top) * w;
    const std::uint64_t* end = s.rows + static_cast<std::size_t>(to - s.top) * w;
    for (; p < end; ++p) count += static_cast<std::uint32_t>(__builtin_popcountll(*p));
  };
  if (lo >= hi) return a.area + b.area;
  rowsAlone(a, a.top, lo);
  rowsAlone(a, hi, a.bottom);
  rowsAlone(b, b.top, lo);
  rowsAlone(b, hi, b.bottom);
  if (count > limit) return count;
  const std::uint64_t* pa = a.rows + static_cast<std::size_t>(lo - a.top) * w;
  const std::uint64_t* pb = b.rows + static_cast<std::size_t>(lo - b.top) * w;
  for (int y = lo; y < hi; ++y) {
    for (int k = 0; k < w; ++k) count += static_cast<std::uint32_t>(__builtin_popcountll(pa[k] ^ pb[k]));
    if (count > limit) return count;
    pa += w;
    pb += w;
  }
  return count;
}

}  // namespace mocap
