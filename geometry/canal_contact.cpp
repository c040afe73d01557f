// The canal element test (geometry/canal_surface.h): the 2-D minimisation of the gap
// between two sphere families, the flat-end strips, and a chain's spheres against a canal.
#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/canal_pieces.h"
#include "geometry/canal_surface.h"
#include "geometry/contact_average.h"
#include "geometry/tolerances.h"

namespace scatter {
namespace {

using canal_detail::evaluate;
using canal_detail::pieceIndex;

// --- The minimisation -------------------------------------------------------------------

// One family of spheres in the inertial frame: a canal, or a single sphere (count 1, knots
// equal), which canalChainContact uses without building a CanalSurface per sphere.
struct Family {
  const double* knots;
  const CanalPiece* pieces;
  int count;
  double maxRadius;
  bool concave;
  Vec3 origin;
  Vec3 axis;
  const CanalStrip* strips = nullptr;  // the flat ends' strips (CanalSurface::strips)
  int stripCount = 0;
  double stripBehind = 0.0;  // how far behind a strip a centre still counts (a disc radius)
  double stripReach = 0.0;   // the strips' largest radius
};

Family familyOf(const CanalPlacement& p) {
  const CanalSurface& c = *p.canal;
  double reach = 0.0;
  for (const CanalStrip& s : c.strips) reach = std::max({reach, s.ra, s.rb});
  return {c.knots.data(), c.pieces.data(), c.pieceCount(), c.maxRadius, c.concaveRadius,
          p.origin, p.axis, c.strips.data(), static_cast<int>(c.strips.size()),
          std::max(c.flatStartRadius, c.flatEndRadius), reach};
}

struct Eval {
  double f = 0.0, g = 0.0;  // f(s, t), |D|
  Vec3 D = Vec3::Zero();    // c_A(s) - c_B(t), relative
  CanalRadius ra, rb;
};

struct Problem {
  const Family& A;
  const Family& B;
  Vec3 d;  // o_A - o_B, formed first so that far from the origin D keeps its digits
  double scale;

  Eval at(double s, int ka, double t, int kb) const {
    Eval e;
    e.D = d + s * A.axis - t * B.axis;
    e.g = e.D.norm();
    e.ra = evaluate(A.pieces[ka], s);
    e.rb = evaluate(B.pieces[kb], t);
    e.f = e.g - e.ra.rho - e.rb.rho;
    return e;
  }
  // d f / d s and d f / d t with the pieces ka, kb (one-sided at a knot).
  void gradient(const Eval& e, double& gs, double& gt) const {
    const bool defined = e.g > 1e-14 * scale;  // |D| has no gradient at 0: 0 is a subgradient
    gs = (defined ? e.D.dot(A.axis) / e.g : 0.0) - e.ra.slope;
    gt = (defined ? -e.D.dot(B.axis) / e.g : 0.0) - e.rb.slope;
  }
};

// Closest points of the two axis segments (s in [s0, s1], t in [t0, t1]), the classic
// clamped solve; parallel axes take the middle of the overlap of their projections.
void axisClosest(const Problem& P, double s0, double s1, double t0, double t1, double& s,
                 double& t) {
  const double c = P.A.axis.dot(P.B.axis);
  const double da = P.d.dot(P.A.axis), db = P.d.dot(P.B.axis);
  const double denom = 1.0 - c * c;
  // Minimise |d + s a - t b|^2: s - c t = -da, c s - t = -db.
  if (denom > tolerance::kParallelAxesSin2) {
    s = std::clamp((c * db - da) / denom, s0, s1);
  } else {
    // t as a function of s is t = c s + db; overlap of [s0, s1] with B's box mapped to s.
    const double u0 = c > 0 ? (t0 - db) / c : (t1 - db) / c;
    const double u1 = c > 0 ? (t1 - db) / c : (t0 - db) / c;
    const double lo = std::max(s0, u0), hi = std::min(s1, u1);
    s = lo <= hi ? 0.5 * (lo + hi) : (u1 < s0 ? s0 : s1);
  }
  t = std::clamp(c * s + db, t0, t1);
  s = std::clamp(c * t - da, s0, s1);
}

struct Minimum {
  double s = 0.0, t = 0.0;
  int ka = 0, kb = 0;
  Eval e;
};

// Projected Newton on the box, piece by piece. f is smooth inside a cell (one piece of each
// family), so each step is a Newton step (or a steepest-descent step where the Hessian is not
// positive definite), cut back to stay inside the cell and by Armijo backtracking. A variable
// on a cell's edge whose derivative points out of the cell either crosses into the next
// piece (when f decreases that way too) or, at a box end or a kink where both one-sided
// derivatives point out, is held there (the kink's minimum: rho concave makes -rho convex, so
// a kink of rho is a valley of f). f decreases at every accepted step and there are finitely
// many cells, so the iteration ends; when f is convex (both rho concave: |D| is the norm of
// an affine map, convex) the point where it ends is the global minimum.
Minimum descend(const Problem& P, double s, double t) {
  const Family& A = P.A;
  const Family& B = P.B;
  Minimum m;
  m.s = s;
  m.t = t;
  m.ka = pieceIndex(A.knots, A.count, s);
  m.kb = pieceIndex(B.knots, B.count, t);
  m.e = P.at(m.s, m.ka, m.t, m.kb);
  // Each crossing into a neighbouring piece takes up to two iterations (the step to the edge,
  // the switch), so the bound grows with the pieces: a finely sampled profile has thousands,
  // and a fixed bound stopped the descent cells short of the minimum.
  const int maxIterations = 64 + 4 * (A.count + B.count);
  for (int iteration = 0; iteration < maxIterations; ++iteration) {
    double g[2];
    P.gradient(m.e, g[0], g[1]);
    double* x[2] = {&m.s, &m.t};
    int* k[2] = {&m.ka, &m.kb};
    const Family* fam[2] = {&A, &B};
    bool free[2];
    bool switched = false;
    for (int i = 0; i < 2; ++i) {
      const Family& F = *fam[i];
      const double lo = F.knots[*k[i]], hi = F.knots[*k[i] + 1];
      free[i] = hi > lo;
      if (!free[i]) continue;
      if (*x[i] <= lo && g[i] > 0.0) {
        free[i] = false;
        if (*k[i] > 0) {  // f's slope on the left piece at the knot: crossing if it rises too
          const CanalRadius left = evaluate(F.pieces[*k[i] - 1], *x[i]);
          const CanalRadius& here = i == 0 ? m.e.ra : m.e.rb;
          if (g[i] + here.slope - left.slope > 0.0) {
            --*k[i];
            switched = true;
          }
        }
      } else if (*x[i] >= hi && g[i] < 0.0) {
        free[i] = false;
        if (*k[i] + 1 < F.count) {
          const CanalRadius right = evaluate(F.pieces[*k[i] + 1], *x[i]);
          const CanalRadius& here = i == 0 ? m.e.ra : m.e.rb;
          if (g[i] + here.slope - right.slope < 0.0) {
            ++*k[i];
            switched = true;
          }
        }
      }
    }
    if (switched) {
      m.e = P.at(m.s, m.ka, m.t, m.kb);
      continue;
    }
    if (!free[0] && !free[1]) break;
    // The Hessian of |D| is (J^T J - (J^T u)(J^T u)^T)/|D| with J = [a_A, -a_B], u = D/|D|.
    double H[2][2] = {{0, 0}, {0, 0}};
    if (m.e.g > 1e-14 * P.scale) {
      const Vec3 u = m.e.D / m.e.g;
      const double ua = u.dot(A.axis), ub = u.dot(B.axis), c = A.axis.dot(B.axis);
      H[0][0] = (1.0 - ua * ua) / m.e.g;
      H[1][1] = (1.0 - ub * ub) / m.e.g;
      H[0][1] = H[1][0] = (ua * ub - c) / m.e.g;
    }
    H[0][0] -= m.e.ra.curvature;
    H[1][1] -= m.e.rb.curvature;
    double step[2] = {0.0, 0.0};
    // A Newton step may point out of the cell through an edge the variable sits on (the
    // Hessian couples s and t) although its own derivative does not: that variable is then
    // held and the step taken in the other alone.
    for (int pass = 0; pass < 2; ++pass) {
    step[0] = step[1] = 0.0;
    if (free[0] && free[1]) {
      // Eigen-decomposition of the 2x2: directions of (near) zero curvature (parallel axes,
      // where f is constant along a valley) are left out, a pseudo-inverse step.
      const double tr = H[0][0] + H[1][1], det = H[0][0] * H[1][1] - H[0][1] * H[0][1];
      const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
      const double l1 = 0.5 * tr + disc, l2 = 0.5 * tr - disc;
      if (l1 > 0.0) {
        double v1x = H[0][1], v1y = l1 - H[0][0];
        if (std::abs(v1x) + std::abs(v1y) == 0.0) {
          v1x = l1 - H[1][1];
          v1y = H[0][1];
        }
        if (std::abs(v1x) + std::abs(v1y) == 0.0) {
          v1x = 1.0;
          v1y = 0.0;
        }
        const double n1 = std::hypot(v1x, v1y);
        v1x /= n1;
        v1y /= n1;
        const double v2x = -v1y, v2y = v1x;
        const double g1 = v1x * g[0] + v1y * g[1], g2 = v2x * g[0] + v2y * g[1];
        const double s1 = -g1 / l1;
        const double s2 = l2 > 1e-9 * l1 ? -g2 / l2 : -g2 * P.scale;
        step[0] = s1 * v1x + s2 * v2x;
        step[1] = s1 * v1y + s2 * v2y;
      } else {
        step[0] = -g[0] * P.scale;
        step[1] = -g[1] * P.scale;
      }
    } else {
      const int i = free[0] ? 0 : 1;
      step[i] = H[i][i] > 0.0 ? -g[i] / H[i][i] : -g[i] * P.scale;
    }
      bool blocked = false;
      for (int i = 0; i < 2; ++i) {
        if (!free[i] || step[i] == 0.0) continue;
        const double lo = fam[i]->knots[*k[i]], hi = fam[i]->knots[*k[i] + 1];
        if ((step[i] > 0.0 && *x[i] >= hi) || (step[i] < 0.0 && *x[i] <= lo)) {
          free[i] = false;
          blocked = true;
        }
      }
      if (!blocked) break;
      if (!free[0] && !free[1]) {
        step[0] = step[1] = 0.0;
        break;
      }
    }
    if (step[0] == 0.0 && step[1] == 0.0) break;
    double slope = step[0] * g[0] + step[1] * g[1];
    if (!(slope < 0.0)) {  // not a descent direction (rounding): steepest descent
      step[0] = free[0] ? -g[0] * P.scale : 0.0;
      step[1] = free[1] ? -g[1] * P.scale : 0.0;
      slope = step[0] * g[0] + step[1] * g[1];
      if (!(slope < 0.0)) break;
    }
    // Longest step inside the cell; the variable that meets an edge is put on it exactly.
    double alphaMax = 1.0;
    int hits = -1;
    for (int i = 0; i < 2; ++i) {
      if (step[i] == 0.0) continue;
      const double lo = fam[i]->knots[*k[i]], hi = fam[i]->knots[*k[i] + 1];
      const double room = (step[i] > 0.0 ? hi - *x[i] : lo - *x[i]) / step[i];
      if (room < alphaMax) {
        alphaMax = std::max(0.0, room);
        hits = i;
      }
    }
    double alpha = alphaMax;
    bool accepted = false;
    Minimum trial = m;
    for (int cut = 0; cut < 50 && alpha > 0.0; ++cut) {
      trial.s = m.s + alpha * step[0];
      trial.t = m.t + alpha * step[1];
      if (alpha == alphaMax && hits >= 0) {
        const double lo = fam[hits]->knots[*k[hits]], hi = fam[hits]->knots[*k[hits] + 1];
        (hits == 0 ? trial.s : trial.t) = step[hits] > 0.0 ? hi : lo;
      }
      trial.s = std::clamp(trial.s, A.knots[m.ka], A.knots[m.ka + 1]);
      trial.t = std::clamp(trial.t, B.knots[m.kb], B.knots[m.kb + 1]);
      trial.e = P.at(trial.s, m.ka, trial.t, m.kb);
      // Near the minimum f changes by less than its rounding (f ~ f* + H h^2/2 is flat to
      // sqrt(eps) in h), so a step whose predicted decrease is below f's rounding is taken on
      // the gradient's word: Newton's last steps put s and t to full precision.
      const bool belowRounding = -alpha * slope <= 1e-15 * P.scale;
      if (belowRounding || trial.e.f <= m.e.f + 1e-4 * alpha * slope) {
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) break;  // no decrease left at rounding level
    const double moved = std::abs(trial.s - m.s) + std::abs(trial.t - m.t);
    const bool onEdge = alpha == alphaMax && hits >= 0;
    m = trial;
    if (!onEdge && moved <= 1e-15 * P.scale) break;
  }
  return m;
}

// Exactly parallel axes: f is constant along s -> s + h, t -> t + c h wherever rho_A and
// rho_B are (cylinders side by side), a valley of minimisers; its middle is the contact, as
// the paper's average over touching sphere pairs would put it.
void centreOfValley(const Problem& P, Minimum& m) {
  const double c = P.A.axis.dot(P.B.axis) > 0.0 ? 1.0 : -1.0;
  const double s0 = P.A.knots[0], s1 = P.A.knots[P.A.count];
  const double t0 = P.B.knots[0], t1 = P.B.knots[P.B.count];
  const double level = m.e.f + 1e-12 * P.scale;
  auto f = [&](double h) {
    const double s = m.s + h, t = m.t + c * h;
    return m.e.g - evaluate(P.A.pieces[pieceIndex(P.A.knots, P.A.count, s)], s).rho -
           evaluate(P.B.pieces[pieceIndex(P.B.knots, P.B.count, t)], t).rho;
  };
  // The valley's ends within the box: h such that s and t stay inside.
  const double hLo = std::max(s0 - m.s, c > 0 ? t0 - m.t : m.t - t1);
  const double hHi = std::min(s1 - m.s, c > 0 ? t1 - m.t : m.t - t0);
  auto edge = [&](double bound) {  // farthest h towards `bound` still on the level set
    if (f(bound) <= level) return bound;
    double in = 0.0, out = bound;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (in + out);
      (f(mid) <= level ? in : out) = mid;
    }
    return in;
  };
  const double h = 0.5 * (edge(hLo) + edge(hHi));
  if (h == 0.0) return;
  m.s += h;
  m.t += c * h;
  m.ka = pieceIndex(P.A.knots, P.A.count, m.s);
  m.kb = pieceIndex(P.B.knots, P.B.count, m.t);
  m.e = P.at(m.s, m.ka, m.t, m.kb);
}

// A strip of one family's true surface near a flat end (CanalStrip), against the other
// family's spheres. In the owner's meridian half-plane a sphere centre c is the point
// (x, r) = ((c - o).a, |(c - o) - x a|); its nearest point on the revolved segment lies in the
// same half-plane, so the 3-D distance is the 2-D distance from (x, r) to the segment.
struct StripGap {
  double gap = std::numeric_limits<double>::infinity();
  double t = 0.0;
  Vec3 nearest = Vec3::Zero(), direction = Vec3::UnitZ();  // strip point; unit, strip to sphere
};

// min over t in the family's box of dist(c(t), strip) - rho(t): a coarse grid, then golden
// section about its best node (convex for a concave rho on a flat face: the distance to a
// convex set is convex). A centre behind a face, over its span, counts its signed distance
// -h, down to h = `behind`: a nose tip past a face stays continuous, and deeper the face has
// nothing to say (it is a face of a solid, not a slab); the spheres answer there, and behind
// a side band always.
StripGap stripAgainstFamily(const CanalStrip& strip, double behind, const Vec3& ownerOrigin,
                            const Vec3& ownerAxis, const Family& F, const Vec3& familyOrigin) {
  const double t0 = F.knots[0], t1 = F.knots[F.count];
  const double dx = strip.xb - strip.xa, dr = strip.rb - strip.ra;
  const double len2 = dx * dx + dr * dr;
  // Any direction across the owner's axis, for centres on it.
  const Vec3 across = std::abs(ownerAxis.x()) < 0.9 ? ownerAxis.cross(Vec3::UnitX()).normalized()
                                                    : ownerAxis.cross(Vec3::UnitY()).normalized();
  auto at = [&](double t, StripGap& out) {
    const Vec3 v = familyOrigin + t * F.axis - ownerOrigin;
    const double x = v.dot(ownerAxis);
    const Vec3 radial = v - x * ownerAxis;
    const double r = radial.norm();
    const Vec3 er = r > 0.0 ? Vec3(radial / r) : across;
    const double u = std::clamp(((x - strip.xa) * dx + (r - strip.ra) * dr) / len2, 0.0, 1.0);
    const double qx = strip.xa + u * dx, qr = strip.ra + u * dr;
    const double ex = x - qx, er2 = r - qr;
    const double height = ex * strip.nx + er2 * strip.nr;
    const double rho = evaluate(F.pieces[pieceIndex(F.knots, F.count, t)], t).rho;
    out.t = t;
    out.nearest = ownerOrigin + qx * ownerAxis + qr * er;
    const bool over = u > 0.0 && u < 1.0;
    if (over && height < 0.0) {
      // Behind a side band lies the body's whole inside (its axis is nearer to the other
      // side than to this band): only a face's signed region is its own.
      const bool face = strip.nr == 0.0;
      const bool behindSide =
          (x - strip.xb) * strip.sideNx + (r - strip.rb) * strip.sideNr <= 0.0;
      out.gap = face && height >= -behind && behindSide ? height - rho
                                                        : std::numeric_limits<double>::infinity();
      out.direction = strip.nx * ownerAxis + strip.nr * er;
      return;
    }
    const double distance = std::hypot(ex, er2);
    out.gap = distance - rho;
    out.direction = distance > 0.0 ? Vec3((ex * ownerAxis + er2 * er) / distance)
                                   : Vec3(strip.nx * ownerAxis + strip.nr * er);
  };
  StripGap best, trial;
  constexpr int kGrid = 8;
  for (int i = 0; i <= kGrid; ++i) {
    at(t0 + (t1 - t0) * i / kGrid, trial);
    if (trial.gap < best.gap) best = trial;
  }
  if (t1 > t0) {
    const double h = (t1 - t0) / kGrid;
    double lo = std::max(t0, best.t - h), hi = std::min(t1, best.t + h);
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    double m1 = hi - phi * (hi - lo), m2 = lo + phi * (hi - lo);
    StripGap g1, g2;
    at(m1, g1);
    at(m2, g2);
    // To 1e-10 of the length: the normal at a rim moves by that over the rim's distance.
    for (int i = 0; i < 60 && hi - lo > 1e-10 * (t1 - t0); ++i) {
      if (g1.gap <= g2.gap) {
        hi = m2;
        m2 = m1;
        g2 = g1;
        m1 = hi - phi * (hi - lo);
        at(m1, g1);
      } else {
        lo = m1;
        m1 = m2;
        g1 = g2;
        m2 = lo + phi * (hi - lo);
        at(m2, g2);
      }
    }
    if (g1.gap < best.gap) best = g1;
    if (g2.gap < best.gap) best = g2;
  }
  return best;
}

// Distance between the segments p + s u, s in [s0, s1] and q + t v, t in [t0, t1] (u, v
// unit): alternate clamped projections from the unclamped solution, exact for segments
// (the clamped solve of Ericson, Real-Time Collision Detection 5.1.9).
double segmentDistance(const Vec3& p, const Vec3& u, double s0, double s1, const Vec3& q,
                       const Vec3& v, double t0, double t1) {
  const Vec3 w = p - q;
  const double c = u.dot(v), du = w.dot(u), dv = w.dot(v);
  const double denom = 1.0 - c * c;
  double s = denom > 1e-12 ? std::clamp((c * dv - du) / denom, s0, s1) : s0;
  double t = std::clamp(dv + c * s, t0, t1);
  s = std::clamp(c * t - du, s0, s1);
  t = std::clamp(dv + c * s, t0, t1);
  return (w + s * u - t * v).norm();
}

// The contact of two families (B's origin the frame of pointFromB), or none.
std::optional<ElementContact> familyContact(const Family& A, const Family& B) {
  const double s0 = A.knots[0], s1 = A.knots[A.count];
  const double t0 = B.knots[0], t1 = B.knots[B.count];
  const double scale = (s1 - s0) + (t1 - t0) + A.maxRadius + B.maxRadius;
  const Problem P{A, B, A.origin - B.origin, scale};
  double s, t;
  axisClosest(P, s0, s1, t0, t1, s, t);
  Minimum best = descend(P, s, t);
  if (!A.concave || !B.concave) {
    // f may have several valleys: also start from the best node of a coarse grid.
    constexpr int kGrid = 9;
    double bestF = std::numeric_limits<double>::infinity(), gs = s, gt = t;
    for (int i = 0; i < kGrid; ++i) {
      const double si = s0 + (s1 - s0) * i / (kGrid - 1);
      for (int j = 0; j < kGrid; ++j) {
        const double tj = t0 + (t1 - t0) * j / (kGrid - 1);
        const Eval e = P.at(si, pieceIndex(A.knots, A.count, si), tj,
                            pieceIndex(B.knots, B.count, tj));
        if (e.f < bestF) {
          bestF = e.f;
          gs = si;
          gt = tj;
        }
      }
    }
    const Minimum other = descend(P, gs, gt);
    if (other.e.f < best.e.f) best = other;
  }
  const double sin2 = A.axis.cross(B.axis).squaredNorm();
  if (sin2 <= tolerance::kParallelAxesSin2) centreOfValley(P, best);

  // Flat-end strips (faces and the side bands by them) of each body against the other's
  // spheres, all relative to B's origin.
  std::optional<ElementContact> discContact;
  double discGap = best.e.f;
  auto tryStrips = [&](const Family& owner, const Family& other, bool ownerIsA) {
    const Vec3 ownerOrigin = ownerIsA ? P.d : Vec3::Zero();
    const Vec3 otherOrigin = ownerIsA ? Vec3::Zero() : P.d;
    const double otherLo = other.knots[0], otherHi = other.knots[other.count];
    for (int k = 0; k < owner.stripCount; ++k) {
      const CanalStrip& strip = owner.strips[k];
      // Cull: the strip lies within max(ra, rb) of the owner's axis over [xa, xb], the other's
      // spheres within maxRadius of its axis segment: the strip's gap is at least `bound`,
      // and it matters only if it could touch and be the deepest.
      const double bound =
          segmentDistance(ownerOrigin, owner.axis, std::min(strip.xa, strip.xb),
                          std::max(strip.xa, strip.xb), otherOrigin, other.axis, otherLo, otherHi) -
          std::max(strip.ra, strip.rb) - other.maxRadius - 1e-9 * P.scale;
      if (bound > std::min(0.0, discGap)) continue;
      const StripGap g = stripAgainstFamily(strip, owner.stripBehind, ownerOrigin, owner.axis,
                                            other, otherOrigin);
      if (!(g.gap < discGap)) continue;
      discGap = g.gap;
      ElementContact c;
      c.depth = -g.gap;
      c.touchingPairs = 1;
      // direction: from the strip to the sphere's centre, the strip owner's outward normal.
      c.normal = ownerIsA ? Vec3(-g.direction) : g.direction;
      c.pointFromB = ownerIsA ? Vec3(g.nearest + 0.5 * c.depth * c.normal)
                              : Vec3(g.nearest - 0.5 * c.depth * c.normal);
      discContact = c;
    }
  };
  tryStrips(A, B, true);
  tryStrips(B, A, false);
  if (discContact) {
    if (discGap > 0.0) return std::nullopt;
    discContact->point = B.origin + discContact->pointFromB;
    return discContact;
  }
  if (best.e.f > 0.0) return std::nullopt;

  ElementContact contact;
  contact.depth = -best.e.f;
  contact.touchingPairs = 1;
  if (best.e.g > tolerance::kCoincidentCenters * (best.e.ra.rho + best.e.rb.rho)) {
    contact.normal = best.e.D / best.e.g;
  } else {
    // Centres coincide: axes crossing inside both bodies. Across both axes, away from B.
    const Vec3 across = A.axis.cross(B.axis);
    const double length = across.norm();
    if (length > 1e-9) {
      contact.normal = across / length;
      if (contact.normal.dot(A.origin - B.origin) < 0.0) contact.normal = -contact.normal;
    } else {
      contact.normal = chainFallbackNormal(A.origin, B.origin, A.maxRadius + B.maxRadius);
    }
  }
  contact.pointFromB = best.t * B.axis + (best.e.rb.rho - 0.5 * contact.depth) * contact.normal;
  contact.point = B.origin + contact.pointFromB;
  return contact;
}

}  // namespace

std::optional<ElementContact> canalContact(const CanalPlacement& a, const CanalPlacement& b) {
  return familyContact(familyOf(a), familyOf(b));
}

std::optional<ElementContact> canalChainContact(const CanalPlacement& canal,
                                                const ChainPlacement& chain, bool canalIsA) {
  const Family canalFamily = familyOf(canal);
  const SphereChain& spheres = *chain.chain;
  ContactAverage average;  // the paper's average over the touching spheres [10]-[11]
  // Sphere centres seen from the canal's axis, for a cheap cull before each minimisation.
  const Vec3 d = chain.origin - canal.origin;
  const double s0 = canal.canal->s0(), s1 = canal.canal->s1();
  for (int l = 0; l < spheres.size(); ++l) {
    const Vec3 centre = d + spheres.x[l] * chain.axis;
    const double along = std::clamp(centre.dot(canal.axis), s0, s1);
    const double reach = (spheres.radius[l] + std::max(canalFamily.maxRadius,
                                                        canalFamily.stripReach)) *
                         (1.0 + tolerance::kBoundingInflation);
    if ((centre - along * canal.axis).squaredNorm() > reach * reach) continue;
    const double knots[2] = {spheres.x[l], spheres.x[l]};
    CanalPiece piece;
    piece.alpha = spheres.radius[l];
    const Family sphere{knots, &piece, 1, spheres.radius[l], true, chain.origin, chain.axis};
    const auto c = canalIsA ? familyContact(canalFamily, sphere) : familyContact(sphere, canalFamily);
    if (c) average.add(c->pointFromB, c->normal, c->depth);
  }
  return average.finish(canalIsA ? chain.origin : canal.origin);
}

}  // namespace scatter
