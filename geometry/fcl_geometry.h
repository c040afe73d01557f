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

#include <limits>
#include <memory>
#include <optional>

#include "geometry/chain_contact.h"
#include "geometry/sphere_chain.h"
#include "geometry/triangle_mesh.h"

namespace scatter {

enum class BvhKind { kObbRss, kRss, kIos };

// How an OBBRSS tree's bounding volumes are fitted. kFused (the default): one pass per node
// that gives FCL's bounding volumes to the bit, so FCL's tree, at a fraction of the build
// time (geometry/fcl_geometry.cpp, docs/performance.md "Mesh bodies", 5). kFcl: FCL's own
// fitter and splitter, the reference the fused one is tested and measured against. The other
// kinds always use FCL's.
enum class BvhFit { kFused, kFcl };

inline constexpr int kMaxFclContacts = 64;

// An immutable FCL collision geometry in body axes: a BVH of a mesh, or a sphere chain as a
// set of FCL spheres. Shared between identical bodies; copying copies a pointer.
class FclGeometry {
 public:
  static FclGeometry fromMesh(const TriangleMesh& meshBody, BvhKind kind = BvhKind::kObbRss,
                              BvhFit fit = BvhFit::kFused);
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

// Checks of a mesh geometry's tree, for tests and benchmarks (O(N log N) in the triangles).
struct BvhAudit {
  int nodes = 0;
  int leaves = 0;
  // Over every node and every vertex of every triangle below it: how far the vertex lies
  // outside the node's OBB (the largest excess over the three half extents) and outside its
  // RSS (distance to the rectangle less the radius); <= 0 means inside. Body axes, metres.
  double worstObbExcess = -std::numeric_limits<double>::infinity();
  double worstRssExcess = -std::numeric_limits<double>::infinity();
};
// Throws std::invalid_argument for a geometry that is not one OBBRSS mesh.
BvhAudit auditBvh(const FclGeometry& mesh);

// Whether two OBBRSS mesh geometries have the same tree: node for node, the same children,
// triangles and bounding volumes to the bit.
bool sameBvh(const FclGeometry& a, const FclGeometry& b);

}  // namespace scatter
