// The compact run-length code of the tree's silhouettes (docs/tree.md, "Silhouette code").
//
// A silhouette is stored row by row from its first to its last foreground row as the runs
// [x0, x1) of foreground in each row, each row coded against the row above it. In a rendered
// body's silhouette 93 % of rows have as many runs as the row above, two thirds of the run ends
// do not move from one row to the next and nearly all the rest move by one pixel (measured on
// 1,900 clip poses at 320×240: entropy 1.6 bits a run end).
//
// The code is a stream of 4-bit nibbles (low nibble of a byte first) and a stream of bytes, one
// after the other:
//
//   header    2 bytes: the length of the main stream in nibbles (little-endian)
//   main      one nibble a row, then one a run for the rows' other runs, padded to a byte:
//               0..8       a run of a row with the runs of the row above, its ends moved by
//                          (dx0, dx1) = (c / 3 − 1, c % 3 − 1)
//               kWidePair  the same, its ends moved by the next side byte's two nibbles
//                          minus 8 (−8..7)
//               kNewRow    (first nibble of a row only) a row coded afresh, in the side stream
//   side      bytes: for a wide pair, one; for a new row, the number of runs (a byte; 255 and
//             a 16-bit count beyond 254) and each of its ends as a signed byte, the difference
//             from end i of the row above when there is one, else from end i − 1 of this row
//             (0 for the first) — −128 escaping a 16-bit difference
//
// Why so: the main stream has exactly one nibble per run, so the decoder knows where every
// nibble is before reading it; the rare rest is in bytes, read without shifts or varint loops.
// The loop's only data-dependent branches are per row and per wide pair.
//
// decode() with kChecked validates a stream from an untrusted file (bounds, run order) and is
// what the loader runs on every silhouette, so that the unchecked decode of Tree::forEachSpan
// may trust it. Both may read up to kReadPastEnd bytes beyond a silhouette's code (the main
// stream is read 8 bytes at a time): the tree file pads its silhouette section so that this
// stays inside it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace mocap {
namespace spancode {

/// @brief The widest silhouette the code handles (so that a row's run ends fit a fixed buffer).
inline constexpr int kMaxWidth = 1024;
/// @brief How far beyond a code the decoder may read (bytes).
inline constexpr std::size_t kReadPastEnd = 8;

inline constexpr unsigned kPairCodes = 9;  ///< nibbles 0..8: small pair differences
inline constexpr unsigned kWidePair = 9;
inline constexpr unsigned kNewRow = 10;
inline constexpr int kWideMin = -8, kWideMax = 7;
/// @brief The header: the main stream's length in nibbles.
inline constexpr std::size_t kHeaderBytes = 2;

/// @brief Appends the code of a silhouette to `out`, starting on a byte boundary. `rows` holds,
/// for each row from its first foreground row to its last, the run ends x0, x1, x0, x1, ... in
/// increasing order (empty for a row with no foreground inside the range). Returns the number
/// of bytes appended. Throws std::invalid_argument on malformed rows or a silhouette whose main
/// stream would exceed 65,535 nibbles (far beyond a body's at 1024 pixels).
std::size_t encode(const std::vector<std::vector<std::uint16_t>>& rows, std::vector<std::uint8_t>& out);

namespace detail {

inline constexpr std::int8_t kDx0[16] = {-1, -1, -1, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0};
inline constexpr std::int8_t kDx1[16] = {-1, 0, 1, -1, 0, 1, -1, 0, 1, 0, 0, 0, 0, 0, 0, 0};

inline std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);  // little-endian hosts only (tree_format.h)
  return v;
}

// A nibble stream read through a 64-bit buffer, 16 nibbles a load (so it may read up to 8
// bytes past its last nibble). `pos` counts nibbles from the code's start, for bounds checks.
struct Nibbles {
  std::uint64_t buffer;
  const std::uint8_t* next;
  int left;
  std::size_t pos;

  Nibbles(const std::uint8_t* data, std::size_t start) : next(data + (start >> 1)), pos(start) {
    buffer = load64(next) >> ((start & 1) << 2);
    left = 16 - static_cast<int>(start & 1);
    next += 8;
  }
  unsigned peek() const { return static_cast<unsigned>(buffer & 15u); }
  void pop() {
    ++pos;
    buffer >>= 4;
    if (--left == 0) {
      buffer = load64(next);
      next += 8;
      left = 16;
    }
  }
};

// The side stream's numbers: a byte, escaping to 16 bits (little-endian) beyond its range.
template <bool kChecked>
inline bool count16(const std::uint8_t*& s, const std::uint8_t* end, unsigned& value) {
  if (kChecked && s >= end) return false;
  value = *s++;
  if (value == 255) {
    if (kChecked && end - s < 2) return false;
    value = s[0] | (static_cast<unsigned>(s[1]) << 8);
    s += 2;
  }
  return true;
}
template <bool kChecked>
inline bool delta16(const std::uint8_t*& s, const std::uint8_t* end, int& value) {
  if (kChecked && s >= end) return false;
  value = static_cast<std::int8_t>(*s++);
  if (value == -128) {
    if (kChecked && end - s < 2) return false;
    value = static_cast<std::int16_t>(s[0] | (static_cast<unsigned>(s[1]) << 8));
    s += 2;
  }
  return true;
}

}  // namespace detail

/// @brief Decodes one silhouette of rows [top, bottom) (`width` wide) and calls f(row, x0, x1)
/// for every run, rows in increasing order and runs in increasing x within a row. With
/// kMirrored the image is flipped left to right (x → width − x), as the mirrored half of a
/// tree needs.
///
/// With kChecked every read is bounds-checked against `bytes` and every row's runs must be
/// non-empty, increasing and inside [0, width], the first and last rows non-empty, both streams
/// used up exactly; it returns false on the first violation (f may have been called for the
/// rows before). Without it the code is trusted (it passed a checked decode) and the result is
/// always true.
///
/// The main stream is read through a 64-bit buffer, 16 nibbles a load. Rows of one and of two
/// runs — nearly all of a body's — have loops of their own that keep the run ends in
/// registers: carried through memory, each row's ends would wait on the store of the row
/// above's.
// Always inlined: the caller's f is then part of the loop, and what it accumulates stays in
// registers (called, a sum captured by reference goes through memory at every run).
// MOCAP_SPANCODE_INLINE_LAMBDA does the same for a lambda that calls it, placed after its
// parameter list.
#if defined(__GNUC__)
#define MOCAP_SPANCODE_INLINE inline __attribute__((always_inline))
#define MOCAP_SPANCODE_INLINE_LAMBDA __attribute__((always_inline))
#else
#define MOCAP_SPANCODE_INLINE inline
#define MOCAP_SPANCODE_INLINE_LAMBDA
#endif
template <bool kChecked, bool kMirrored, class F>
MOCAP_SPANCODE_INLINE bool decode(const std::uint8_t* data, std::size_t bytes, int top, int bottom, int width, F&& f) {
  if (kChecked && (width <= 0 || width > kMaxWidth || top < 0 || bottom < top)) return false;
  if (top == bottom) return !kChecked || bytes == 0;
  if (kChecked && bytes < kHeaderBytes) return false;
  const std::size_t main_nibbles = data[0] | (static_cast<std::size_t>(data[1]) << 8);
  const std::size_t main_end = 2 * kHeaderBytes + main_nibbles;  // in nibbles from data
  const std::uint8_t* side = data + kHeaderBytes + (main_nibbles + 1) / 2;
  const std::uint8_t* const side_end = data + bytes;
  if (kChecked && side > side_end) return false;

  detail::Nibbles main(data, 2 * kHeaderBytes);
  auto peek = [&] { return main.peek(); };
  auto pop = [&] { main.pop(); };
  const std::size_t& p = main.pos;

  // Moves a run's ends by pair code c (a wide pair's payload from the side stream).
  bool ok = true;
  auto move = [&](unsigned c, int& x0, int& x1) {
    if (__builtin_expect(c != kWidePair, 1)) {
      x0 += detail::kDx0[c];
      x1 += detail::kDx1[c];
      return;
    }
    if (kChecked && side >= side_end) {
      ok = false;
      return;
    }
    const unsigned w = *side++;
    x0 += static_cast<int>(w & 15u) + kWideMin;
    x1 += static_cast<int>(w >> 4) + kWideMin;
  };
  auto emit = [&](int row, int x0, int x1) {
    if (!kMirrored)
      f(row, x0, x1);
    else
      f(row, width - x1, width - x0);
  };

  int ends[kMaxWidth + 2];
  int count = 0;  // run ends in the current row
  int y = top;
  while (y < bottom) {
    if (kChecked && p >= main_end) return false;
    unsigned c = peek();
    pop();
    if (c == kNewRow) {
      unsigned runs = 0;
      if (!detail::count16<kChecked>(side, side_end, runs)) return false;
      if (kChecked && 2 * runs > static_cast<unsigned>(width) + 1) return false;
      const int new_count = static_cast<int>(2 * runs);
      for (int i = 0; i < new_count; ++i) {
        int d = 0;
        if (!detail::delta16<kChecked>(side, side_end, d)) return false;
        const int base = i < count ? ends[i] : (i > 0 ? ends[i - 1] : 0);
        ends[i] = base + d;
        if (kChecked && (ends[i] < 0 || ends[i] > width || (i > 0 && ends[i] <= ends[i - 1]))) return false;
      }
      count = new_count;
      if (kChecked && count == 0 && (y == top || y == bottom - 1)) return false;
      if (!kMirrored)
        for (int i = 0; i < count; i += 2) f(y, ends[i], ends[i + 1]);
      else
        for (int i = count - 2; i >= 0; i -= 2) f(y, width - ends[i + 1], width - ends[i]);
      ++y;
      continue;
    }
    // A row with the runs of the row above.
    if (kChecked && (c > kWidePair || count == 0)) return false;
    if (count == 2) {
      int a = ends[0], b = ends[1];
      for (;;) {
        move(c, a, b);
        if (kChecked && (!ok || a < 0 || b <= a || b > width)) return false;
        emit(y, a, b);
        if (++y == bottom) break;
        if (kChecked && p >= main_end) return false;
        c = peek();
        if (c > kWidePair) break;
        pop();
      }
      ends[0] = a, ends[1] = b;
    } else if (count == 4) {
      int a = ends[0], b = ends[1], d = ends[2], e = ends[3];
      for (;;) {
        move(c, a, b);
        if (kChecked && p >= main_end) return false;
        const unsigned c2 = peek();
        pop();
        if (kChecked && c2 > kWidePair) return false;
        move(c2, d, e);
        if (kChecked && (!ok || a < 0 || b <= a || d <= b || e <= d || e > width)) return false;
        if (!kMirrored) {
          f(y, a, b);
          f(y, d, e);
        } else {
          f(y, width - e, width - d);
          f(y, width - b, width - a);
        }
        if (++y == bottom) break;
        if (kChecked && p >= main_end) return false;
        c = peek();
        if (c > kWidePair) break;
        pop();
      }
      ends[0] = a, ends[1] = b, ends[2] = d, ends[3] = e;
    } else {
      for (int i = 0;;) {
        move(c, ends[i], ends[i + 1]);
        i += 2;
        if (i >= count) break;
        if (kChecked && p >= main_end) return false;
        c = peek();
        pop();
        if (kChecked && c > kWidePair) return false;
      }
      if (kChecked) {
        if (!ok) return false;
        for (int i = 0; i < count; ++i)
          if (ends[i] < 0 || ends[i] > width || (i > 0 && ends[i] <= ends[i - 1])) return false;
      }
      if (!kMirrored)
        for (int i = 0; i < count; i += 2) f(y, ends[i], ends[i + 1]);
      else
        for (int i = count - 2; i >= 0; i -= 2) f(y, width - ends[i + 1], width - ends[i]);
      ++y;
    }
  }
  // Both streams used up exactly.
  if (kChecked && (p != main_end || side != side_end)) return false;
  return true;
}

}  // namespace spancode
}  // namespace mocap
