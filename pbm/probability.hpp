#pragma once
/// Breakage probability of one particle at one impact, as registered strategies:
/// weibull (eq. 2.35 in energy form), lognormal (Tavares, eqs. 2.40-2.42), vogel_peukert (eq. 2.36).
#include <memory>

#include "core/registry.hpp"

namespace st::pbm {

class BreakageProbability {
 public:
  virtual ~BreakageProbability() = default;
  /// Probability [-] that a particle of passing size `x` [m] breaks (loses >= 10 % of its mass, eq. 6.7)
  /// at one impact of mass-specific energy `e_cs` [J/kg]; `e_min` [J/kg] is its breakage threshold.
  virtual double probability(double e_cs, double x, double e_min) const = 0;
};

using ProbabilityRegistry = core::Registry<BreakageProbability>;
/// The built-in probability models (constructed on first use).
const ProbabilityRegistry& probability_models();

}  // namespace st::pbm
