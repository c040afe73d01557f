// Every tolerance of the geometry and the collision model, in one place, each with its reason.
// All are relative: they scale with the sizes or speeds of the pair at hand.
#pragma once

namespace scatter::tolerance {

// Bounding spheres and cylinders are inflated by this fraction of their size so that the
// rounding of the pose transform and of the prefilter arithmetic (a few ulps of the body's
// length) can never make a prefilter reject a pair whose element test would touch. The
// prefilters of model.md section 1 are conservative only in exact arithmetic without it.
inline constexpr double kBoundingInflation = 1e-12;

// Below this fraction of the summed radii, the line of centres of a sphere pair is treated
// as undefined (coincident centres, model.md section 2): R/|R| would carry no digits.
inline constexpr double kCoincidentCenters = 1e-12;

// Below this sin^2 of the angle between two axes, the canal surface's axis solve treats them as
// parallel: 1e-24 is an angle of 1e-12 rad, where the projected segment is shorter than
// rounding of the perpendicular offset. (The orientation test needs no such threshold: it
// compares model.md [6a]-[6b] in squared form, with no division by L(n').)
inline constexpr double kParallelAxesSin2 = 1e-24;

// A pair approaches when S [36] exceeds this fraction of its velocity scale (the sum of the
// contact-point speeds of both bodies). Below it S is rounding noise left by an impulse with
// CR = 0, and acting on it would only repeat sweeps of the resolution loop.
inline constexpr double kApproachSpeed = 1e-12;

}  // namespace scatter::tolerance
