// The union-find of collide()'s islands (core/island_links.h): after any links, in any order,
// every body's root is the smallest id of its connected set of the contact graph (a BFS over
// the same edges is the oracle), so where an island is dealt depends on the contacts alone.
#include "core/island_links.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <queue>
#include <random>
#include <utility>
#include <vector>

#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

using Edge = std::pair<int, int>;

// Per body, the smallest id of its connected set (itself if it has no edge).
std::vector<int> smallestOfEachSet(int bodies, const std::vector<Edge>& edges) {
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(bodies));
  for (const auto& [a, b] : edges) {
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  std::vector<int> smallest(static_cast<std::size_t>(bodies), -1);
  for (int start = 0; start < bodies; ++start) {  // increasing: start is its set's smallest
    if (smallest[start] >= 0) continue;
    std::queue<int> open;
    open.push(start);
    smallest[start] = start;
    while (!open.empty()) {
      const int x = open.front();
      open.pop();
      for (int y : neighbours[x])
        if (smallest[y] < 0) {
          smallest[y] = start;
          open.push(y);
        }
    }
  }
  return smallest;
}

TEST(IslandLinks, EveryRootIsItsSetsSmallestIdInAnyLinkOrder) {
  testing::Random rng(0x15a1d);
  for (int trial = 0; trial < 200; ++trial) {
    const int bodies = rng.integer(1, 400);
    // From isolated pairs to one giant set: 0.2 to 3 edges a body, with repeats and loops.
    const int edgeCount = rng.integer(0, 3 * bodies);
    std::vector<Edge> edges;
    for (int e = 0; e < edgeCount; ++e)
      edges.emplace_back(rng.integer(0, bodies - 1), rng.integer(0, bodies - 1));
    const std::vector<int> expected = smallestOfEachSet(bodies, edges);
    std::mt19937 shuffle(static_cast<unsigned>(trial));
    for (int order = 0; order < 3; ++order) {
      std::shuffle(edges.begin(), edges.end(), shuffle);
      std::vector<int> parent(static_cast<std::size_t>(bodies), -1);
      for (const auto& [a, b] : edges) linkIslands(parent.data(), a, b);
      for (int x = 0; x < bodies; ++x)
        ASSERT_EQ(islandRoot(parent.data(), x), expected[x])
            << "trial " << trial << " order " << order << " body " << x;
    }
  }
}

TEST(IslandLinks, AChainLinkedFromItsFarEndFindsItsFirstBody) {
  // The deepest tree links in this order make: each link hangs the last root under a new one.
  const int bodies = 10000;
  std::vector<int> parent(bodies, -1);
  for (int x = bodies - 1; x > 0; --x) linkIslands(parent.data(), x - 1, x);
  for (int x : {bodies - 1, bodies / 2, 1, 0}) EXPECT_EQ(islandRoot(parent.data(), x), 0);
}

TEST(IslandLinks, ARootKeepsAnyNegativeMark) {
  // Dealing stores -2 - position in a root: it stays a root for every later find.
  std::vector<int> parent = {-1, 0, 1, -1};
  parent[0] = -7;
  EXPECT_EQ(islandRoot(parent.data(), 2), 0);
  EXPECT_EQ(islandRoot(parent.data(), 3), 3);
  EXPECT_EQ(parent[0], -7);
}

}  // namespace
}  // namespace scatter
