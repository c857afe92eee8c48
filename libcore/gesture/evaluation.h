// Scoring recognised moves against what a clip is known to contain: true and false positives,
// misses, precision and recall per move (the table of docs/elements/gesture.md).
#pragma once

#include <array>
#include <vector>

#include "gesture/recogniser.h"

namespace mocap {

/// @brief A move a clip contains, performed within [from, to] (seconds).
struct ExpectedMove {
  Move move = Move::kCrouch;
  double from = 0.0;
  double to = 0.0;
};

/// @brief Counts per move.
struct GestureScore {
  std::array<int, kNumMoves> expected{};        ///< moves the clips contain
  std::array<int, kNumMoves> recognised{};      ///< recognitions
  std::array<int, kNumMoves> true_positives{};  ///< recognitions that match a contained move

  int falsePositives(Move m) const;
  int misses(Move m) const;
  /// @brief True positives over recognitions; 1 when nothing was recognised.
  double precision(Move m) const;
  /// @brief True positives over contained moves; 1 when the clips contain none.
  double recall(Move m) const;
  /// @brief The same over all moves together.
  double precision() const;
  double recall() const;

  GestureScore& operator+=(const GestureScore& other);
};

/// @brief Matches recognitions to contained moves and counts. A recognition matches a contained
/// move of the same kind whose interval overlaps its [start, end]; each contained move is matched
/// at most once, in time order, so a move recognised twice counts one true and one false positive.
GestureScore scoreGestures(const std::vector<ExpectedMove>& expected, const std::vector<Gesture>& recognised);

}  // namespace mocap
