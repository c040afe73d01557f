#include "geometry/canal_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/canal_pieces.h"
#include "geometry/tolerances.h"

namespace scatter {
namespace {

using canal_detail::evaluate;
using canal_detail::pieceIndex;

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
// 10 fitTol off their chord (else the segments are as good)? kTooFlat: they fit a circle
// but do not bulge enough yet: a finely sampled arc starts so, and the caller extends the
// run instead of giving up on it (a 1 nm-chord ogive was kept as 2790 segments).
enum class ArcFit { kNo, kTooFlat, kYes };

ArcFit fitsArc(const std::vector<ProfilePoint>& p, int i, int j, double fitTol, Element& out) {
  const int m = (i + j) / 2;
  double cx, cr, radius;
  if (!circleThrough({p[i].x, p[i].r}, {p[m].x, p[m].r}, {p[j].x, p[j].r}, cx, cr, radius))
    return ArcFit::kNo;  // collinear: a straight run, whose segments are exact
  const double chord = std::hypot(p[j].x - p[i].x, p[j].r - p[i].r);
  if (!(chord < 2.0 * radius)) return ArcFit::kNo;
  const double sagitta = radius - std::sqrt(radius * radius - 0.25 * chord * chord);
  const bool bulges = sagitta > 10.0 * fitTol;
  double turnSign = 0.0;
  for (int k = i; k <= j; ++k) {
    if (std::abs(std::hypot(p[k].x - cx, p[k].r - cr) - radius) > fitTol) return ArcFit::kNo;
    if (k < j) {
      const double t = cross(p[k].x - cx, p[k].r - cr, p[k + 1].x - cx, p[k + 1].r - cr);
      if (!(std::abs(t) > 0.0) || t * turnSign < 0.0) return ArcFit::kNo;
      turnSign = t;
    }
  }
  // Less than a half turn: the chord's ends on opposite sides of the centre would say more.
  const double ends = (p[i].x - cx) * (p[j].x - cx) + (p[i].r - cr) * (p[j].r - cr);
  if (!(ends > -radius * radius + 1e-9 * radius * radius) && chord > 1.9 * radius)
    return ArcFit::kNo;
  if (!bulges) return ArcFit::kTooFlat;
  out.arc = true;
  out.cx = cx;
  out.cr = cr;
  out.radius = radius;
  return ArcFit::kYes;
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
      const ArcFit fit = fitsArc(p, i, j, fitTol, trial);
      if (fit == ArcFit::kNo) break;
      if (fit == ArcFit::kTooFlat) continue;
      best = j;
      arc = trial;
    }
    if (best > 0) {
      arc.v0 = index[i];
      arc.v1 = index[best];
      curve.elements.push_back(arc);
      i = best;
    } else {
      if (index[i] != index[i + 1]) {
        // A segment that continues the previous one in the same direction (collinear to
        // rounding: a densely sampled cone or cylinder) extends it: one piece instead of
        // thousands, and the flat end's side band (built along the segment next to the rim)
        // covers the side it should, not one sample's length of it.
        Element* previous = curve.elements.empty() ? nullptr : &curve.elements.back();
        if (previous && !previous->arc && previous->v1 == index[i]) {
          const Point2& a = curve.vertices[previous->v0];
          const Point2& b = curve.vertices[previous->v1];
          const Point2& c = curve.vertices[index[i + 1]];
          const double ux = b.x - a.x, ur = b.r - a.r, wx = c.x - b.x, wr = c.r - b.r;
          const double along = ux * wx + ur * wr;
          const double lengths = std::hypot(ux, ur) * std::hypot(wx, wr);
          if (along > 0.0 && std::abs(cross(ux, ur, wx, wr)) <= 1e-12 * lengths) {
            previous->v1 = index[i + 1];
            ++i;
            continue;
          }
        }
        curve.elements.push_back({index[i], index[i + 1]});
      }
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
    const double dx = next.x - rim.x, dr = next.r - rim.r;
    if (dx * outwardX >= 0.0) {  // a step, or not towards the body
      canal.strips.push_back(face);
      return;
    }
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
    face.sideNx = side.nx;
    face.sideNr = side.nr;
    canal.strips.push_back(face);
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

}  // namespace scatter
