#include "pbm/degradation.hpp"

#include <algorithm>
#include <cmath>

#include "pbm/cvode.hpp"

namespace st::pbm {

DegradationKinetics::DegradationKinetics(const SizeClasses& c, const Material& mat, double intensity)
    : m_first_fines(c.first_fines()) {
  const auto& p = mat.continuous();
  const auto n = static_cast<Eigen::Index>(c.size());
  m_s0 = Eigen::VectorXd::Zero(n);
  for (std::size_t j = 0; j < c.n_coarse(); ++j)
    m_s0(static_cast<Eigen::Index>(j)) =
        intensity * p.rate * std::pow(c.passing_size(j) / p.reference_size, p.size_exponent);
  m_b = mat.continuous_daughters(c);
  m_t0 = p.log_time;
  m_cushion = p.cushioning;
  m_active = m_s0.maxCoeff() > 0.0;
}

void DegradationKinetics::rate(const double* m, double age, double* dmdt) const {
  const auto n = m_s0.size();
  double total = 0.0, fines = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    total += m[i];
    if (static_cast<std::size_t>(i) >= m_first_fines) fines += m[i];
  }
  const double wf = total > 0.0 ? fines / total : 0.0;
  const double factor = std::max(0.0, 1.0 - m_cushion * wf) / (1.0 + std::max(0.0, age) / m_t0);
  for (Eigen::Index i = 0; i < n; ++i) dmdt[i] = 0.0;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(m_first_fines); ++j) {
    const double loss = factor * m_s0(j) * std::max(0.0, m[j]);
    dmdt[j] -= loss;
    for (Eigen::Index i = j + 1; i < n; ++i) dmdt[i] += m_b(i, j) * loss;
  }
}

namespace {
class PlugFlow final : public OdeSystem {
 public:
  explicit PlugFlow(const DegradationKinetics& k) : m_k(k) {}
  std::size_t size() const override { return m_k.size(); }
  void rhs(double t, const double* y, double* ydot) override { m_k.rate(y, t, ydot); }

 private:
  const DegradationKinetics& m_k;
};
}  // namespace

double degrade_plug_flow(Stream& s, const SizeClasses& c, const DegradationKinetics& k, double tau,
                         std::size_t origin) {
  if (!k.active() || tau <= 0.0 || s.total() <= 0.0) return 0.0;
  PlugFlow system(k);
  CvodeOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-14 * std::max(1.0, s.total());
  const Eigen::VectorXd m0 = s.mass;
  Cvode cv(system, 0.0, m0, opt);
  cv.advance(tau);
  Eigen::VectorXd m = cv.state().cwiseMax(0.0);
  const auto nc = static_cast<Eigen::Index>(c.n_coarse());
  const auto nf = static_cast<Eigen::Index>(c.n_fines());
  // fines made in this unit (fines are not broken further, so every gain is new fines)
  Eigen::VectorXd made = (m.tail(nf) - m0.tail(nf)).cwiseMax(0.0);
  // project onto the mass invariant: the coarse classes carry the (tolerance-level) correction
  const double target_coarse = m0.sum() - m0.tail(nf).sum() - made.sum();
  const double coarse = m.head(nc).sum();
  double correction = 0.0;
  if (coarse > 0.0) {
    correction = target_coarse / coarse - 1.0;
    m.head(nc) *= target_coarse / coarse;
  }
  m.tail(nf) = m0.tail(nf) + made;
  s.mass = m;
  s.fines_origin.row(static_cast<Eigen::Index>(origin)) += made.transpose();
  return correction;
}

}  // namespace st::pbm
