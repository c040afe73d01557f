#include "geometry/fcl_geometry.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace scatter {

// A list of FCL geometries at fixed offsets in body axes (one for a mesh; one per sphere for
// a chain, which FCL has no primitive for).
struct FclGeometry::Impl {
  struct Part {
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    Vec3 offsetBody;
  };
  std::vector<Part> parts;
};

namespace {

template <class BV>
std::shared_ptr<fcl::CollisionGeometryd> buildBvh(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<BV>>();
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles)
    triangles.emplace_back(static_cast<std::size_t>(t(0)), static_cast<std::size_t>(t(1)),
                           static_cast<std::size_t>(t(2)));
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
  model->addSubModel(mesh.vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

fcl::Transform3d transformOf(const FclPose& pose, const Vec3& offsetBody) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = pose.rotation;
  tf.translation() = pose.position + pose.rotation * offsetBody;
  return tf;
}

}  // namespace

FclGeometry FclGeometry::fromMesh(const TriangleMesh& meshBody, BvhKind kind) {
  if (meshBody.triangles.empty()) throw std::invalid_argument("mesh has no triangles");
  auto impl = std::make_shared<Impl>();
  std::shared_ptr<fcl::CollisionGeometryd> bvh;
  switch (kind) {
    case BvhKind::kObbRss: bvh = buildBvh<fcl::OBBRSSd>(meshBody); break;
    case BvhKind::kRss: bvh = buildBvh<fcl::RSSd>(meshBody); break;
    case BvhKind::kIos: bvh = buildBvh<fcl::kIOSd>(meshBody); break;
  }
  impl->parts.push_back({std::move(bvh), Vec3::Zero()});
  FclGeometry g;
  g.impl_ = std::move(impl);
  return g;
}

FclGeometry FclGeometry::fromChain(const SphereChain& chain) {
  auto impl = std::make_shared<Impl>();
  for (int k = 0; k < chain.size(); ++k) {
    auto sphere = std::make_shared<fcl::Sphered>(chain.radius[k]);
    sphere->computeLocalAABB();
    impl->parts.push_back({std::move(sphere), Vec3(chain.x[k], 0.0, 0.0)});
  }
  FclGeometry g;
  g.impl_ = std::move(impl);
  return g;
}

std::optional<ElementContact> fclContact(const FclGeometry& a, const FclPose& poseA,
                                         const FclGeometry& b, const FclPose& poseB) {
  fcl::CollisionRequestd request(kMaxFclContacts, /*enable_contact=*/true);
  Vec3 pointSum = Vec3::Zero(), normalSum = Vec3::Zero(), deepestNormal = Vec3::UnitZ();
  double deepest = -std::numeric_limits<double>::infinity();
  int count = 0;
  for (const auto& partA : a.impl().parts) {
    const fcl::Transform3d tfA = transformOf(poseA, partA.offsetBody);
    for (const auto& partB : b.impl().parts) {
      fcl::CollisionResultd result;
      fcl::collide(partA.geometry.get(), tfA, partB.geometry.get(),
                   transformOf(poseB, partB.offsetBody), request, result);
      for (std::size_t i = 0; i < result.numContacts(); ++i) {
        const fcl::Contactd& c = result.getContact(i);
        // FCL's normal points from the contact's o1 to its o2; model.md [11] wants B to A. For
        // a shape against a mesh FCL swaps the pair (its table has mesh-shape entries only)
        // without turning the normal round, so o1 is then B: ask the contact, not the order.
        const bool aFirst = c.o1 == partA.geometry.get();
        const Vec3 normal = aFirst ? Vec3(-c.normal) : Vec3(c.normal);
        // FCL 0.7's sphere-triangle test reports -(radius - distance); the others are >= 0.
        const double depth = std::abs(c.penetration_depth);
        if (!c.pos.allFinite() || !normal.allFinite() || !(normal.squaredNorm() > 0.0)) continue;
        pointSum += c.pos;
        normalSum += normal.normalized();
        if (depth > deepest) {
          deepest = depth;
          deepestNormal = normal.normalized();
        }
        ++count;
      }
    }
  }
  if (count == 0) return std::nullopt;
  ElementContact contact;
  contact.point = pointSum / count;
  const double length = normalSum.norm();
  contact.normal = length > 1e-9 * count ? Vec3(normalSum / length) : deepestNormal;
  contact.depth = deepest;
  contact.touchingPairs = count;
  return contact;
}

FclSeparation fclDistance(const FclGeometry& a, const FclPose& poseA, const FclGeometry& b,
                          const FclPose& poseB) {
  fcl::DistanceRequestd request(/*enable_nearest_points=*/true);
  FclSeparation best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const auto& partA : a.impl().parts) {
    const fcl::Transform3d tfA = transformOf(poseA, partA.offsetBody);
    for (const auto& partB : b.impl().parts) {
      const fcl::Transform3d tfB = transformOf(poseB, partB.offsetBody);
      // In contact, FCL 0.7's sphere-triangle distance leaves the distance and points unset
      // (garbage, often a tiny positive number): ask fcl::collide first and report 0 there.
      fcl::CollisionRequestd touchRequest(1, /*enable_contact=*/true);
      fcl::CollisionResultd touch;
      fcl::collide(partA.geometry.get(), tfA, partB.geometry.get(), tfB, touchRequest, touch);
      if (touch.numContacts() > 0) {
        best.distance = 0.0;
        best.nearestOnA = best.nearestOnB = touch.getContact(0).pos;
        return best;
      }
      fcl::DistanceResultd result;
      fcl::distance(partA.geometry.get(), tfA, partB.geometry.get(), tfB, request, result);
      if (result.min_distance < best.distance) {
        best.distance = result.min_distance;
        // As in fclContact, a shape against a mesh comes back in FCL's (mesh, shape) order;
        // and FCL 0.7 gives the nearest points of a mesh-shape pair in each object's own
        // frame (world frame for mesh-mesh and shape-shape).
        const bool aFirst = result.o1 == partA.geometry.get();
        Vec3 onA = result.nearest_points[aFirst ? 0 : 1];
        Vec3 onB = result.nearest_points[aFirst ? 1 : 0];
        if (partA.geometry->getObjectType() != partB.geometry->getObjectType()) {
          onA = tfA * onA;
          onB = tfB * onB;
        }
        best.nearestOnA = onA;
        best.nearestOnB = onB;
      }
    }
  }
  return best;
}

}  // namespace scatter
