#include "pbm/breakage_function.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pbm/special.hpp"

namespace st::pbm {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
}

double BreakageFunction::relative_fines(const SizeClasses& classes, std::size_t parent, double e_cs,
                                        double e_min) const {
  const Eigen::VectorXd c = column(classes, parent, e_cs, e_min);
  const auto nf = static_cast<Eigen::Index>(classes.n_fines());
  return c.tail(nf).sum();
}

double BreakageFunction::breakage_probability(const SizeClasses& classes, std::size_t parent, double e_cs,
                                              double e_min) const {
  if (classes.is_fines(parent)) return 0.0;
  const Eigen::VectorXd c = column(classes, parent, e_cs, e_min);
  const double coarse = 1.0 - c.tail(static_cast<Eigen::Index>(classes.n_fines())).sum();
  return coarse > 0.0 ? std::clamp(1.0 - c(static_cast<Eigen::Index>(parent)) / coarse, 0.0, 1.0) : 1.0;
}

Eigen::VectorXd BreakageFunction::broken_progeny(const SizeClasses& classes, std::size_t parent, double e_cs,
                                                 double e_min) const {
  const auto n = static_cast<Eigen::Index>(classes.size());
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
  const auto j = static_cast<Eigen::Index>(parent);
  const auto ff = static_cast<Eigen::Index>(classes.first_fines());
  if (j >= ff) return out;
  const Eigen::VectorXd c = column(classes, parent, e_cs, e_min);
  double below = 0.0;
  for (Eigen::Index i = j + 1; i < ff; ++i) below += c(i);
  if (below <= 0.0) {
    out(j < ff - 1 ? j + 1 : j) = 1.0;
    return out;
  }
  for (Eigen::Index i = j + 1; i < ff; ++i) out(i) = c(i) / below;
  return out;
}

void spread_gaudin_schuhmann(const SizeClasses& classes, std::size_t first, std::size_t last, double d_top,
                             double d_bottom, double q, double mass, Eigen::VectorXd& column) {
  if (mass == 0.0) return;
  auto cum = [&](double d) { return d <= 0.0 ? 0.0 : std::pow(std::min(d, d_top) / d_top, q); };
  const double c_bottom = cum(d_bottom);
  const double span = 1.0 - c_bottom;
  if (span <= 0.0 || first == last) {
    column(static_cast<Eigen::Index>(first)) += mass;
    return;
  }
  double placed = 0.0;
  for (std::size_t i = first; i <= last; ++i) {
    const double hi = (i == first) ? d_top : classes.upper(i);
    const double lo = (i == last) ? d_bottom : classes.lower(i);
    const double share = (cum(hi) - cum(lo)) / span;
    const double m = (i == last) ? mass - placed : mass * share;  // exact total
    column(static_cast<Eigen::Index>(i)) += m;
    placed += m;
  }
}

double logistic_fines(double scaled_energy, double e0, double e_inf, double e_t, double p) {
  if (scaled_energy <= 0.0) return e0;
  return (e0 - e_inf) / (1.0 + std::pow(scaled_energy / e_t, p)) + e_inf;
}

namespace {

/// Distributes fines mass over the fines classes by (d / cut)^q.
void place_fines(const SizeClasses& c, double q, double mass, Eigen::VectorXd& col) {
  spread_gaudin_schuhmann(c, c.first_fines(), c.size() - 1, c.fines_cut(), 0.0, q, mass, col);
}

class LogisticFines final : public BreakageFunction {
 public:
  LogisticFines(const core::Params& p, const core::ConfigNode& node)
      : m_e0(p.number("initial_fines")), m_e_inf(p.number("final_fines")), m_e_t(p.number("turning_point")),
        m_p(p.number("power")), m_q(p.number("progeny_exponent")), m_qf(p.number("fines_exponent")) {
    if (m_e0 > m_e_inf) p.node("initial_fines").fail("initial_fines <= final_fines");
    m_probability = probability_models().create(node.child("probability"), {});
  }

  Eigen::VectorXd column(const SizeClasses& c, std::size_t j, double e, double e_min) const override {
    Eigen::VectorXd col = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.size()));
    if (c.is_fines(j)) {
      col(static_cast<Eigen::Index>(j)) = 1.0;
      return col;
    }
    const double x = c.passing_size(j);
    const double de = std::max(0.0, e - e_min);
    const double rf = std::clamp(logistic_fines(de / (x * x), m_e0, m_e_inf, m_e_t, m_p), 0.0, 1.0);
    const double pb = std::clamp(m_probability->probability(e, x, e_min), 0.0, 1.0);
    const double coarse = 1.0 - rf;
    col(static_cast<Eigen::Index>(j)) += (1.0 - pb) * coarse;
    spread_gaudin_schuhmann(c, j, c.first_fines() - 1, x, c.fines_cut(), m_q, pb * coarse, col);
    place_fines(c, m_qf, rf, col);
    return col;
  }

  double breakage_probability(const SizeClasses& c, std::size_t j, double e, double e_min) const override {
    if (c.is_fines(j)) return 0.0;
    return std::clamp(m_probability->probability(e, c.passing_size(j), e_min), 0.0, 1.0);
  }

  Eigen::VectorXd broken_progeny(const SizeClasses& c, std::size_t j, double, double) const override {
    Eigen::VectorXd col = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.size()));
    if (c.is_fines(j)) return col;
    spread_gaudin_schuhmann(c, j, c.first_fines() - 1, c.passing_size(j), c.fines_cut(), m_q, 1.0, col);
    return col;
  }

 private:
  double m_e0, m_e_inf, m_e_t, m_p, m_q, m_qf;
  std::unique_ptr<BreakageProbability> m_probability;
};

class TnBeta final : public BreakageFunction {
 public:
  TnBeta(const core::Params& p, const core::ConfigNode&)
      : m_max(p.number("t10_max")), m_fmat(p.number("f_mat")), m_qf(p.number("fines_exponent")),
        m_n(p.number_list("n")), m_alpha(p.number_list("alpha")), m_beta(p.number_list("beta")) {
    if (m_n.size() < 1 || m_n.size() != m_alpha.size() || m_n.size() != m_beta.size())
      p.node("n").fail("lists n, alpha and beta of the same non-zero length");
    for (std::size_t i = 1; i < m_n.size(); ++i)
      if (!(m_n[i] > m_n[i - 1])) p.node("n").fail("n values in increasing order");
    for (std::size_t i = 0; i < m_n.size(); ++i)
      if (!(m_n[i] > 1.0) || !(m_alpha[i] > 0.0) || !(m_beta[i] > 0.0))
        p.node("n").fail("n > 1 and alpha, beta > 0 in every row");
  }

  /// t_n [-] for a t10 [-] (eq. 2.39), alpha and beta interpolated linearly in ln n.
  double tn(double t10, double n) const {
    if (n <= 1.0) return 1.0;
    double a, b;
    const double ln = std::log(n);
    if (n <= m_n.front()) {
      a = m_alpha.front();
      b = m_beta.front();
    } else if (n >= m_n.back()) {
      a = m_alpha.back();
      b = m_beta.back();
    } else {
      std::size_t k = 1;
      while (m_n[k] < n) ++k;
      const double w = (ln - std::log(m_n[k - 1])) / (std::log(m_n[k]) - std::log(m_n[k - 1]));
      a = m_alpha[k - 1] + w * (m_alpha[k] - m_alpha[k - 1]);
      b = m_beta[k - 1] + w * (m_beta[k] - m_beta[k - 1]);
    }
    return incomplete_beta(t10, a, b);
  }

  Eigen::VectorXd column(const SizeClasses& c, std::size_t j, double e, double e_min) const override {
    const auto n = static_cast<Eigen::Index>(c.size());
    Eigen::VectorXd col = Eigen::VectorXd::Zero(n);
    if (c.is_fines(j)) {
      col(static_cast<Eigen::Index>(j)) = 1.0;
      return col;
    }
    const double x = c.passing_size(j);
    const double de = std::max(0.0, e - e_min);
    const double t10 = m_max * (1.0 - std::exp(-m_fmat * x * de));  // eq. 2.38, k = 1
    // cumulative passing below the lower edge of each class from the parent down to the cut
    double prev = 1.0;  // passing the parent's upper edge
    for (std::size_t i = j; i < c.first_fines(); ++i) {
      const double below = std::min(prev, tn(t10, x / c.lower(i)));
      col(static_cast<Eigen::Index>(i)) = prev - below;
      prev = below;
    }
    place_fines(c, m_qf, prev, col);
    return col;
  }

 private:
  double m_max, m_fmat, m_qf;
  std::vector<double> m_n, m_alpha, m_beta;
};

}  // namespace

const BreakageFunctionRegistry& breakage_functions() {
  static const BreakageFunctionRegistry registry = [] {
    BreakageFunctionRegistry r("breakage function");
    r.add("logistic_fines",
          core::Schema("logistic_fines",
                       "relative fines from the logistic curve over E_cs/x^2 (eq. 6.6), probability model, "
                       "Gaudin-Schuhmann progeny of broken particles")
              .number("initial_fines", "fraction", "", 0.0, 0.0, 1.0, "E_0 of eq. 6.6: relative fines at zero energy")
              .number("final_fines", "fraction", "", 0.6, 0.0, 1.0, "E_inf of eq. 6.6: relative fines at infinite energy")
              .number("turning_point", "scaled_energy", "J/kg/mm2", 0.5, 1e-9, inf,
                      "E_t of eq. 6.6 on the size-scaled energy E_cs/x^2 (x = passing size)")
              .number("power", "dimensionless", "", 1.0, 0.05, 10.0, "p of eq. 6.6")
              .number("progeny_exponent", "dimensionless", "", 1.0, 0.05, 10.0,
                      "q of the Gaudin-Schuhmann progeny (d/x)^q of broken particles")
              .number("fines_exponent", "dimensionless", "", 0.7, 0.05, 10.0,
                      "q of the size distribution (d/cut)^q within the return fines")
              .node("probability", true, "breakage probability model (a map with 'model')"),
          [](const core::Params& p, const core::ConfigNode& n) { return std::make_unique<LogisticFines>(p, n); });
    r.add("tn_beta",
          core::Schema("tn_beta", "t10 = M (1 - exp(-f_mat x (E - E_min))) (eq. 2.38), t_n by incomplete beta (eq. 2.39)")
              .number("t10_max", "fraction", "", 0.5, 1e-6, 1.0, "M: maximum t10")
              .number("f_mat", "breakage_parameter", "kg/J/m", 0.5, 0.0, inf, "f_mat of eq. 2.38")
              .number_list("n", "dimensionless", "", true, 1.0, inf, "n values of the t_n family (> 1, increasing)")
              .number_list("alpha", "dimensionless", "", true, 0.0, inf, "alpha_n of eq. 2.39, one per n")
              .number_list("beta", "dimensionless", "", true, 0.0, inf, "beta_n of eq. 2.39, one per n")
              .number("fines_exponent", "dimensionless", "", 0.7, 0.05, 10.0,
                      "q of the size distribution (d/cut)^q within the return fines"),
          [](const core::Params& p, const core::ConfigNode& n) { return std::make_unique<TnBeta>(p, n); });
    return r;
  }();
  return registry;
}

}  // namespace st::pbm
