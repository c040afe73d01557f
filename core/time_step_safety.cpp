#include "core/time_step_safety.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/broadphase.h"
#include "core/element_test.h"
#include "core/host_integrator.h"
#include "core/placement.h"
#include "geometry/chain_contact.h"
#include "geometry/fcl_geometry.h"
#include "geometry/tolerances.h"

namespace scatter {
namespace {

// |w| reach: how fast spin can move a body's farthest point. A centred sphere's spin moves
// none of its surface.
double spinSpeed(const Shape& shape, const BodyState& state) {
  return shape.isCentredSphere ? 0.0 : state.omegaBody.norm() * bodyReach(shape);
}

// Two sphere chains (a canal by its chain): the exact separation over every sphere pair [8]-[9], the nearest pair
// giving the normal [11] and the point [10] (half way across the gap). Centres are formed
// relative to B's c.g., as the element test does, so far from the origin they keep their
// digits.
Separation chainSeparation(const Shape& shapeA, const BodyState& stateA, const Shape& shapeB,
                           const BodyState& stateB) {
  const Mat3 rotationA = rotationBodyToInertial(stateA);
  const Mat3 rotationB = rotationBodyToInertial(stateB);
  const Vec3 bToA = stateA.positionInertial - stateB.positionInertial;
  const Vec3 originA = bToA + rotationA * shapeA.chainOriginBody;  // from B's c.g.
  const Vec3 originB = rotationB * shapeB.chainOriginBody;
  const Vec3 axisA = rotationA * shapeA.chainFrameBody.col(0);
  const Vec3 axisB = rotationB * shapeB.chainFrameBody.col(0);
  const SphereChain& chainA = shapeA.chain;
  const SphereChain& chainB = shapeB.chain;

  double best = std::numeric_limits<double>::infinity();
  Vec3 bestA = Vec3::Zero(), bestB = Vec3::Zero();
  double bestRadiusB = 0.0;
  for (int k = 0; k < chainA.size(); ++k) {
    const Vec3 centerA = originA + chainA.x[k] * axisA;
    for (int l = 0; l < chainB.size(); ++l) {
      const Vec3 centerB = originB + chainB.x[l] * axisB;
      const double gap = (centerA - centerB).norm() - chainA.radius[k] - chainB.radius[l];
      if (gap < best) {
        best = gap;
        bestA = centerA;
        bestB = centerB;
        bestRadiusB = chainB.radius[l];
      }
    }
  }
  const Vec3 line = bestA - bestB;
  const double length = line.norm();
  const double scale = chainA.maxRadius + chainB.maxRadius;
  const Vec3 normal = length > tolerance::kCoincidentCenters * scale
                          ? Vec3(line / length)
                          : chainFallbackNormal(bToA, Vec3::Zero(), scale);
  Separation s;
  s.distance = best;
  const Vec3 pointFromB = bestB + (bestRadiusB + 0.5 * best) * normal;
  s.contact.normalInertial = normal;
  s.contact.armB = pointFromB;
  s.contact.armA = pointFromB - bToA;
  s.contact.pointInertial = stateB.positionInertial + pointFromB;
  s.contact.depth = std::max(0.0, -best);
  return s;
}

// Meshes and mixed pairs: FCL's distance apart, its contact when touching.
Separation fclSeparation(const Shape& shapeA, const BodyState& stateA, const Shape& shapeB,
                         const BodyState& stateB) {
  const FclPose poseA = fclPoseOf(shapeA, placeBody(shapeA, stateA), stateA);
  const FclPose poseB = fclPoseOf(shapeB, placeBody(shapeB, stateB), stateB);
  Separation s;
  const FclSeparation apart = fclDistance(shapeA.fclGeometry(), poseA, shapeB.fclGeometry(), poseB);
  Vec3 point, normal;
  if (apart.distance > 0.0) {
    s.distance = apart.distance;
    point = 0.5 * (apart.nearestOnA + apart.nearestOnB);
    const Vec3 line = apart.nearestOnA - apart.nearestOnB;
    const double scale = bodyReach(shapeA) + bodyReach(shapeB);
    normal = line.norm() > tolerance::kCoincidentCenters * scale
                 ? Vec3(line.normalized())
                 : chainFallbackNormal(stateA.positionInertial, stateB.positionInertial, scale);
  } else if (const auto touching =
                 fclContact(shapeA.fclGeometry(), poseA, shapeB.fclGeometry(), poseB)) {
    s.distance = -touching->depth;
    point = touching->point;
    normal = touching->normal;
  } else {  // FCL's distance and collision disagree at contact: take the distance's points
    point = 0.5 * (apart.nearestOnA + apart.nearestOnB);
    normal = chainFallbackNormal(stateA.positionInertial, stateB.positionInertial,
                                 bodyReach(shapeA) + bodyReach(shapeB));
  }
  s.contact.pointInertial = point;
  s.contact.normalInertial = normal;
  s.contact.armA = point - stateA.positionInertial;
  s.contact.armB = point - stateB.positionInertial;
  s.contact.depth = std::max(0.0, -s.distance);
  return s;
}

}  // namespace

double closestApproach(const Vec3& separation, const Vec3& relativeVelocity, double dt) {
  const double speed2 = relativeVelocity.squaredNorm();
  const double t = speed2 > 0.0 ? std::clamp(-separation.dot(relativeVelocity) / speed2, 0.0, dt) : 0.0;
  return (separation + t * relativeVelocity).norm();
}

double bodyReach(const Shape& shape) {
  return shape.boundingSphere.centerBody.norm() + shape.boundingSphere.radius;
}

double impactDistance(const CollisionService& service, BodyId a, BodyId b) {
  return kImpactDistanceFraction *
         std::min(bodyThickness(service.shape(a)), bodyThickness(service.shape(b)));
}

double bodyThickness(const Shape& shape) {
  return std::min(2.0 * shape.boundingCylinder.radius, shape.boundingCylinder.length);
}

std::vector<TunnellingRisk> tunnellingRisks(const CollisionService& service,
                                            std::span<const BodyState> statesBefore, double dt,
                                            double fraction) {
  const int n = service.bodyCount();
  if (static_cast<int>(statesBefore.size()) != n)
    throw std::invalid_argument("tunnellingRisks: one state per registered body expected");
  if (!(dt > 0.0)) throw std::invalid_argument("tunnellingRisks: dt must be positive");
  std::vector<TunnellingRisk> risks;
  if (n < 2) return risks;

  std::vector<double> spin(n), thickness(n);
  double fastest = 0.0, thinnest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    spin[i] = spinSpeed(service.shape(i), statesBefore[i]);
    thickness[i] = bodyThickness(service.shape(i));
    fastest = std::max(fastest, statesBefore[i].velocityInertial.norm() + spin[i]);
    thinnest = std::min(thinnest, thickness[i]);
  }
  // No pair can travel more than twice the fastest body's motion: nothing to look for.
  if (2.0 * fastest * dt <= fraction * thinnest) return risks;

  std::vector<Vec3> centers(n);
  std::vector<double> radii(n);
  for (int i = 0; i < n; ++i) {
    const Vec3& u = statesBefore[i].velocityInertial;
    centers[i] = statesBefore[i].positionInertial + (0.5 * dt) * u;
    radii[i] = bodyReach(service.shape(i)) + 0.5 * dt * u.norm();
  }
  for (const auto& [a, b] : GridBroadphase().pairs(centers, radii)) {
    const BodyState& sa = statesBefore[a];
    const BodyState& sb = statesBefore[b];
    const double closing = (sa.velocityInertial - sb.velocityInertial).norm();
    const double travel = (closing + spin[a] + spin[b]) * dt;
    const double thin = std::min(thickness[a], thickness[b]);
    if (!(travel > fraction * thin)) continue;
    // The reach spheres stay about the c.g.s whatever the attitudes: only translation can
    // bring them together, and the c.g.s' separation d0 + du t is closest at one time.
    if (closestApproach(sa.positionInertial - sb.positionInertial,
                        sa.velocityInertial - sb.velocityInertial, dt) >
        bodyReach(service.shape(a)) + bodyReach(service.shape(b)))
      continue;
    risks.push_back({a, b, travel, thin});
  }
  return risks;
}

Separation bodySeparation(const CollisionService& service, BodyId a, BodyId b,
                          const BodyState& stateA, const BodyState& stateB) {
  const Shape& shapeA = service.shape(a);
  const Shape& shapeB = service.shape(b);
  // A canal's shape carries its chain (Shape::chain, the spheres FCL would be given), so
  // canals take the exact sphere distances too; only meshes need FCL.
  Separation s = shapeA.model != ElementModel::kMesh && shapeB.model != ElementModel::kMesh
                     ? chainSeparation(shapeA, stateA, shapeB, stateB)
                     : fclSeparation(shapeA, stateA, shapeB, stateB);
  s.contact.bodyA = a;
  s.contact.bodyB = b;
  return s;
}

std::optional<TimeOfImpact> timeOfImpact(const CollisionService& service, BodyId a, BodyId b,
                                         const BodyState& a0, const BodyState& b0, double dt,
                                         const Vec3& gravity) {
  const Shape& shapeA = service.shape(a);
  const Shape& shapeB = service.shape(b);
  const double tolerance = impactDistance(service, a, b);
  const Separation start = bodySeparation(service, a, b, a0, b0);
  if (!(start.distance > tolerance)) return std::nullopt;

  const double closing = (a0.velocityInertial - b0.velocityInertial).norm();
  const double spinA0 = spinSpeed(shapeA, a0), spinB0 = spinSpeed(shapeB, b0);
  double spinA = spinA0, spinB = spinB0;
  double time = 0.0, distance = start.distance;
  for (int round = 1; round <= kMaxAdvancementIterations; ++round) {
    const double rate = closing + std::max(spinA0, spinA) + std::max(spinB0, spinB);
    if (!(rate > 0.0)) return std::nullopt;
    time += distance / rate;  // d can shrink no faster than `rate`: no contact is skipped
    if (!(time <= dt)) return std::nullopt;
    TimeOfImpact impact;
    impact.stateA = a0;
    impact.stateB = b0;
    integrateBody(impact.stateA, service.massProperties(a), gravity, time);
    integrateBody(impact.stateB, service.massProperties(b), gravity, time);
    const Separation now = bodySeparation(service, a, b, impact.stateA, impact.stateB);
    if (now.distance <= tolerance) {
      impact.time = time;
      impact.distance = std::max(0.0, now.distance);
      impact.iterations = round;
      impact.contact = now.contact;
      return impact;
    }
    distance = now.distance;
    spinA = spinSpeed(shapeA, impact.stateA);
    spinB = spinSpeed(shapeB, impact.stateB);
  }
  return std::nullopt;
}

}  // namespace scatter
