#include "pbm/probability.hpp"

#include <cmath>
#include <limits>

namespace st::pbm {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

/// P = 1 - exp(-((E - E_min) / E_c(x))^m), E_c(x) = E_c,ref (x / x_ref)^(-s): the weakest-link form of
/// eq. 2.35 with the load written as specific energy above the threshold; larger particles break more
/// easily (s > 0, section 2.4.4).
class Weibull final : public BreakageProbability {
 public:
  explicit Weibull(const core::Params& p)
      : m_e_char(p.number("characteristic_energy")), m_shape(p.number("shape")),
        m_x_ref(p.number("reference_size")), m_size_exponent(p.number("size_exponent")) {}
  double probability(double e, double x, double e_min) const override {
    const double de = e - e_min;
    if (de <= 0.0) return 0.0;
    const double ec = m_e_char * std::pow(x / m_x_ref, -m_size_exponent);
    return 1.0 - std::exp(-std::pow(de / ec, m_shape));
  }

 private:
  double m_e_char, m_shape, m_x_ref, m_size_exponent;
};

/// Tavares: P = 1/2 [1 + erf((ln E* - ln E50) / sqrt(2 sigma^2))], E* = E_max E / (E_max - E) (eq. 2.40, 2.41),
/// E50 = E_inf [1 + (d0 / x)^phi] (eq. 2.42 with k_p/k_s folded into E_inf). E is the energy above the threshold.
class Lognormal final : public BreakageProbability {
 public:
  explicit Lognormal(const core::Params& p)
      : m_e_inf(p.number("e_inf")), m_d0(p.number("d0")), m_phi(p.number("phi")), m_sigma(p.number("sigma")),
        m_e_max(p.number("e_max")) {}
  double probability(double e, double x, double e_min) const override {
    const double de = e - e_min;
    if (de <= 0.0) return 0.0;
    if (de >= m_e_max) return 1.0;
    const double e_star = m_e_max * de / (m_e_max - de);
    const double e50 = m_e_inf * (1.0 + std::pow(m_d0 / x, m_phi));
    return 0.5 * (1.0 + std::erf((std::log(e_star) - std::log(e50)) / (std::sqrt(2.0) * m_sigma)));
  }

 private:
  double m_e_inf, m_d0, m_phi, m_sigma, m_e_max;
};

/// Vogel and Peukert: P = 1 - exp(-f_mat x k (E - E_min)) (eq. 2.36) with k = 1 per event
/// (repeated events compose as matrix powers).
class VogelPeukert final : public BreakageProbability {
 public:
  explicit VogelPeukert(const core::Params& p) : m_fmat(p.number("f_mat")) {}
  double probability(double e, double x, double e_min) const override {
    const double de = e - e_min;
    if (de <= 0.0) return 0.0;
    return 1.0 - std::exp(-m_fmat * x * de);
  }

 private:
  double m_fmat;
};
}  // namespace

const ProbabilityRegistry& probability_models() {
  static const ProbabilityRegistry registry = [] {
    ProbabilityRegistry r("breakage probability model");
    r.add("weibull",
          core::Schema("weibull", "P = 1 - exp(-((E - E_min)/E_c(x))^m), E_c(x) = E_c,ref (x/x_ref)^-s (eq. 2.35)")
              .number("characteristic_energy", "specific_energy", "J/kg", 60.0, 1e-6, inf,
                      "E_c,ref: energy above threshold giving P = 63 % at the reference size")
              .number("shape", "dimensionless", "", 1.2, 0.05, 20.0, "Weibull shape parameter m")
              .number("reference_size", "length", "mm", 40.0, 1e-3, 1e4, "x_ref: passing size of E_c,ref")
              .number("size_exponent", "dimensionless", "", 1.0, -5.0, 5.0,
                      "s: how fast E_c falls with size (larger particles break more easily)"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<Weibull>(p); });
    r.add("lognormal",
          core::Schema("lognormal", "Tavares lognormal fracture-energy distribution (eqs. 2.40-2.42)")
              .number("e_inf", "specific_energy", "J/kg", 20.0, 1e-6, inf, "residual specific fracture energy E_inf")
              .number("d0", "length", "mm", 30.0, 1e-3, 1e4, "characteristic microstructure size d_p,0")
              .number("phi", "dimensionless", "", 1.0, 0.0, 10.0, "size exponent phi of eq. 2.42")
              .number("sigma", "dimensionless", "", 1.2, 0.01, 10.0, "geometric standard deviation sigma_E")
              .number("e_max", "specific_energy", "J/kg", 2000.0, 1e-3, inf,
                      "E_max: energy above which every particle breaks (eq. 2.41)"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<Lognormal>(p); });
    r.add("vogel_peukert",
          core::Schema("vogel_peukert", "P = 1 - exp(-f_mat x k (E - E_min)) (eq. 2.36)")
              .number("f_mat", "breakage_parameter", "kg/J/m", 0.6, 1e-9, inf, "material parameter f_mat"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<VogelPeukert>(p); });
    return r;
  }();
  return registry;
}

}  // namespace st::pbm
