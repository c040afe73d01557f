// Summaries of per-case errors for the accuracy report: medians, percentiles, and the
// convergence order as the least-squares slope of log(error) against log(parameter).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "bench/accuracy_errors.h"

namespace scatter::accuracy {

// Linear interpolation between order statistics; NaN for an empty set.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (pos - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

struct ErrorSummary {
  int cases = 0;
  double found = 0.0;  // fraction of cases where the model reports a contact
  // Point, normal and depth over the found cases; impulse, velocity and rate over all (a miss
  // counts as a 100% error).
  double pointMedian = 0, pointP95 = 0, normalMedian = 0, normalP95 = 0, normalMax = 0;
  double depthMedian = 0;
  double impulseMedian = 0, impulseP95 = 0, impulseMax = 0;
  double velocityMedian = 0, velocityP95 = 0, rateMedian = 0, rateP95 = 0;
};

inline ErrorSummary summarise(const std::vector<CaseErrors>& errors) {
  std::vector<double> point, normal, depth, impulse, velocity, rate;
  int found = 0;
  for (const CaseErrors& e : errors) {
    if (e.found) {
      ++found;
      point.push_back(e.point), normal.push_back(e.normalDeg), depth.push_back(e.depth);
    }
    impulse.push_back(e.impulse), velocity.push_back(e.velocity), rate.push_back(e.rate);
  }
  ErrorSummary s;
  s.cases = static_cast<int>(errors.size());
  s.found = errors.empty() ? 0.0 : static_cast<double>(found) / static_cast<double>(errors.size());
  s.pointMedian = quantile(point, 0.5), s.pointP95 = quantile(point, 0.95);
  s.normalMedian = quantile(normal, 0.5), s.normalP95 = quantile(normal, 0.95);
  s.normalMax = quantile(normal, 1.0);
  s.depthMedian = quantile(depth, 0.5);
  s.impulseMedian = quantile(impulse, 0.5), s.impulseP95 = quantile(impulse, 0.95);
  s.impulseMax = quantile(impulse, 1.0);
  s.velocityMedian = quantile(velocity, 0.5), s.velocityP95 = quantile(velocity, 0.95);
  s.rateMedian = quantile(rate, 0.5), s.rateP95 = quantile(rate, 0.95);
  return s;
}

// Order p of err ~ C parameter^-p (or ~ C tolerance^p when `increasing`): the least-squares
// slope of log err on log parameter over the pairs with a finite, positive error. NaN with
// fewer than two.
inline double convergenceOrder(const std::vector<double>& parameter, const std::vector<double>& error,
                               bool increasing = false) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < parameter.size(); ++i)
    if (std::isfinite(error[i]) && error[i] > 0.0)
      x.push_back(std::log(parameter[i])), y.push_back(std::log(error[i]));
  if (x.size() < 2) return std::nan("");
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(x.size()), my /= static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  const double slope = sxy / sxx;
  return increasing ? slope : -slope;
}

}  // namespace scatter::accuracy
