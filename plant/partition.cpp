#include "plant/partition.hpp"

#include <cmath>
#include <limits>

namespace st::plant {

namespace {
/// Whiten's partition curve with bypass of fines to the oversize:
///   E(d) = bypass + (1 - bypass) (exp(a x) - 1) / (exp(a x) + exp(a) - 2),  x = d / d50,  d50 = r * aperture.
class Whiten final : public PartitionCurve {
 public:
  explicit Whiten(const core::Params& p)
      : m_alpha(p.number("sharpness")), m_bypass(p.number("bypass")), m_ratio(p.number("d50_ratio")) {}
  double to_oversize(double d, double aperture) const override {
    const double x = d / (m_ratio * aperture);
    const double ea = std::exp(m_alpha);
    double e;
    if (m_alpha * x > 600.0) e = 1.0;
    else {
      const double eax = std::exp(m_alpha * x);
      e = (eax - 1.0) / (eax + ea - 2.0);
    }
    return m_bypass + (1.0 - m_bypass) * e;
  }

 private:
  double m_alpha, m_bypass, m_ratio;
};

/// An ideal screen: everything coarser than the aperture to the oversize.
class Sharp final : public PartitionCurve {
 public:
  explicit Sharp(const core::Params&) {}
  double to_oversize(double d, double aperture) const override { return d >= aperture ? 1.0 : 0.0; }
};
}  // namespace

const PartitionRegistry& partition_curves() {
  static const PartitionRegistry registry = [] {
    PartitionRegistry r("screen partition curve", "partition", "whiten");
    r.add("whiten",
          core::Schema("whiten", "Whiten curve E(d) = b + (1-b)(e^(a x)-1)/(e^(a x)+e^a-2), x = d/d50")
              .number("sharpness", "dimensionless", "", 6.0, 0.1, 100.0, "a: sharpness of separation")
              .number("bypass", "fraction", "", 0.03, 0.0, 1.0, "b: fraction of fines misplaced to the oversize")
              .number("d50_ratio", "dimensionless", "", 0.9, 0.1, 2.0, "d50 / aperture (square meshes pass below their size)"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<Whiten>(p); });
    r.add("sharp", core::Schema("sharp", "ideal cut at the aperture"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<Sharp>(p); });
    return r;
  }();
  return registry;
}

}  // namespace st::plant
