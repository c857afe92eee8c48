#include "evaluation.h"

#include <algorithm>
#include <numeric>

namespace mocap {

namespace {

int sum(const std::array<int, kNumMoves>& a) { return std::accumulate(a.begin(), a.end(), 0); }

double ratio(int numerator, int denominator) {
  return denominator > 0 ? static_cast<double>(numerator) / denominator : 1.0;
}

}  // namespace

int GestureScore::falsePositives(Move m) const {
  const int i = static_cast<int>(m);
  return recognised[i] - true_positives[i];
}

int GestureScore::misses(Move m) const {
  const int i = static_cast<int>(m);
  return expected[i] - true_positives[i];
}

double GestureScore::precision(Move m) const {
  const int i = static_cast<int>(m);
  return ratio(true_positives[i], recognised[i]);
}

double GestureScore::recall(Move m) const {
  const int i = static_cast<int>(m);
  return ratio(true_positives[i], expected[i]);
}

double GestureScore::precision() const { return ratio(sum(true_positives), sum(recognised)); }
double GestureScore::recall() const { return ratio(sum(true_positives), sum(expected)); }

GestureScore& GestureScore::operator+=(const GestureScore& other) {
  for (int i = 0; i < kNumMoves; ++i) {
    expected[i] += other.expected[i];
    recognised[i] += other.recognised[i];
    true_positives[i] += other.true_positives[i];
  }
  return *this;
}

GestureScore scoreGestures(const std::vector<ExpectedMove>& expected,
                           const std::vector<Gesture>& recognised) {
  GestureScore score;
  std::vector<ExpectedMove> remaining = expected;
  std::sort(remaining.begin(), remaining.end(),
            [](const ExpectedMove& a, const ExpectedMove& b) { return a.from < b.from; });
  std::vector<bool> matched(remaining.size(), false);
  for (const ExpectedMove& e : remaining) ++score.expected[static_cast<int>(e.move)];
  std::vector<Gesture> found = recognised;
  std::sort(found.begin(), found.end(), [](const Gesture& a, const Gesture& b) { return a.end < b.end; });
  for (const Gesture& g : found) {
    const int i = static_cast<int>(g.move);
    ++score.recognised[i];
    for (size_t k = 0; k < remaining.size(); ++k) {
      const ExpectedMove& e = remaining[k];
      if (matched[k] || e.move != g.move || g.end < e.from || g.start > e.to) continue;
      matched[k] = true;
      ++score.true_positives[i];
      break;
    }
  }
  return score;
}

}  // namespace mocap
