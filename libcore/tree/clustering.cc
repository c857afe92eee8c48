#include "clustering.h"

#include <algorithm>
#include <atomic>
#include <queue>
#include <thread>

namespace mocap {

namespace {

constexpr int kMaxPivots = 16;

}  // namespace

void parallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& fn) {
  const std::size_t chunk = std::max<std::size_t>(1, n / (64 * static_cast<std::size_t>(std::max(1, threads))));
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (;;) {
      const std::size_t begin = next.fetch_add(chunk);
      if (begin >= n) return;
      const std::size_t end = std::min(n, begin + chunk);
      for (std::size_t i = begin; i < end; ++i) fn(i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

std::vector<std::vector<Neighbour>> neighbourGraph(const std::vector<BitSilhouette>& items, std::uint32_t limit,
                                                   int threads, const ProgressFunction& progress) {
  const std::size_t n = items.size();
  std::vector<std::vector<Neighbour>> graph(n);
  if (n < 2) return graph;
  threads = std::max(1, threads);

  // Pivots, farthest first: each the silhouette farthest from those chosen.
  const int pivots = static_cast<int>(std::min<std::size_t>(kMaxPivots, n));
  std::vector<std::uint32_t> to_pivot(n * pivots);  // row-major: item, pivot
  std::vector<std::uint32_t> nearest(n, 0xffffffffu);
  std::size_t pivot = 0;
  for (int k = 0; k < pivots; ++k) {
    parallelFor(n, threads, [&](std::size_t i) {
      const std::uint32_t d = xorDistance(items[i], items[pivot]);
      to_pivot[i * pivots + k] = d;
      nearest[i] = std::min(nearest[i], d);
    });
    pivot = static_cast<std::size_t>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
  }
  // Sort by the distance to the pivot that spreads the silhouettes most, so that the window of
  // candidates is narrowest.
  int sort_pivot = 0;
  double best_spread = -1.0;
  for (int k = 0; k < pivots; ++k) {
    double mean = 0.0, square = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = to_pivot[i * pivots + k];
      mean += d;
      square += d * d;
    }
    mean /= static_cast<double>(n);
    const double spread = square / static_cast<double>(n) - mean * mean;
    if (spread > best_spread) best_spread = spread, sort_pivot = k;
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t da = to_pivot[a * pivots + sort_pivot], db = to_pivot[b * pivots + sort_pivot];
    return da != db ? da < db : a < b;
  });
  // The pivot distances in sorted order, for locality.
  std::vector<std::int32_t> sorted(n * pivots);
  for (std::size_t a = 0; a < n; ++a)
    for (int k = 0; k < pivots; ++k) sorted[a * pivots + k] = static_cast<std::int32_t>(to_pivot[order[a] * pivots + k]);
  const std::int32_t lim = static_cast<std::int32_t>(std::min<std::uint32_t>(limit, 0x7fffffffu));

  struct Pair {
    std::uint32_t a, b, d;
  };
  std::vector<std::vector<Pair>> found(static_cast<std::size_t>(threads));
  std::atomic<std::size_t> next{0}, done{0};
  const std::size_t chunk = 64;
  auto work = [&](int t) {
    std::vector<Pair>& out = found[static_cast<std::size_t>(t)];
    for (;;) {
      const std::size_t begin = next.fetch_add(chunk);
      if (begin >= n) return;
      const std::size_t end = std::min(n, begin + chunk);
      for (std::size_t a = begin; a < end; ++a) {
        const std::int32_t* pa = &sorted[a * pivots];
        const std::int32_t key = pa[sort_pivot];
        for (std::size_t b = a + 1; b < n; ++b) {
          const std::int32_t* pb = &sorted[b * pivots];
          if (pb[sort_pivot] - key > lim) break;
          std::int32_t bound = 0;
          for (int k = 0; k < pivots; ++k) bound = std::max(bound, std::abs(pa[k] - pb[k]));
          if (bound > lim) continue;
          const std::uint32_t d = xorDistance(items[order[a]], items[order[b]], limit);
          if (d <= limit) out.push_back({order[a], order[b], d});
        }
      }
      const std::size_t now = done.fetch_add(end - begin) + (end - begin);
      if (t == 0 && progress) progress(now, n);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  if (progress) progress(n, n);

  for (const std::vector<Pair>& list : found)
    for (const Pair& p : list) {
      graph[p.a].push_back({p.b, p.d});
      graph[p.b].push_back({p.a, p.d});
    }
  parallelFor(n, threads, [&](std::size_t i) {
    std::sort(graph[i].begin(), graph[i].end(), [](const Neighbour& x, const Neighbour& y) { return x.item < y.item; });
  });
  return graph;
}

std::vector<std::uint32_t> coverClusters(const std::vector<std::vector<Neighbour>>& graph,
                                         const std::vector<std::uint32_t>& slack, std::uint32_t limit) {
  const std::size_t n = graph.size();
  auto slackOf = [&](std::size_t j) -> std::uint64_t { return slack.empty() ? 0 : slack[j]; };
  auto covers = [&](const Neighbour& nb) { return std::uint64_t{nb.distance} + slackOf(nb.item) <= limit; };
  std::vector<char> covered(n, 0), is_centre(n, 0);
  std::size_t left = n;
  // An item that no centre can cover is a centre of its own from the start.
  for (std::size_t i = 0; i < n; ++i)
    if (slackOf(i) > limit) is_centre[i] = 1, covered[i] = 1, --left;
  auto gainOf = [&](std::size_t i) {
    std::uint32_t g = covered[i] ? 0 : 1;
    for (const Neighbour& nb : graph[i]) g += (!covered[nb.item] && covers(nb)) ? 1 : 0;
    return g;
  };
  // Lazy greedy: a popped item's gain is recomputed; if it fell, it goes back in the queue.
  // Ties go to the lower index (the queue orders by gain, then by −index).
  std::priority_queue<std::pair<std::uint32_t, std::int64_t>> queue;
  for (std::size_t i = 0; i < n; ++i) queue.push({gainOf(i), -static_cast<std::int64_t>(i)});
  while (left > 0 && !queue.empty()) {
    const auto [gain, negative] = queue.top();
    queue.pop();
    const std::size_t i = static_cast<std::size_t>(-negative);
    const std::uint32_t now = gainOf(i);
    if (now == 0) continue;
    if (now < gain) {
      queue.push({now, negative});
      continue;
    }
    is_centre[i] = 1;
    if (!covered[i]) covered[i] = 1, --left;
    for (const Neighbour& nb : graph[i])
      if (!covered[nb.item] && covers(nb)) covered[nb.item] = 1, --left;
  }
  // Every item to its nearest covering centre (a centre to itself).
  std::vector<std::uint32_t> centre(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    centre[i] = static_cast<std::uint32_t>(i);
    if (is_centre[i]) continue;
    std::uint32_t best = 0xffffffffu;
    for (const Neighbour& nb : graph[i])
      if (is_centre[nb.item] && covers({static_cast<std::uint32_t>(i), nb.distance}) && nb.distance < best)
        best = nb.distance, centre[i] = nb.item;
  }
  return centre;
}

}  // namespace mocap
