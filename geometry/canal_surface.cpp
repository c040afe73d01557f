#include "geometry/canal_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/tolerances.h"

namespace scatter {
namespace {

// --- The profile as segments and circular arcs in the (x, r) half-plane -------------------

struct Point2 {
  double x = 0.0, r = 0.0;
};

// Element e joins vertices v0 -> v1: a segment, or an arc about (cx, cr) of radius R.
struct Element {
  int v0 = 0, v1 = 0;
  bool arc = false;
  double cx = 0.0, cr = 0.0, radius = 0.0;
};

struct ProfileCurve {
  std::vector<Point2> vertices;
  std::vector<Element> elements;
  double x0 = 0.0, x1 = 0.0, r0 = 0.0, r1 = 0.0;  // the profile's ends
};

double cross(double ax, double ar, double bx, double br) { return ax * br - ar * bx; }

// Circle through three points; false when they are (nearly) collinear.
bool circleThrough(const Point2& p, const Point2& q, const Point2& w, double& cx, double& cr,
                   double& radius) {
  const double bx = q.x - p.x, br = q.r - p.r, dx = w.x - p.x, dr = w.r - p.r;
  const double det = 2.0 * cross(bx, br, dx, dr);
  const double scale = (bx * bx + br * br) + (dx * dx + dr * dr);
  if (!(std::abs(det) > 1e-12 * scale)) return false;
  const double b2 = bx * bx + br * br, d2 = dx * dx + dr * dr;
  const double ux = (dr * b2 - br * d2) / det, ur = (bx * d2 - dx * b2) / det;
  cx = p.x + ux;
  cr = p.r + ur;
  radius = std::hypot(ux, ur);
  return true;
}

// Do profile points i..j lie on one arc (each within fitTol of the circle through i, the
// middle one and j), turning one way by less than a half turn, and bulging more than
// 10 fitTol off their chord (else the segments are as good)?
bool fitsArc(const std::vector<ProfilePoint>& p, int i, int j, double fitTol, Element& out) {
  const int m = (i + j) / 2;
  double cx, cr, radius;
  if (!circleThrough({p[i].x, p[i].r}, {p[m].x, p[m].r}, {p[j].x, p[j].r}, cx, cr, radius))
    return false;
  const double chord = std::hypot(p[j].x - p[i].x, p[j].r - p[i].r);
  if (!(chord < 2.0 * radius)) return false;
  const double sagitta = radius - std::sqrt(radius * radius - 0.25 * chord * chord);
  if (!(sagitta > 10.0 * fitTol)) return false;
  double turnSign = 0.0;
  for (int k = i; k <= j; ++k) {
    if (std::abs(std::hypot(p[k].x - cx, p[k].r - cr) - radius) > fitTol) return false;
    if (k < j) {
      const double t = cross(p[k].x - cx, p[k].r - cr, p[k + 1].x - cx, p[k + 1].r - cr);
      if (!(std::abs(t) > 0.0) || t * turnSign < 0.0) return false;
      turnSign = t;
    }
  }
  // Less than a half turn: the chord's ends on opposite sides of the centre would say more.
  const double ends = (p[i].x - cx) * (p[j].x - cx) + (p[i].r - cr) * (p[j].r - cr);
  if (!(ends > -radius * radius + 1e-9 * radius * radius) && chord > 1.9 * radius) return false;
  out.arc = true;
  out.cx = cx;
  out.cr = cr;
  out.radius = radius;
  return true;
}

ProfileCurve profileCurve(const RevolutionProfile& profile) {
  validateProfile(profile);
  const std::vector<ProfilePoint>& p = profile.points;
  ProfileCurve curve;
  curve.x0 = p.front().x;
  curve.x1 = p.back().x;
  curve.r0 = p.front().r;
  curve.r1 = p.back().r;
  double maxR = 0.0;
  for (const ProfilePoint& q : p) maxR = std::max(maxR, q.r);
  // Six printed digits of a 0.03 m ogive are 5e-7 m; 1e-4 of the radius takes those as arc
  // samples and leaves any real corner (a 1 degree turn over 1 cm is 4e-5 m off the circle
  // of its neighbours, so short runs through it fail the 10 fitTol bulge or the fit).
  const double fitTol = 1e-4 * maxR;

  auto addVertex = [&](double x, double r) {
    if (!curve.vertices.empty() && curve.vertices.back().x == x && curve.vertices.back().r == r)
      return static_cast<int>(curve.vertices.size()) - 1;
    curve.vertices.push_back({x, r});
    return static_cast<int>(curve.vertices.size()) - 1;
  };
  int last = -1;
  if (p.front().r > 0.0) last = addVertex(p.front().x, 0.0);
  // Vertex index of each profile point.
  std::vector<int> index(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const int v = addVertex(p[k].x, p[k].r);
    if (last >= 0 && v != last && k == 0) curve.elements.push_back({last, v});
    index[k] = v;
    last = v;
  }
  const int n = static_cast<int>(p.size());
  for (int i = 0; i + 1 < n;) {
    int best = -1;
    Element arc;
    for (int j = i + 3; j < n; ++j) {
      Element trial;
      if (!fitsArc(p, i, j, fitTol, trial)) break;
      best = j;
      arc = trial;
    }
    if (best > 0) {
      arc.v0 = index[i];
      arc.v1 = index[best];
      curve.elements.push_back(arc);
      i = best;
    } else {
      if (index[i] != index[i + 1]) curve.elements.push_back({index[i], index[i + 1]});
      ++i;
    }
  }
  if (p.back().r > 0.0) {
    const int v = addVertex(p.back().x, 0.0);
    curve.elements.push_back({index[n - 1], v});
  }
  return curve;
}

// Distance from (x, r) to element e, and the feature that realises it: a vertex (label = its
// index) or the inside of the element (label = vertices + e).
double distanceToElement(const ProfileCurve& c, int e, double x, double r, int& label) {
  const Element& el = c.elements[e];
  const Point2& p = c.vertices[el.v0];
  const Point2& q = c.vertices[el.v1];
  const int nv = static_cast<int>(c.vertices.size());
  if (!el.arc) {
    const double ux = q.x - p.x, ur = q.r - p.r;
    const double len2 = ux * ux + ur * ur;
    const double t = ((x - p.x) * ux + (r - p.r) * ur) / len2;
    if (t <= 0.0) {
      label = el.v0;
      return std::hypot(x - p.x, r - p.r);
    }
    if (t >= 1.0) {
      label = el.v1;
      return std::hypot(x - q.x, r - q.r);
    }
    label = nv + e;
    return std::abs(cross(ux, ur, x - p.x, r - p.r)) / std::sqrt(len2);
  }
  // Inside the arc's angle when the direction from the centre lies between its two ends.
  const double ax = p.x - el.cx, ar = p.r - el.cr, bx = q.x - el.cx, br = q.r - el.cr;
  const double wx = x - el.cx, wr = r - el.cr;
  const double turn = cross(ax, ar, bx, br);
  if (cross(ax, ar, wx, wr) * turn >= 0.0 && cross(wx, wr, bx, br) * turn >= 0.0 &&
      wx * (ax + bx) + wr * (ar + br) > 0.0) {
    label = nv + e;
    return std::abs(el.radius - std::hypot(wx, wr));
  }
  const double dp = std::hypot(x - p.x, r - p.r), dq = std::hypot(x - q.x, r - q.r);
  label = dp <= dq ? el.v0 : el.v1;
  return std::min(dp, dq);
}

double distanceToCurve(const ProfileCurve& c, double x, double r, int& label) {
  double best = std::numeric_limits<double>::infinity();
  const int nv = static_cast<int>(c.vertices.size());
  const double tie = 1e-13 * (c.x1 - c.x0);
  for (int e = 0; e < static_cast<int>(c.elements.size()); ++e) {
    int l = 0;
    const double d = distanceToElement(c, e, x, r, l);
    // Ties (a vertex shared with the next element, to rounding) go to an element's inside:
    // the vertex's square-root form would make a sliver piece there.
    if (d < best - tie || (d <= best + tie && l >= nv && label < nv)) {
      best = d;
      label = l;
    }
  }
  return best;
}

// The closed form of rho on the stretch where `label` is the nearest feature; `s` is a point
// inside that stretch (it fixes the signs).
CanalPiece pieceOf(const ProfileCurve& c, int label, double s) {
  const int nv = static_cast<int>(c.vertices.size());
  CanalPiece piece;
  if (label < nv) {
    const Point2& v = c.vertices[label];
    if (v.r > 1e-9 * (c.x1 - c.x0)) {
      piece.gamma = 1.0;
      piece.a = v.x;
      piece.b2 = v.r * v.r;
    } else {  // a vertex on the axis: |s - x_v|, linear on either side
      const double sign = s >= v.x ? 1.0 : -1.0;
      piece.alpha = -sign * v.x;
      piece.beta = sign;
    }
    return piece;
  }
  const Element& el = c.elements[label - nv];
  if (!el.arc) {
    // Signed distance from (s, 0) to the segment's line: cross(u, (s, 0) - p)/|u|, linear.
    const Point2& p = c.vertices[el.v0];
    const Point2& q = c.vertices[el.v1];
    const double ux = q.x - p.x, ur = q.r - p.r, len = std::hypot(ux, ur);
    piece.beta = -ur / len;
    piece.alpha = (ur * p.x - ux * p.r) / len;
    if (piece.alpha + piece.beta * s < 0.0) {
      piece.alpha = -piece.alpha;
      piece.beta = -piece.beta;
    }
    return piece;
  }
  // | R - |(s, 0) - C| |; a centre on the axis (a hemispherical cap, its centre found to
  // rounding) makes it linear: sqrt((s - a)^2 + b^2) with b ~ 1e-17 would carry no slope.
  if (std::abs(el.cr) <= 1e-9 * el.radius) {
    const double sign = s >= el.cx ? 1.0 : -1.0;
    const bool inside = el.radius >= std::abs(s - el.cx);
    piece.alpha = inside ? el.radius + sign * el.cx : -el.radius - sign * el.cx;
    piece.beta = inside ? -sign : sign;
    return piece;
  }
  const bool inside = el.radius >= std::hypot(s - el.cx, el.cr);
  piece.alpha = inside ? el.radius : -el.radius;
  piece.gamma = inside ? -1.0 : 1.0;
  piece.a = el.cx;
  piece.b2 = el.cr * el.cr;
  return piece;
}

CanalRadius evaluate(const CanalPiece& p, double s) {
  CanalRadius out;
  out.rho = p.alpha + p.beta * s;
  out.slope = p.beta;
  if (p.gamma != 0.0) {
    const double u = s - p.a;
    const double q = std::sqrt(u * u + p.b2);
    out.rho += p.gamma * q;
    out.slope += p.gamma * u / q;
    out.curvature = p.gamma * p.b2 / (q * q * q);
  }
  return out;
}

int pieceIndex(const double* knots, int count, double s) {
  const int k = static_cast<int>(std::upper_bound(knots, knots + count + 1, s) - knots) - 1;
  return std::clamp(k, 0, count - 1);
}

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
  for (int iteration = 0; iteration < 64; ++iteration) {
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
      out.gap = face && height >= -behind ? height - rho : std::numeric_limits<double>::infinity();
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
    const double t0 = other.knots[0], t1 = other.knots[other.count];
    for (int k = 0; k < owner.stripCount; ++k) {
      const CanalStrip& strip = owner.strips[k];
      // Cull: the strip lies within max(ra, rb) of the owner's axis over [xa, xb], the other's
      // spheres within maxRadius of its axis segment: the strip's gap is at least `bound`,
      // and it matters only if it could touch and be the deepest.
      const double bound =
          segmentDistance(ownerOrigin, owner.axis, std::min(strip.xa, strip.xb),
                          std::max(strip.xa, strip.xb), otherOrigin, other.axis, t0, t1) -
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

CanalRadius canalRadius(const CanalSurface& canal, double s) {
  s = std::clamp(s, canal.s0(), canal.s1());
  return evaluate(canal.pieces[pieceIndex(canal.knots.data(), canal.pieceCount(), s)], s);
}

CanalSurface canalSphere(double x, double radius) {
  CanalSurface canal;
  canal.knots = {x, x};
  CanalPiece piece;
  piece.alpha = radius;
  canal.pieces = {piece};
  canal.maxRadius = radius;
  return canal;
}

CanalSurface canalFromProfile(const RevolutionProfile& profile, double tolerance) {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance))
    throw std::invalid_argument("canal tolerance must be positive and finite");
  const ProfileCurve curve = profileCurve(profile);
  const double x0 = curve.x0, x1 = curve.x1, length = x1 - x0;
  // Labels (nearest feature) on a grid, then each change of label bisected to its knot.
  const int samples = std::max(2048, 64 * static_cast<int>(curve.elements.size()));
  auto labelAt = [&](double s) {
    int label = -1;
    distanceToCurve(curve, s, 0.0, label);
    return label;
  };
  std::vector<double> knots{x0};
  std::vector<int> labels;
  // Knots between a (label la) and b (label lb), in order.
  auto split = [&](auto&& self, double a, int la, double b, int lb) -> void {
    if (la == lb) return;
    if (b - a <= 1e-15 * length) {
      knots.push_back(b);
      labels.push_back(la);
      return;
    }
    const double mid = 0.5 * (a + b);
    const int lm = labelAt(mid);
    self(self, a, la, mid, lm);
    self(self, mid, lm, b, lb);
  };
  double prevS = x0;
  int prevLabel = labelAt(x0 + 1e-9 * length);
  for (int i = 1; i <= samples; ++i) {
    const double s = i == samples ? x1 : x0 + length * i / samples;
    const int label = labelAt(i == samples ? x1 - 1e-9 * length : s);
    split(split, prevS, prevLabel, s, label);
    prevS = s;
    prevLabel = label;
  }
  knots.push_back(x1);
  labels.push_back(prevLabel);

  CanalSurface canal;
  for (std::size_t k = 0; k < labels.size(); ++k) {
    const double a = knots[k], b = knots[k + 1];
    // A stretch shorter than 1e-9 of the length is a tie between two features found to
    // rounding (rho is continuous there): it joins its neighbour.
    if (!(b - a > 1e-9 * length)) {
      if (!canal.knots.empty()) canal.knots.back() = b;
      continue;
    }
    const CanalPiece piece = pieceOf(curve, labels[k], 0.5 * (a + b));
    if (canal.knots.empty()) canal.knots.push_back(a);
    canal.knots.push_back(b);
    canal.pieces.push_back(piece);
  }
  // rho >= 0 everywhere (the distance); a piece's rounding at its ends is clamped away.
  // Concavity: every piece concave (gamma <= 0) and rho' not rising at any knot.
  canal.concaveRadius = true;
  for (int k = 0; k < canal.pieceCount(); ++k) {
    if (canal.pieces[k].gamma > 0.0) canal.concaveRadius = false;
    if (k > 0) {
      const double left = evaluate(canal.pieces[k - 1], canal.knots[k]).slope;
      const double right = evaluate(canal.pieces[k], canal.knots[k]).slope;
      if (right > left + 1e-9) canal.concaveRadius = false;
    }
  }
  // Largest rho: at a knot, or where a square-root piece turns (s = a; beta is 0 there).
  double maxRho = 0.0;
  for (int k = 0; k < canal.pieceCount(); ++k) {
    const CanalPiece& p = canal.pieces[k];
    maxRho = std::max({maxRho, evaluate(p, canal.knots[k]).rho,
                       evaluate(p, canal.knots[k + 1]).rho});
    if (p.gamma != 0.0 && p.a > canal.knots[k] && p.a < canal.knots[k + 1])
      maxRho = std::max(maxRho, evaluate(p, p.a).rho);
  }
  canal.maxRadius = maxRho * (1.0 + tolerance::kBoundingInflation);
  canal.flatStartRadius = curve.r0;
  canal.flatEndRadius = curve.r1;
  // The strips of a flat end: its face (axis to rim) and the side band from the rim along
  // the next segment for two end radii (the spheres first touch the side about r_e from the
  // face, later on a widening boattail). An arc or a step next to the face gets no band.
  auto band = [&](const Point2& rim, const Point2& next, double outwardX) {
    CanalStrip face{rim.x, 0.0, rim.x, rim.r, outwardX, 0.0};
    canal.strips.push_back(face);
    const double dx = next.x - rim.x, dr = next.r - rim.r;
    if (dx * outwardX >= 0.0) return;  // a step, or not towards the body
    const double reach = 2.0 * rim.r;
    const double u = std::min(1.0, reach / std::abs(dx));
    CanalStrip side{rim.x, rim.r, rim.x + u * dx, rim.r + u * dr, 0.0, 0.0};
    const double len = std::hypot(dx, dr);
    side.nx = -dr / len;
    side.nr = dx / len;
    if (side.nr < 0.0) {
      side.nx = -side.nx;
      side.nr = -side.nr;
    }
    canal.strips.push_back(side);
  };
  if (curve.r0 > 0.0 && curve.elements.size() > 1 && !curve.elements[1].arc)
    band(curve.vertices[curve.elements[1].v0], curve.vertices[curve.elements[1].v1], -1.0);
  else if (curve.r0 > 0.0)
    canal.strips.push_back({curve.x0, 0.0, curve.x0, curve.r0, -1.0, 0.0});
  const std::size_t ne = curve.elements.size();
  if (curve.r1 > 0.0 && ne > 1 && !curve.elements[ne - 2].arc)
    band(curve.vertices[curve.elements[ne - 2].v1], curve.vertices[curve.elements[ne - 2].v0], 1.0);
  else if (curve.r1 > 0.0)
    canal.strips.push_back({curve.x1, 0.0, curve.x1, curve.r1, 1.0, 0.0});

  const double deviation = canalDeviation(profile, canal);
  canal.sideDeviation = deviation;
  if (deviation > tolerance) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the canal surface of this profile deviates %.3g m from it (corners are "
                  "rounded by any on-axis spheres), more than the tolerance %.3g m",
                  deviation, tolerance);
    throw std::invalid_argument(text);
  }
  return canal;
}

double canalDeviation(const RevolutionProfile& profile, const CanalSurface& canal) {
  const ProfileCurve curve = profileCurve(profile);
  const double zoneLo = curve.x0 + curve.r0, zoneHi = curve.x1 - curve.r1;
  auto counted = [&](double x) { return x >= zoneLo && x <= zoneHi; };
  const double length = curve.x1 - curve.x0;
  // From the profile to the canal: min over s of |P - (s, 0)| - rho(s), on a grid and then
  // golden-section refined around the best node (the function is 2-Lipschitz, and unimodal
  // near its minimum for these bodies).
  constexpr int kGrid = 512;
  auto gap = [&](double px, double pr, double s) {
    return std::hypot(px - s, pr) - canalRadius(canal, s).rho;
  };
  auto toCanal = [&](double px, double pr) {
    double bestS = canal.s0(), best = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= kGrid; ++i) {
      const double s = canal.s0() + (canal.s1() - canal.s0()) * i / kGrid;
      const double v = gap(px, pr, s);
      if (v < best) {
        best = v;
        bestS = s;
      }
    }
    const double h = (canal.s1() - canal.s0()) / kGrid;
    double lo = std::max(canal.s0(), bestS - h), hi = std::min(canal.s1(), bestS + h);
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int i = 0; i < 60; ++i) {
      const double m1 = hi - phi * (hi - lo), m2 = lo + phi * (hi - lo);
      if (gap(px, pr, m1) <= gap(px, pr, m2)) hi = m2; else lo = m1;
    }
    return std::max(0.0, std::min(best, gap(px, pr, 0.5 * (lo + hi))));
  };
  double deviation = 0.0;
  // About 4096 samples over the whole boundary, at least 8 per element.
  double perimeter = 0.0;
  for (const Element& el : curve.elements)
    perimeter += std::hypot(curve.vertices[el.v1].x - curve.vertices[el.v0].x,
                            curve.vertices[el.v1].r - curve.vertices[el.v0].r);
  for (const Element& el : curve.elements) {
    const Point2& p = curve.vertices[el.v0];
    const Point2& q = curve.vertices[el.v1];
    const int perElement = std::max(
        8, static_cast<int>(4096.0 * std::hypot(q.x - p.x, q.r - p.r) / perimeter));
    for (int i = 0; i <= perElement; ++i) {
      const double u = static_cast<double>(i) / perElement;
      double x, r;
      if (!el.arc) {
        x = p.x + u * (q.x - p.x);
        r = p.r + u * (q.r - p.r);
      } else {
        const double a0 = std::atan2(p.r - el.cr, p.x - el.cx);
        double a1 = std::atan2(q.r - el.cr, q.x - el.cx);
        if (a1 - a0 > M_PI) a1 -= 2 * M_PI;
        if (a0 - a1 > M_PI) a1 += 2 * M_PI;
        const double angle = a0 + u * (a1 - a0);
        x = el.cx + el.radius * std::cos(angle);
        r = el.cr + el.radius * std::sin(angle);
      }
      if (counted(x)) deviation = std::max(deviation, toCanal(x, r));
    }
  }
  // From the canal to the profile: the envelope point of the sphere at s, where the sphere
  // touches the envelope (x = s - rho rho', r = rho sqrt(1 - rho'^2)), and at a knot where rho'
  // drops, the arc of that one sphere between the two slopes (a rounded convex corner).
  int unusedLabel = 0;
  auto envelopeGap = [&](double s, double rho, double slope) {
    if (!(std::abs(slope) < 1.0) || rho <= 0.0) return;
    const double x = s - rho * slope, r = rho * std::sqrt(1.0 - slope * slope);
    if (counted(x)) deviation = std::max(deviation, distanceToCurve(curve, x, r, unusedLabel));
  };
  const int envelopeSamples = std::max(2048, static_cast<int>(4 * canal.pieceCount()));
  for (int i = 0; i <= envelopeSamples; ++i) {
    const double s = canal.s0() + (canal.s1() - canal.s0()) * i / envelopeSamples;
    const CanalRadius r = canalRadius(canal, s);
    envelopeGap(s, r.rho, r.slope);
  }
  for (int k = 1; k < canal.pieceCount(); ++k) {
    const double s = canal.knots[k];
    const CanalRadius left = evaluate(canal.pieces[k - 1], s);
    const CanalRadius right = evaluate(canal.pieces[k], s);
    if (!(left.slope > right.slope)) continue;  // a crease, not a rounded corner
    for (int i = 0; i <= 16; ++i)
      envelopeGap(s, right.rho, right.slope + (left.slope - right.slope) * i / 16.0);
  }
  (void)length;
  return deviation;
}

SphereChain canalChain(const CanalSurface& canal, int sphereCount) {
  if (sphereCount < 1) throw std::invalid_argument("sphere count must be positive");
  const double cell = (canal.s1() - canal.s0()) / sphereCount;
  std::vector<ChainSphere> spheres;
  for (int k = 0; k < sphereCount; ++k) {
    const double s = canal.s0() + (k + 0.5) * cell;
    const double rho = canalRadius(canal, s).rho;
    if (rho > 0.0) spheres.push_back({s, rho});
  }
  if (spheres.empty()) throw std::invalid_argument("canal admits no sphere");
  return makeSphereChain(std::move(spheres));
}

BoundingCylinder canalBoundingCylinder(const CanalSurface& canal) {
  // s - rho(s) never decreases and s + rho(s) never decreases... (|rho'| <= 1: rho is a
  // distance), so the extent is [s0 - rho(s0), s1 + rho(s1)].
  const double lo = canal.s0() - canalRadius(canal, canal.s0()).rho;
  const double hi = canal.s1() + canalRadius(canal, canal.s1()).rho;
  const double grow = 1.0 + tolerance::kBoundingInflation;
  BoundingCylinder cylinder;
  cylinder.centerBody = Vec3(0.5 * (lo + hi), 0.0, 0.0);
  cylinder.axisBody = Vec3::UnitX();
  cylinder.length = (hi - lo) * grow;
  // A flat end's disc may be wider than any sphere (a cone's base).
  cylinder.radius = std::max({canal.maxRadius, canal.flatStartRadius, canal.flatEndRadius}) * grow;
  return cylinder;
}

BoundingSphere canalBoundingSphere(const CanalSurface& canal) {
  // About the middle c of the axial extent: max over s of |s - c| + rho(s). On a piece,
  // +-(s - c) + rho has slope +-1 + rho', of one sign as |rho'| < 1 inside square-root
  // pieces and linear pieces are monotone: the maximum is at a knot or at c.
  const BoundingCylinder cylinder = canalBoundingCylinder(canal);
  const double c = cylinder.centerBody.x();
  double radius = 0.0;
  for (double s : canal.knots) radius = std::max(radius, std::abs(s - c) + canalRadius(canal, s).rho);
  if (c > canal.s0() && c < canal.s1()) radius = std::max(radius, canalRadius(canal, c).rho);
  radius = std::max({radius, std::hypot(canal.s0() - c, canal.flatStartRadius),
                     std::hypot(canal.s1() - c, canal.flatEndRadius)});
  BoundingSphere sphere;
  sphere.centerBody = Vec3(c, 0.0, 0.0);
  sphere.radius = radius * (1.0 + tolerance::kBoundingInflation);
  return sphere;
}

std::optional<ElementContact> canalContact(const CanalPlacement& a, const CanalPlacement& b) {
  return familyContact(familyOf(a), familyOf(b));
}

std::optional<ElementContact> canalChainContact(const CanalPlacement& canal,
                                                const ChainPlacement& chain, bool canalIsA) {
  const Family canalFamily = familyOf(canal);
  const SphereChain& spheres = *chain.chain;
  Vec3 pointSum = Vec3::Zero(), normalSum = Vec3::Zero(), deepestNormal = Vec3::UnitZ();
  double deepest = -1.0;
  int count = 0;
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
    if (!c) continue;
    pointSum += c->pointFromB;
    normalSum += c->normal;
    if (c->depth > deepest) {
      deepest = c->depth;
      deepestNormal = c->normal;
    }
    ++count;
  }
  if (count == 0) return std::nullopt;
  ElementContact contact;
  contact.pointFromB = pointSum / count;
  contact.point = (canalIsA ? chain.origin : canal.origin) + contact.pointFromB;
  const double length = normalSum.norm();
  contact.normal = length > 1e-9 * count ? Vec3(normalSum / length) : deepestNormal;
  contact.depth = deepest;
  contact.touchingPairs = count;
  return contact;
}

}  // namespace scatter
