// A numbering of bodies in space order, for a host to renumber its bodies by (issue 5).
//
// The collision service reads the bodies' states at their ids: every near pair and every
// contact reads two states, and the ids of two bodies side by side in space are as far apart
// as the host's numbering puts them. In a cloud numbered at random, each such read at 10^6
// bodies is a fetch from memory (bench/: 55 ns a body a step on one thread, against 24 ns at
// 10^3 bodies, whose states are all in cache). Numbered in space order, a pair's second state
// is usually near its first in memory. Molecular-dynamics codes sort their atoms for the same
// reason; a host does it once at set-up and again when the cloud has mixed.
//
// Renumbering changes no model equation, but the service resolves a cluster's contacts in
// (bodyA, bodyB) order of the ids, so a renumbered scene's clustered impulses come in another
// order: the same model, not the same bits.
#pragma once

#include <span>
#include <vector>

#include "geometry/types.h"

namespace scatter {

// order[k] is the id (in the given numbering) of the body to number k. The box of the finite
// positions is cut into cubes of edge `cellSize` (metres; a bounding sphere's diameter is a
// good one); the bodies of a cube come together, in id order, and the cubes in Morton (Z)
// order of their integer coordinates from the box's lowest corner. Bodies with a non-finite
// position come last, in id order. Where the box spans more than 2^21 cubes on an axis, the
// cube grows until it spans 2^21. cellSize must be positive and finite
// (std::invalid_argument otherwise). O(N log N).
std::vector<int> spaceFillingOrder(std::span<const Vec3> positions, double cellSize);

}  // namespace scatter
