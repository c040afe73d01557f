// The islands of a step's clustered contacts (collide(); model.md [36] resolves each island's
// contacts apart from the others'): a union-find over body ids whose every set's root is its
// smallest id, whatever order the links come in. So the links can be made in any order (with
// threads, each chunk's as soon as pass 2 has found them), and the islands, and where they are
// dealt, are a function of the contacts alone.
//
// parent[x] >= 0: a body of x's set nearer the root; < 0: x is a root. -1 is a fresh root;
// dealing (collide()) stores -2 - (its island's last position so far) there instead.
#pragma once

#include <algorithm>

namespace scatter {

// With path halving.
inline int islandRoot(int* parent, int x) {
  for (;;) {
    const int up = parent[x];
    if (up < 0) return x;
    const int upUp = parent[up];
    if (upUp < 0) return up;
    x = parent[x] = upUp;
  }
}

// Joins the sets of a and b: the larger root under the smaller.
inline void linkIslands(int* parent, int a, int b) {
  const int ra = islandRoot(parent, a), rb = islandRoot(parent, b);
  if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
}

}  // namespace scatter
