// The scenes of the scale benchmarks (issue 5): N copies of one body, spheres or the
// 12-sphere benchmark chain (bench/poses.h), uniform in a cube sized so that a body's bounding
// sphere overlaps `neighbours` others on average ((N - 1) (4/3) pi (2 r)^3 / side^3 =
// neighbours, r the bounding radius), random attitudes, velocities and spins from the fixed
// seed. Two pose sets a few mm apart, so that a peer whose manager keeps a tree must refit
// it every step, as it would in a simulation.
#pragma once

#include <memory>
#include <vector>

#include "core/body_state.h"
#include "core/mass_properties.h"
#include "core/shape.h"

namespace scatter::bench {

enum class ScaleBody { kSphere = 0, kChain = 1 };
inline constexpr double kScaleSphereRadius = 0.05;
inline constexpr double kScaleNeighbours = 0.5;

struct ScaleScene {
  std::shared_ptr<const Shape> shape;
  MassProperties mass;
  std::vector<BodyState> states[2];
};

// Built once per (body, n, neighbours) and kept for the process.
const ScaleScene& scaleScene(ScaleBody body, int n, double neighbours = kScaleNeighbours);

// The same bodies numbered in space order (spaceFillingOrder, geometry/spatial_order.h, on pose
// set 0 with cubes of a bounding sphere's diameter), as a host that renumbers its bodies would
// hand them over. scaleScene's own numbering is the generator's, random in space.
const ScaleScene& scaleSceneInSpaceOrder(ScaleBody body, int n);

}  // namespace scatter::bench
