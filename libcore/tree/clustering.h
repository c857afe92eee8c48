// Clustering of silhouettes by their XOR distance with a largest within-cluster distance, the
// input the paper gives its clustering at each level (DESIGN.md §1.3).
//
// Two steps. neighbourGraph finds every pair of silhouettes within the threshold — all pairwise
// distances that matter among tens of thousands of silhouettes, without computing the billion
// others: the XOR distance is a metric, so distances to a few pivot silhouettes bound every
// pair's from below (|d(a,p) − d(b,p)| ≤ d(a,b)); sorted by the distance to one pivot, each
// silhouette is compared only with those in a window of that distance, then filtered by the
// other pivots, and only the survivors are XORed, with an early exit. coverClusters then
// chooses cluster centres greedily, each time the silhouette whose neighbourhood holds the most
// silhouettes not yet covered (the greedy set cover, which keeps the number of clusters near
// the least), and gives every silhouette to its nearest centre: every member is then within
// the threshold of its centre — and, at the coarser levels, every pose below it too.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "tree/bit_silhouette.h"

namespace mocap {

struct Neighbour {
  std::uint32_t item;
  std::uint32_t distance;  ///< XOR pixels
};

/// Reports work done out of a total (called from the calling thread only).
using ProgressFunction = std::function<void(std::size_t done, std::size_t total)>;

/// @brief Every pair of `items` at most `limit` pixels apart: per item, its neighbours (itself
/// excluded) in increasing index order. Uses `threads` threads (≥ 1).
std::vector<std::vector<Neighbour>> neighbourGraph(const std::vector<BitSilhouette>& items, std::uint32_t limit,
                                                   int threads, const ProgressFunction& progress = {});

/// @brief The greedy cover of a neighbour graph: for each item, the centre of its cluster.
///
/// An item may stand for a cluster of its own whose members lie up to slack[j] from it (the
/// finer level's clusters, measured at this level): centre i covers item j when
/// d(i, j) + slack[j] ≤ limit, so that by the triangle inequality every member below j is
/// within `limit` of i. Centres are chosen greedily (most uncovered items covered first), then
/// every item goes to the nearest centre that covers it; an item that none covers (slack above
/// the limit) is a centre of its own. Empty `slack`: all zero. Deterministic.
std::vector<std::uint32_t> coverClusters(const std::vector<std::vector<Neighbour>>& graph,
                                         const std::vector<std::uint32_t>& slack = {},
                                         std::uint32_t limit = 0xffffffffu);

/// @brief Runs fn(i) for i in [0, n) on `threads` threads, in chunks taken in turn.
void parallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

}  // namespace mocap
