// Bit-packed binary silhouettes for building the tree: 64 pixels a word, row by row, only the
// rows from the first to the last with foreground. Their XOR distance (DESIGN.md eq. 4, as a
// pixel count) is a popcount over the rows either covers, which is what makes the all-pairs
// clustering of tens of thousands of 320×240 silhouettes affordable (DESIGN.md §4).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace mocap {

/// @brief One silhouette in a SilhouetteStore.
struct BitSilhouette {
  const std::uint64_t* rows = nullptr;  ///< (bottom − top) rows of words_per_row words
  int top = 0, bottom = 0;              ///< rows with foreground: [top, bottom)
  int words_per_row = 0;
  std::uint32_t area = 0;               ///< foreground pixels
};

/// @brief Many silhouettes of one size, packed in one allocation.
class SilhouetteStore {
 public:
  SilhouetteStore() = default;
  SilhouetteStore(int width, int height) : width_(width), height_(height), words_per_row_((width + 63) / 64) {}

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t size() const { return top_.size(); }

  /// @brief Appends a CV_8U mask of the store's size (non-zero = foreground); returns its index.
  std::size_t add(const cv::Mat& mask);
  /// @brief Appends every silhouette of `other` (same size), in order.
  void append(const SilhouetteStore& other);

  BitSilhouette get(std::size_t i) const {
    return {words_.data() + offset_[i], top_[i], bottom_[i], words_per_row_, area_[i]};
  }
  /// @brief The runs of each row in [top, bottom): x0, x1, x0, x1, ... (spancode's input).
  std::vector<std::vector<std::uint16_t>> runs(std::size_t i) const;
  /// @brief Silhouette i as a CV_8U mask (255 = foreground); mirrored: flipped left to right.
  cv::Mat mask(std::size_t i, bool mirrored = false) const;
  /// @brief Bytes held.
  std::size_t bytes() const { return words_.size() * sizeof(std::uint64_t) + top_.size() * 16; }

 private:
  int width_ = 0, height_ = 0, words_per_row_ = 0;
  std::vector<std::uint64_t> words_;
  std::vector<std::size_t> offset_;
  std::vector<int> top_, bottom_;
  std::vector<std::uint32_t> area_;
};

/// @brief The number of pixels where two silhouettes of one size differ (the XOR of eq. 4 before
/// the division by |W|). Stops counting once the count exceeds `limit` and then returns some
/// value above it.
std::uint32_t xorDistance(const BitSilhouette& a, const BitSilhouette& b,
                          std::uint32_t limit = 0xffffffffu);

}  // namespace mocap
