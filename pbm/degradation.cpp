#include "pbm/degradation.hpp"

#include <unsupported/Eigen/MatrixFunctions>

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

double DegradationKinetics::factor(const double* m, double age) const {
  double total = 0.0, fines = 0.0;
  for (Eigen::Index i = 0; i < m_s0.size(); ++i) {
    total += m[i];
    if (static_cast<std::size_t>(i) >= m_first_fines) fines += m[i];
  }
  const double wf = total > 0.0 ? fines / total : 0.0;
  return std::max(0.0, 1.0 - m_cushion * wf) / (1.0 + std::max(0.0, age) / m_t0);
}

Eigen::MatrixXd DegradationKinetics::generator() const {
  Eigen::MatrixXd k = m_b * m_s0.asDiagonal();
  k.diagonal() = -m_s0;
  return k;
}

void DegradationKinetics::rate(const double* m, double age, double* dmdt) const {
  const auto n = m_s0.size();
  const double factor = this->factor(m, age);
  for (Eigen::Index i = 0; i < n; ++i) dmdt[i] = 0.0;
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(m_first_fines); ++j) {
    const double loss = factor * m_s0(j) * std::max(0.0, m[j]);
    dmdt[j] -= loss;
    for (Eigen::Index i = j + 1; i < n; ++i) dmdt[i] += m_b(i, j) * loss;
  }
}

void DegradationKinetics::add_coarse_part_rate(const double* p, double factor, double* dpdt) const {
  const auto nc = static_cast<Eigen::Index>(m_first_fines);
  for (Eigen::Index j = 0; j < nc; ++j) {
    const double loss = factor * m_s0(j) * std::max(0.0, p[j]);
    dpdt[j] -= loss;
    for (Eigen::Index i = j + 1; i < nc; ++i) dpdt[i] += m_b(i, j) * loss;
  }
}

namespace {
class PlugFlow final : public OdeSystem {
 public:
  PlugFlow(const DegradationKinetics& k, bool with_exposure) : m_k(k), m_exposure(with_exposure) {}
  /// class masses, then (optionally) the exposure integral
  std::size_t size() const override { return m_k.size() + (m_exposure ? 1 : 0); }
  void rhs(double t, const double* y, double* ydot) override {
    m_k.rate(y, t, ydot);
    if (m_exposure) ydot[m_k.size()] = m_k.factor(y, t);
  }

 private:
  const DegradationKinetics& m_k;
  bool m_exposure;
};
}  // namespace

double degrade_plug_flow(Stream& s, const SizeClasses& c, const DegradationKinetics& k, double tau,
                         std::size_t origin, double* exposure) {
  if (exposure) *exposure = 0.0;
  if (!k.active() || tau <= 0.0 || s.total() <= 0.0) return 0.0;
  // the exposure is needed to carry the misplaced coarse mass through the same operator
  const bool marks = s.misplaced.size() > 0 && s.misplaced.cwiseAbs().maxCoeff() > 0.0;
  PlugFlow system(k, exposure != nullptr || marks);
  CvodeOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-14 * std::max(1.0, s.total());
  const Eigen::VectorXd m0 = s.mass;
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(system.size()));
  y0.head(m0.size()) = m0;
  Cvode cv(system, 0.0, y0, opt);
  cv.advance(tau);
  const Eigen::VectorXd y = cv.state();
  const double exposed = system.size() > k.size() ? y(m0.size()) : 0.0;
  if (exposure) *exposure = exposed;
  Eigen::VectorXd m = y.head(m0.size()).cwiseMax(0.0);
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
  if (marks) {
    // marked and unmarked coarse mass through the same operator; each class's marks then take their share
    // of the integrated class mass, so marks never exceed it
    const Eigen::MatrixXd op = plug_flow_operator(k, exposed).matrix().topLeftCorner(nc, nc);
    const Eigen::VectorXd unmarked0 = m0.head(nc) - s.misplaced.colwise().sum().transpose();
    const Eigen::MatrixXd marks = s.misplaced * op.transpose();
    const Eigen::VectorXd all = op * unmarked0.cwiseMax(0.0) + marks.colwise().sum().transpose();
    for (Eigen::Index i = 0; i < nc; ++i)
      s.misplaced.col(i) = all(i) > 0.0 ? Eigen::VectorXd(marks.col(i) * (m(i) / all(i))) : Eigen::VectorXd::Zero(marks.rows());
  }
  return correction;
}

BreakageMatrix plug_flow_operator(const DegradationKinetics& k, double exposure) {
  if (!k.active() || exposure <= 0.0) return BreakageMatrix::identity(k.size());
  const Eigen::MatrixXd a = exposure * k.generator();
  return BreakageMatrix(a.exp(), 1e-10);
}

}  // namespace st::pbm
