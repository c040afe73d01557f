#include "geometry/fcl_geometry.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/geometry.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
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

// ----------------------------------------------------------------------------------------
// OBBRSS fitting in one pass per node.
//
// FCL 0.7 builds a BVH top down (BVHModel::recursiveBuildTree): for each node it asks the
// fitter for the node's bounding volume and the splitter for a plane through it, over all the
// node's triangles. For OBBRSS its fitter forms the covariance of the node's vertices, takes
// its eigenvectors (Jacobi, fcl::eigen_old) as the axes, then projects every vertex on them
// twice (the OBB's extents, getExtentAndCenter_mesh; the RSS, getRadiusAndOriginAndRectangleSize,
// into a vector allocated per node), and the splitter goes over the vertices a fourth time
// for the mean of the centroids. The work is O(n) per node, so O(N log N) per tree, four
// times over (docs/performance.md, "Mesh bodies", 5).
//
// The fitter below computes the same bounding volumes, to the bit: the same covariance, from
// per-triangle records made once per mesh instead of once per level (FCL adds, for each
// triangle, p1 + p2 + p3 and six sums of products of its three vertices: the same values,
// added in the same order); the same Jacobi (FCL's, inlined) and axes (FCL's axisFromEigen);
// one projection of the vertices, kept in a buffer reused from node to node, for both the OBB
// and the RSS; and the splitting value from the covariance's vertex sum, which is FCL's
// centroid sum. The tree is FCL's, node for node, so collision results are unchanged (tested
// bitwise against FCL's fitter in tests/geometry/fcl_geometry_test.cpp). What it saves, and
// what it cannot (FCL's 256-byte nodes, allocated in endModel): docs/performance.md.

// fcl::eigen_old (fcl/math/geometry-inl.h, Jacobi rotations), its arithmetic unchanged, here
// so that it is inlined and unrolled for the 3 x 3 case; FCL's copy is an out-of-line call.
// The bitwise tests against FCL's fitter hold it to the same results.
void jacobiEigen(const fcl::Matrix3d& m, fcl::Vector3d& dout, fcl::Matrix3d& vout) {
  fcl::Matrix3d R(m);
  constexpr int n = 3;
  double b[3], z[3], d[3];
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int ip = 0; ip < n; ++ip) {
    b[ip] = d[ip] = R(ip, ip);
    z[ip] = 0;
  }
  for (int i = 0; i < 50; ++i) {
    double sm = 0;
    for (int ip = 0; ip < n; ++ip)
      for (int iq = ip + 1; iq < n; ++iq) sm += std::abs(R(ip, iq));
    if (sm == 0.0) {
      vout.col(0) << v[0][0], v[0][1], v[0][2];
      vout.col(1) << v[1][0], v[1][1], v[1][2];
      vout.col(2) << v[2][0], v[2][1], v[2][2];
      dout[0] = d[0];
      dout[1] = d[1];
      dout[2] = d[2];
      return;
    }
    const double tresh = i < 3 ? 0.2 * sm / (n * n) : 0.0;
    for (int ip = 0; ip < n; ++ip) {
      for (int iq = ip + 1; iq < n; ++iq) {
        double g = 100.0 * std::abs(R(ip, iq));
        if (i > 3 && std::abs(d[ip]) + g == std::abs(d[ip]) && std::abs(d[iq]) + g == std::abs(d[iq])) {
          R(ip, iq) = 0.0;
        } else if (std::abs(R(ip, iq)) > tresh) {
          double h = d[iq] - d[ip], t;
          if (std::abs(h) + g == std::abs(h)) {
            t = (R(ip, iq)) / h;
          } else {
            const double theta = 0.5 * h / (R(ip, iq));
            t = 1.0 / (std::abs(theta) + std::sqrt(1.0 + theta * theta));
            if (theta < 0.0) t = -t;
          }
          const double c = 1.0 / std::sqrt(1 + t * t);
          const double s = t * c;
          const double tau = s / (1.0 + c);
          h = t * R(ip, iq);
          z[ip] -= h;
          z[iq] += h;
          d[ip] -= h;
          d[iq] += h;
          R(ip, iq) = 0.0;
          for (int j = 0; j < ip; ++j) {
            g = R(j, ip);
            h = R(j, iq);
            R(j, ip) = g - s * (h + g * tau);
            R(j, iq) = h + s * (g - h * tau);
          }
          for (int j = ip + 1; j < iq; ++j) {
            g = R(ip, j);
            h = R(j, iq);
            R(ip, j) = g - s * (h + g * tau);
            R(j, iq) = h + s * (g - h * tau);
          }
          for (int j = iq + 1; j < n; ++j) {
            g = R(ip, j);
            h = R(iq, j);
            R(ip, j) = g - s * (h + g * tau);
            R(iq, j) = h + s * (g - h * tau);
          }
          for (int j = 0; j < n; ++j) {
            g = v[j][ip];
            h = v[j][iq];
            v[j][ip] = g - s * (h + g * tau);
            v[j][iq] = h + s * (g - h * tau);
          }
        }
      }
    }
    for (int ip = 0; ip < n; ++ip) {
      b[ip] += z[ip];
      d[ip] = b[ip];
      z[ip] = 0.0;
    }
  }
  // FCL prints "too many iterations" and leaves dout and vout as they were; a symmetric 3 x 3
  // matrix converges in a handful of sweeps, so this is not reached. Fall back to FCL's own
  // call, which does exactly that, rather than invent an answer.
  fcl::eigen_old(m, dout, vout);
}

// One record per triangle, read at every level of the tree: its three vertices (copied, so a
// node's pass reads one record per triangle instead of an index triple and three vertices
// scattered in the vertex array) and its terms of the covariance sums.
struct TriangleRecord {
  fcl::Vector3d vertex[3];
  double vertexSum[3];  // p1 + p2 + p3
  double products[6];   // sums of p_i p_j over the three vertices: xx, yy, zz, xy, xz, yz
};

// What the fitter leaves for the splitter: FCL calls computeRule right after fit on the same
// primitives (recursiveBuildTree), and needs the node's first axis and mean centroid.
struct SplitRule {
  fcl::Vector3d splitVector = fcl::Vector3d::UnitX();
  double splitValue = 0.0;
  const unsigned int* primitives = nullptr;  // the node the rule is for
  int count = 0;
};

class FusedObbRssFitter final : public fcl::detail::BVFitterBase<fcl::OBBRSSd> {
 public:
  FusedObbRssFitter(int triangleCount, std::shared_ptr<SplitRule> rule)
      : triangleCount_(triangleCount), rule_(std::move(rule)) {}

  // endModel() may move FCL's copies of the vertices and triangles before it calls this, so
  // the per-triangle sums are formed on the first fit().
  void set(fcl::Vector3d* vertices, fcl::Triangle* triangles, fcl::BVHModelType type) override {
    if (type != fcl::BVH_MODEL_TRIANGLES) throw std::logic_error("fused OBBRSS fitter: triangles only");
    vertices_ = vertices;
    triangles_ = triangles;
    records_.reset();
    fallback_.reset();
  }
  // Refitting a deformed model (FCL's update path, previous and current vertices): FCL's own
  // fitter. scatter never deforms a mesh; this keeps the class complete.
  void set(fcl::Vector3d* vertices, fcl::Vector3d* previous, fcl::Triangle* triangles,
           fcl::BVHModelType type) override {
    fallback_ = std::make_unique<fcl::detail::BVFitter<fcl::OBBRSSd>>();
    fallback_->set(vertices, previous, triangles, type);
  }
  fcl::OBBRSSd fit(unsigned int* primitives, int count) override;
  void clear() override {
    vertices_ = nullptr;
    triangles_ = nullptr;
    records_.reset();
    projected_ = {};
    if (fallback_) fallback_->clear();
  }

 private:
  void prepare();
  void fitRss(int pointCount, fcl::RSSd& rss) const;

  int triangleCount_;
  std::shared_ptr<SplitRule> rule_;
  fcl::Vector3d* vertices_ = nullptr;
  fcl::Triangle* triangles_ = nullptr;
  // Every field is written by prepare(): allocated without the zeroing a vector would do.
  std::unique_ptr<TriangleRecord[]> records_;
  std::vector<fcl::Vector3d> projected_;  // the node's vertices in its axes, FCL's order
  std::unique_ptr<fcl::detail::BVFitter<fcl::OBBRSSd>> fallback_;
};

void FusedObbRssFitter::prepare() {
  records_.reset(new TriangleRecord[static_cast<std::size_t>(triangleCount_)]);
  projected_.resize(3 * static_cast<std::size_t>(triangleCount_));
  for (int i = 0; i < triangleCount_; ++i) {
    const fcl::Triangle& t = triangles_[i];
    const fcl::Vector3d& p1 = vertices_[t[0]];
    const fcl::Vector3d& p2 = vertices_[t[1]];
    const fcl::Vector3d& p3 = vertices_[t[2]];
    TriangleRecord& s = records_[static_cast<std::size_t>(i)];
    s.vertex[0] = p1;
    s.vertex[1] = p2;
    s.vertex[2] = p3;
    // The expressions of fcl::getCovariance (fcl/math/geometry-inl.h), term for term.
    for (int k = 0; k < 3; ++k) s.vertexSum[k] = p1[k] + p2[k] + p3[k];
    s.products[0] = p1[0] * p1[0] + p2[0] * p2[0] + p3[0] * p3[0];
    s.products[1] = p1[1] * p1[1] + p2[1] * p2[1] + p3[1] * p3[1];
    s.products[2] = p1[2] * p1[2] + p2[2] * p2[2] + p3[2] * p3[2];
    s.products[3] = p1[0] * p1[1] + p2[0] * p2[1] + p3[0] * p3[1];
    s.products[4] = p1[0] * p1[2] + p2[0] * p2[2] + p3[0] * p3[2];
    s.products[5] = p1[1] * p1[2] + p2[1] * p2[2] + p3[1] * p3[2];
  }
}

fcl::OBBRSSd FusedObbRssFitter::fit(unsigned int* primitives, int count) {
  if (fallback_) return fallback_->fit(primitives, count);
  if (!records_) prepare();
  // Covariance, as fcl::getCovariance.
  double s1[3] = {0.0, 0.0, 0.0}, s2[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < count; ++i) {
    const TriangleRecord& s = records_[primitives[i]];
    for (int k = 0; k < 3; ++k) s1[k] += s.vertexSum[k];
    for (int k = 0; k < 6; ++k) s2[k] += s.products[k];
  }
  const int points = 3 * count;
  fcl::Matrix3d m;
  m(0, 0) = s2[0] - s1[0] * s1[0] / points;
  m(1, 1) = s2[1] - s1[1] * s1[1] / points;
  m(2, 2) = s2[2] - s1[2] * s1[2] / points;
  m(0, 1) = s2[3] - s1[0] * s1[1] / points;
  m(1, 2) = s2[5] - s1[1] * s1[2] / points;
  m(0, 2) = s2[4] - s1[0] * s1[2] / points;
  m(1, 0) = m(0, 1);
  m(2, 0) = m(0, 2);
  m(2, 1) = m(1, 2);
  fcl::Matrix3d eigenvectors;
  fcl::Vector3d eigenvalues;
  jacobiEigen(m, eigenvalues, eigenvectors);
  fcl::OBBRSSd bv;
  fcl::axisFromEigen(eigenvectors, eigenvalues, bv.obb.axis);
  bv.rss.axis = bv.obb.axis;
  const fcl::Matrix3d& axis = bv.obb.axis;

  // One projection for both volumes; the OBB's extents as getExtentAndCenter_mesh.
  const double huge = std::numeric_limits<double>::max();
  fcl::Vector3d lo = fcl::Vector3d::Constant(huge), hi = fcl::Vector3d::Constant(-huge);
  int p = 0;
  for (int i = 0; i < count; ++i) {
    const TriangleRecord& t = records_[primitives[i]];
    for (int j = 0; j < 3; ++j) {
      const fcl::Vector3d& v = t.vertex[j];
      fcl::Vector3d& q = projected_[static_cast<std::size_t>(p++)];
      q = fcl::Vector3d(axis.col(0).dot(v), axis.col(1).dot(v), axis.col(2).dot(v));
      // FCL's "if (q > hi) hi = q; if (q < lo) lo = q;", without the branches.
      for (int k = 0; k < 3; ++k) {
        hi[k] = std::max(hi[k], q[k]);
        lo[k] = std::min(lo[k], q[k]);
      }
    }
  }
  const fcl::Vector3d middle = (hi + lo) / 2;
  bv.obb.To.noalias() = axis * middle;
  bv.obb.extent.noalias() = (hi - lo) / 2;
  fitRss(points, bv.rss);

  // FCL's splitter for OBBRSS (computeSplitValue_mean): the first axis, through the mean of
  // the centroids; its centroid sum is s1, summed in the same order.
  rule_->splitVector = axis.col(0);
  rule_->splitValue = (s1[0] * rule_->splitVector[0] + s1[1] * rule_->splitVector[1] +
                       s1[2] * rule_->splitVector[2]) /
                      (3 * count);
  rule_->primitives = primitives;
  rule_->count = count;
  return bv;
}

// fcl::getRadiusAndOriginAndRectangleSize (fcl/math/geometry-inl.h) on the projected points,
// with its arithmetic unchanged. Its two passes that grow the rectangle along x and along y
// are merged here (each keeps the least or the greatest of values that do not depend on the
// running bound, so the order of the passes does not matter), as are its two passes over x
// and its two over y; the corner pass is sequential and stays as it is.
void FusedObbRssFitter::fitRss(int pointCount, fcl::RSSd& rss) const {
  const fcl::Vector3d* P = projected_.data();
  double minz = P[0][2], maxz = P[0][2];
  int minX = 0, maxX = 0, minY = 0, maxY = 0;
  double loX = P[0][0], hiX = P[0][0], loY = P[0][1], hiY = P[0][1];
  // FCL's "if (v < lo) ... else if (v > hi) ...": since lo <= hi, a new low is never a new
  // high, so the two tests are independent, and written without branches.
  for (int i = 1; i < pointCount; ++i) {
    const double z = P[i][2];
    minz = std::min(minz, z);
    maxz = std::max(maxz, z);
    const double x = P[i][0];
    minX = x < loX ? i : minX;
    loX = std::min(loX, x);
    maxX = x > hiX ? i : maxX;
    hiX = std::max(hiX, x);
    const double y = P[i][1];
    minY = y < loY ? i : minY;
    loY = std::min(loY, y);
    maxY = y > hiY ? i : maxY;
    hiY = std::max(hiY, y);
  }
  const double r = 0.5 * (maxz - minz);
  const double radsqr = r * r;
  const double cz = 0.5 * (maxz + minz);
  auto reach = [&](int i) {
    const double dz = P[i][2] - cz;
    return std::sqrt(std::max<double>(radsqr - dz * dz, 0));
  };
  double minx = P[minX][0] + reach(minX), maxx = P[maxX][0] - reach(maxX);
  double miny = P[minY][1] + reach(minY), maxy = P[maxY][1] - reach(maxY);
  for (int i = 0; i < pointCount; ++i) {
    if (P[i][0] < minx) minx = std::min(minx, P[i][0] + reach(i));
    if (P[i][0] > maxx) maxx = std::max(maxx, P[i][0] - reach(i));
    if (P[i][1] < miny) miny = std::min(miny, P[i][1] + reach(i));
    if (P[i][1] > maxy) maxy = std::max(maxy, P[i][1] - reach(i));
  }
  // Corners: FCL's loop, as it is.
  const double a = std::sqrt(0.5);
  for (int i = 0; i < pointCount; ++i) {
    double dx, dy, u, t;
    if (P[i][0] > maxx) {
      if (P[i][1] > maxy) {
        dx = P[i][0] - maxx;
        dy = P[i][1] - maxy;
        u = dx * a + dy * a;
        t = (a * u - dx) * (a * u - dx) + (a * u - dy) * (a * u - dy) + (cz - P[i][2]) * (cz - P[i][2]);
        u = u - std::sqrt(std::max<double>(radsqr - t, 0));
        if (u > 0) {
          maxx += u * a;
          maxy += u * a;
        }
      } else if (P[i][1] < miny) {
        dx = P[i][0] - maxx;
        dy = P[i][1] - miny;
        u = dx * a - dy * a;
        t = (a * u - dx) * (a * u - dx) + (-a * u - dy) * (-a * u - dy) + (cz - P[i][2]) * (cz - P[i][2]);
        u = u - std::sqrt(std::max<double>(radsqr - t, 0));
        if (u > 0) {
          maxx += u * a;
          miny -= u * a;
        }
      }
    } else if (P[i][0] < minx) {
      if (P[i][1] > maxy) {
        dx = P[i][0] - minx;
        dy = P[i][1] - maxy;
        u = dy * a - dx * a;
        t = (-a * u - dx) * (-a * u - dx) + (a * u - dy) * (a * u - dy) + (cz - P[i][2]) * (cz - P[i][2]);
        u = u - std::sqrt(std::max<double>(radsqr - t, 0));
        if (u > 0) {
          minx -= u * a;
          maxy += u * a;
        }
      } else if (P[i][1] < miny) {
        dx = P[i][0] - minx;
        dy = P[i][1] - miny;
        u = -dx * a - dy * a;
        t = (-a * u - dx) * (-a * u - dx) + (-a * u - dy) * (-a * u - dy) + (cz - P[i][2]) * (cz - P[i][2]);
        u = u - std::sqrt(std::max<double>(radsqr - t, 0));
        if (u > 0) {
          minx -= u * a;
          miny -= u * a;
        }
      }
    }
  }
  const fcl::Matrix3d& axis = rss.axis;
  rss.To = axis.col(0) * minx + axis.col(1) * miny + axis.col(2) * cz;
  rss.l[0] = maxx - minx;
  if (rss.l[0] < 0) rss.l[0] = 0;
  rss.l[1] = maxy - miny;
  if (rss.l[1] < 0) rss.l[1] = 0;
  rss.r = r;
}

class FusedObbRssSplitter final : public fcl::detail::BVSplitterBase<fcl::OBBRSSd> {
 public:
  explicit FusedObbRssSplitter(std::shared_ptr<SplitRule> rule) : rule_(std::move(rule)) {}
  void set(fcl::Vector3d*, fcl::Triangle*, fcl::BVHModelType) override {}
  void computeRule(const fcl::OBBRSSd&, unsigned int* primitives, int count) override {
    // The rule was computed by fit() on these primitives; anything else is a change in FCL's
    // build order that this class does not know about.
    if (rule_->primitives != primitives || rule_->count != count)
      throw std::logic_error("fused OBBRSS splitter: computeRule not right after fit");
    splitVector_ = rule_->splitVector;
    splitValue_ = rule_->splitValue;
  }
  bool apply(const fcl::Vector3d& q) const override { return splitVector_.dot(q) > splitValue_; }
  void clear() override {}

 private:
  std::shared_ptr<SplitRule> rule_;
  fcl::Vector3d splitVector_ = fcl::Vector3d::UnitX();
  double splitValue_ = 0.0;
};

template <class BV>
std::shared_ptr<fcl::BVHModel<BV>> buildBvh(const TriangleMesh& mesh, BvhFit fit) {
  auto model = std::make_shared<fcl::BVHModel<BV>>();
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles)
    triangles.emplace_back(static_cast<std::size_t>(t(0)), static_cast<std::size_t>(t(1)),
                           static_cast<std::size_t>(t(2)));
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
  model->addSubModel(mesh.vertices, triangles);
  if constexpr (std::is_same_v<BV, fcl::OBBRSSd>) {
    if (fit == BvhFit::kFused) {
      auto rule = std::make_shared<SplitRule>();
      model->bv_fitter = std::make_shared<FusedObbRssFitter>(model->num_tris, rule);
      model->bv_splitter = std::make_shared<FusedObbRssSplitter>(rule);
    }
  }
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

FclGeometry FclGeometry::fromMesh(const TriangleMesh& meshBody, BvhKind kind, BvhFit fit) {
  if (meshBody.triangles.empty()) throw std::invalid_argument("mesh has no triangles");
  auto impl = std::make_shared<Impl>();
  std::shared_ptr<fcl::CollisionGeometryd> bvh;
  switch (kind) {
    case BvhKind::kObbRss: bvh = buildBvh<fcl::OBBRSSd>(meshBody, fit); break;
    case BvhKind::kRss: bvh = buildBvh<fcl::RSSd>(meshBody, fit); break;
    case BvhKind::kIos: bvh = buildBvh<fcl::kIOSd>(meshBody, fit); break;
  }
  impl->parts.push_back({std::move(bvh), Vec3::Zero()});
  FclGeometry g;
  g.impl_ = std::move(impl);
  return g;
}

namespace {

const fcl::BVHModel<fcl::OBBRSSd>& obbRssModel(const FclGeometry& g) {
  const auto& parts = g.impl().parts;
  const auto* model =
      parts.size() == 1 ? dynamic_cast<const fcl::BVHModel<fcl::OBBRSSd>*>(parts[0].geometry.get())
                        : nullptr;
  if (!model) throw std::invalid_argument("not an OBBRSS mesh geometry");
  return *model;
}

}  // namespace

BvhAudit auditBvh(const FclGeometry& mesh) {
  const fcl::BVHModel<fcl::OBBRSSd>& model = obbRssModel(mesh);
  BvhAudit audit;
  audit.nodes = model.getNumBVs();
  std::vector<int> stack;
  for (int n = 0; n < audit.nodes; ++n) {
    const fcl::OBBd& obb = model.getBV(n).bv.obb;
    const fcl::RSSd& rss = model.getBV(n).bv.rss;
    if (model.getBV(n).isLeaf()) ++audit.leaves;
    stack.assign(1, n);
    while (!stack.empty()) {
      const fcl::BVNode<fcl::OBBRSSd>& node = model.getBV(stack.back());
      stack.pop_back();
      if (!node.isLeaf()) {
        stack.push_back(node.leftChild());
        stack.push_back(node.rightChild());
        continue;
      }
      const fcl::Triangle& t = model.tri_indices[node.primitiveId()];
      for (int j = 0; j < 3; ++j) {
        const Vec3 p = model.vertices[t[j]];
        const Vec3 inObb = obb.axis.transpose() * (p - obb.To);
        audit.worstObbExcess =
            std::max(audit.worstObbExcess, (inObb.cwiseAbs() - obb.extent).maxCoeff());
        // The RSS: the rectangle [0, l0] x [0, l1] in its first two axes from To, swept by a
        // sphere of radius r.
        const Vec3 inRss = rss.axis.transpose() * (p - rss.To);
        const Vec3 offRectangle(inRss.x() - std::clamp(inRss.x(), 0.0, rss.l[0]),
                                inRss.y() - std::clamp(inRss.y(), 0.0, rss.l[1]), inRss.z());
        audit.worstRssExcess = std::max(audit.worstRssExcess, offRectangle.norm() - rss.r);
      }
    }
  }
  return audit;
}

bool sameBvh(const FclGeometry& a, const FclGeometry& b) {
  const fcl::BVHModel<fcl::OBBRSSd>& ma = obbRssModel(a);
  const fcl::BVHModel<fcl::OBBRSSd>& mb = obbRssModel(b);
  if (ma.getNumBVs() != mb.getNumBVs()) return false;
  auto same = [](const auto& x, const auto& y) {
    return std::memcmp(x.data(), y.data(), sizeof(double) * static_cast<std::size_t>(x.size())) == 0;
  };
  for (int n = 0; n < ma.getNumBVs(); ++n) {
    const auto& x = ma.getBV(n);
    const auto& y = mb.getBV(n);
    if (x.first_child != y.first_child || x.first_primitive != y.first_primitive ||
        x.num_primitives != y.num_primitives)
      return false;
    if (!same(x.bv.obb.axis, y.bv.obb.axis) || !same(x.bv.obb.To, y.bv.obb.To) ||
        !same(x.bv.obb.extent, y.bv.obb.extent) || !same(x.bv.rss.axis, y.bv.rss.axis) ||
        !same(x.bv.rss.To, y.bv.rss.To) ||
        std::memcmp(x.bv.rss.l, y.bv.rss.l, sizeof x.bv.rss.l) != 0 ||
        std::memcmp(&x.bv.rss.r, &y.bv.rss.r, sizeof x.bv.rss.r) != 0)
      return false;
  }
  return true;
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
