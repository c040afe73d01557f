// The thin FCL adapter: the element test for meshes and mixed pairs (model.md section 1,
// stage 3), after the two prefilters. The only file of geometry/ that sees FCL's headers is
// fcl_geometry.cpp; everything else works with these project types.
//
// Contract: inertial frame. The normal is B's outward normal, pointing from B towards A
// (model.md [11]); FCL's own normal points from its contact's first object to its second (for
// a sphere against a mesh FCL puts the mesh first), and is turned round here as needed. Depth
// is >= 0. Touching counts as contact. FCL reports up to kMaxFclContacts contacts for a
// pair (one per intersecting triangle pair for meshes); they are reduced to one as the paper
// reduces sphere pairs: the points averaged, the normals averaged and renormalised (the
// deepest contact's normal if they cancel), the depth the largest.
#pragma once

#include <memory>
#include <optional>

#include "geometry/chain_contact.h"
#include "geometry/sphere_chain.h"
#include "geometry/triangle_mesh.h"

namespace scatter {

enum class BvhKind { kObbRss, kRss, kIos };

inline constexpr int kMaxFclContacts = 64;

// An immutable FCL collision geometry in body axes: a BVH of a mesh, or a sphere chain as a
// set of FCL spheres. Shared between identical bodies; copying copies a pointer.
class FclGeometry {
 public:
  static FclGeometry fromMesh(const TriangleMesh& meshBody, BvhKind kind = BvhKind::kObbRss);
  static FclGeometry fromChain(const SphereChain& chain);
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

struct FclPose {
  Vec3 position = Vec3::Zero();          // body origin, inertial
  Mat3 rotation = Mat3::Identity();      // body to inertial (b^T)
};

std::optional<ElementContact> fclContact(const FclGeometry& a, const FclPose& poseA,
                                         const FclGeometry& b, const FclPose& poseB);

// The least distance between a and b, > 0 apart. In contact (as fclContact would find it) the
// distance is 0 and both points are one contact point: FCL's penetration depths are not a
// distance (use fclContact).
struct FclSeparation {
  double distance = 0.0;
  Vec3 nearestOnA = Vec3::Zero();  // inertial, whatever frame FCL used
  Vec3 nearestOnB = Vec3::Zero();
};
FclSeparation fclDistance(const FclGeometry& a, const FclPose& poseA, const FclGeometry& b,
                          const FclPose& poseB);

}  // namespace scatter
