#include "bench/scale_scene.h"

#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "bench/poses.h"
#include "geometry/spatial_order.h"

namespace scatter::bench {

const ScaleScene& scaleScene(ScaleBody body, int n, double neighbours) {
  static std::map<std::tuple<int, int, double>, std::unique_ptr<ScaleScene>> cache;
  auto& slot = cache[{static_cast<int>(body), n, neighbours}];
  if (slot) return *slot;
  slot = std::make_unique<ScaleScene>();
  ScaleScene& s = *slot;
  if (body == ScaleBody::kSphere) {
    const double r = kScaleSphereRadius, m = 1.0;
    s.shape = makeChainShape(makeSingleSphere(r));
    s.mass = makeMassProperties(m, Mat3::Identity() * (0.4 * m * r * r));
  } else {
    const double m = 1.7;  // the 0.30 m x 0.03 m cylinder's mass and inertia
    s.shape = cylinderShapePtr();
    s.mass = makeMassProperties(
        m, Vec3(0.5 * m * kRadius * kRadius, m * (3 * kRadius * kRadius + kLength * kLength) / 12,
                m * (3 * kRadius * kRadius + kLength * kLength) / 12)
               .asDiagonal()
               .toDenseMatrix());
  }
  const double r = s.shape->boundingSphere.radius;
  const double side =
      std::cbrt((n - 1) * (4.0 / 3.0) * M_PI * 8.0 * r * r * r / neighbours);
  std::mt19937_64 rng(kSeed + static_cast<unsigned>(body));
  std::uniform_real_distribution<double> pos(0.0, side), u(-1.0, 1.0), jit(-0.005, 0.005);
  for (auto& set : s.states) set.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    BodyState& a = s.states[0][i];
    a.positionInertial = Vec3(pos(rng), pos(rng), pos(rng));
    a.orientation = Quat(randomRotation(rng));
    a.velocityInertial = Vec3(u(rng), u(rng), u(rng));
    a.omegaBody = 10.0 * Vec3(u(rng), u(rng), u(rng));
    BodyState& b = s.states[1][i];
    b = a;
    b.positionInertial += Vec3(jit(rng), jit(rng), jit(rng));
  }
  return s;
}

const ScaleScene& scaleSceneInSpaceOrder(ScaleBody body, int n) {
  static std::map<std::pair<int, int>, std::unique_ptr<ScaleScene>> cache;
  auto& slot = cache[{static_cast<int>(body), n}];
  if (slot) return *slot;
  const ScaleScene& random = scaleScene(body, n);
  std::vector<Vec3> positions(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) positions[i] = random.states[0][i].positionInertial;
  const std::vector<int> order =
      spaceFillingOrder(positions, 2.0 * random.shape->boundingSphere.radius);
  slot = std::make_unique<ScaleScene>();
  ScaleScene& s = *slot;
  s.shape = random.shape;
  s.mass = random.mass;
  for (int set = 0; set < 2; ++set) {
    s.states[set].resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) s.states[set][k] = random.states[set][order[k]];
  }
  return s;
}

}  // namespace scatter::bench
