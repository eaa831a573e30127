#include "calibration/fit.hpp"

#include "pbm/replacement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace st::calibration {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

double cost_of(const Eigen::VectorXd& r) {
  if (!r.allFinite()) return inf;
  return r.squaredNorm();
}

Eigen::VectorXd clamp_to(const Eigen::VectorXd& p, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  return p.cwiseMax(lo).cwiseMin(hi);
}

/// exp(a) * erfc(b) without overflow for large b.
double exp_erfc(double a, double b) {
  if (b < 5.0) return std::exp(a) * std::erfc(b);
  const double b2 = b * b;
  return std::exp(a - b2) / (b * std::sqrt(M_PI)) * (1.0 - 1.0 / (2.0 * b2) + 3.0 / (4.0 * b2 * b2));
}
}  // namespace

LeastSquaresResult least_squares(const Residuals& residuals, const std::vector<Eigen::VectorXd>& starts,
                                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int max_iterations) {
  LeastSquaresResult best;
  best.rss = inf;
  const Eigen::Index n = lower.size();
  for (const Eigen::VectorXd& start : starts) {
    if (start.size() != n) throw std::invalid_argument("least_squares: start of the wrong size");
    Eigen::VectorXd p = clamp_to(start, lower, upper);
    Eigen::VectorXd r = residuals(p);
    double cost = cost_of(r);
    if (!std::isfinite(cost)) continue;
    double lambda = 1e-3;
    bool converged = false;
    int it = 0;
    for (; it < max_iterations && !converged; ++it) {
      // forward-difference Jacobian, stepping inwards at an upper bound
      Eigen::MatrixXd jac(r.size(), n);
      for (Eigen::Index k = 0; k < n; ++k) {
        if (lower(k) == upper(k)) {
          jac.col(k).setZero();
          continue;
        }
        double h = 1e-7 * std::max(std::abs(p(k)), 1e-6);
        if (p(k) + h > upper(k)) h = -h;
        Eigen::VectorXd q = p;
        q(k) += h;
        Eigen::VectorXd rq = residuals(q);
        jac.col(k) = rq.allFinite() ? Eigen::VectorXd((rq - r) / h) : Eigen::VectorXd::Zero(r.size());
      }
      const Eigen::MatrixXd a = jac.transpose() * jac;
      const Eigen::VectorXd g = jac.transpose() * r;
      bool accepted = false;
      while (!accepted) {
        Eigen::MatrixXd m = a;
        for (Eigen::Index k = 0; k < n; ++k) m(k, k) += lambda * std::max(a(k, k), 1e-12) + 1e-300;
        const Eigen::VectorXd step = m.ldlt().solve(-g);
        const Eigen::VectorXd pn = clamp_to(p + step, lower, upper);
        const Eigen::VectorXd rn = residuals(pn);
        const double cn = cost_of(rn);
        if (cn < cost) {
          const double dc = cost - cn;
          const double dp = (pn - p).norm() / (p.norm() + 1e-12);
          p = pn;
          r = rn;
          cost = cn;
          lambda = std::max(lambda / 3.0, 1e-12);
          accepted = true;
          if (dc <= 1e-14 * (cost + 1e-300) || dp < 1e-12) converged = true;
        } else {
          lambda *= 4.0;
          if (lambda > 1e14) {
            converged = true;  // no descent direction left: a (bounded) minimum
            break;
          }
        }
      }
      if (cost == 0.0) converged = true;
    }
    if (cost < best.rss) {
      best.params = p;
      best.rss = cost;
      best.iterations = it;
      best.converged = converged;
    }
  }
  if (!std::isfinite(best.rss)) throw std::runtime_error("least_squares: no start gave finite residuals");
  // standard errors from the Jacobian at the optimum, over the parameters that are free there
  const Eigen::VectorXd r = residuals(best.params);
  std::vector<Eigen::Index> active;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double p = best.params(k), span = std::max(std::abs(p), 1e-9) * 1e-6;
    if (lower(k) < upper(k) && p - lower(k) > span && upper(k) - p > span) active.push_back(k);
  }
  best.std_errors = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  const auto na = static_cast<Eigen::Index>(active.size());
  if (na > 0 && r.size() > na) {
    Eigen::MatrixXd jac(r.size(), na);
    for (Eigen::Index a = 0; a < na; ++a) {
      const Eigen::Index k = active[static_cast<std::size_t>(a)];
      const double h = 1e-6 * std::max(std::abs(best.params(k)), 1e-6);
      Eigen::VectorXd q = best.params, w = best.params;
      q(k) += h;
      w(k) -= h;
      jac.col(a) = (residuals(q) - residuals(w)) / (2.0 * h);
    }
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(jtj);
    const double smax = svd.singularValues()(0);
    if (smax > 0.0 && svd.singularValues()(na - 1) > 1e-13 * smax && jac.allFinite()) {
      const Eigen::MatrixXd cov = jtj.inverse() * (best.rss / static_cast<double>(r.size() - na));
      for (Eigen::Index a = 0; a < na; ++a) best.std_errors(active[static_cast<std::size_t>(a)]) = std::sqrt(cov(a, a));
    }
  }
  return best;
}

double r_squared(const std::vector<double>& y, const std::vector<double>& f) {
  if (y.size() != f.size() || y.empty()) return 0.0;
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double ss_res = 0.0, ss_tot = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    ss_res += (y[i] - f[i]) * (y[i] - f[i]);
    ss_tot += (y[i] - mean) * (y[i] - mean);
  }
  if (ss_tot <= 0.0) return ss_res <= 1e-300 ? 1.0 : 0.0;
  return 1.0 - ss_res / ss_tot;
}

double CurveFit::value(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return values[k];
  throw std::out_of_range("fit '" + model + "' has no parameter '" + name + "'");
}

double limited_growth(double e, double a, double b) { return a * (1.0 - std::exp(-b * e)); }

double logistic_curve(double e, double e0, double e_inf, double e_t, double p) {
  if (e <= 0.0) return e0;
  return (e0 - e_inf) / (1.0 + std::pow(e / e_t, p)) + e_inf;
}

double emg_peak(double e, double area, double xc, double w, double t0) {
  const double z = (w / t0 - (e - xc) / w) / std::sqrt(2.0);
  return area / (2.0 * t0) * exp_erfc(w * w / (2.0 * t0 * t0) - (e - xc) / t0, z);
}

int active_set_qp(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, const Eigen::MatrixXd& c, const Eigen::VectorXd& d,
                  const std::vector<std::pair<Eigen::Index, double>>& fixed, Eigen::VectorXd& z) {
  const Eigen::Index n = h.rows();
  std::vector<int> state(static_cast<std::size_t>(n), 0);  // 0 free, 1 at bound zero, 2 pinned
  for (const auto& [i, v] : fixed) {
    state[static_cast<std::size_t>(i)] = 2;
    z(i) = v;
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (state[static_cast<std::size_t>(i)] == 0 && z(i) <= 0.0) {
      z(i) = 0.0;
      state[static_cast<std::size_t>(i)] = 1;
    }
  const double tol = 1e-12 * (1.0 + h.diagonal().cwiseAbs().maxCoeff());
  for (int it = 1; it <= 1000; ++it) {
    std::vector<Eigen::Index> f;
    for (Eigen::Index i = 0; i < n; ++i)
      if (state[static_cast<std::size_t>(i)] == 0) f.push_back(i);
    const auto nf = static_cast<Eigen::Index>(f.size());
    const Eigen::Index m = c.rows();
    // KKT system on the free variables: [H_FF C_F'; C_F 0] [z_F; nu] = [g_F - H_FX z_X; d - C_X z_X]
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nf + m, nf + m);
    Eigen::VectorXd rhs(nf + m);
    Eigen::VectorXd zx = z;
    for (Eigen::Index a : f) zx(a) = 0.0;
    const Eigen::VectorXd hzx = h * zx, czx = c * zx;
    for (Eigen::Index a = 0; a < nf; ++a) {
      for (Eigen::Index b = 0; b < nf; ++b) kkt(a, b) = h(f[static_cast<std::size_t>(a)], f[static_cast<std::size_t>(b)]);
      for (Eigen::Index r = 0; r < m; ++r) {
        kkt(a, nf + r) = c(r, f[static_cast<std::size_t>(a)]);
        kkt(nf + r, a) = c(r, f[static_cast<std::size_t>(a)]);
      }
      rhs(a) = g(f[static_cast<std::size_t>(a)]) - hzx(f[static_cast<std::size_t>(a)]);
    }
    for (Eigen::Index r = 0; r < m; ++r) rhs(nf + r) = d(r) - czx(r);
    const Eigen::VectorXd sol = kkt.completeOrthogonalDecomposition().solve(rhs);
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
    for (Eigen::Index a = 0; a < nf; ++a) step(f[static_cast<std::size_t>(a)]) = sol(a) - z(f[static_cast<std::size_t>(a)]);
    if (step.norm() > 1e-13 * (1.0 + z.norm())) {
      double alpha = 1.0;
      Eigen::Index block = -1;
      for (Eigen::Index a : f)
        if (step(a) < 0.0) {
          const double t = -z(a) / step(a);
          if (t < alpha) {
            alpha = t;
            block = a;
          }
        }
      z += alpha * step;
      if (block >= 0) {
        z(block) = 0.0;
        state[static_cast<std::size_t>(block)] = 1;
      }
      continue;
    }
    // stationary on the working set: multipliers of the active bounds
    const Eigen::VectorXd nu = sol.tail(m);
    const Eigen::VectorXd mu = h * z - g + c.transpose() * nu;
    Eigen::Index worst = -1;
    double most = -tol;
    for (Eigen::Index i = 0; i < n; ++i)
      if (state[static_cast<std::size_t>(i)] == 1 && mu(i) < most) {
        most = mu(i);
        worst = i;
      }
    if (worst < 0) return it;
    state[static_cast<std::size_t>(worst)] = 0;
  }
  throw std::runtime_error("active_set_qp: no convergence in 1000 iterations");
}

Eigen::VectorXd PiecewiseFit::at(double e) const { return pbm::interpolate_rows(knots, values, e); }

PiecewiseFit piecewise_linear_simplex_fit(const std::vector<double>& knots, const std::vector<double>& energy,
                                          const Eigen::MatrixXd& y,
                                          const std::vector<std::pair<std::size_t, Eigen::VectorXd>>& pinned_rows) {
  const auto nj = static_cast<Eigen::Index>(knots.size());
  const Eigen::Index nk = y.cols();
  const auto ni = static_cast<Eigen::Index>(energy.size());
  if (nj < 1 || nk < 1 || y.rows() != ni) throw std::invalid_argument("piecewise fit: inconsistent sizes");
  for (Eigen::Index j = 1; j < nj; ++j)
    if (!(knots[static_cast<std::size_t>(j)] > knots[static_cast<std::size_t>(j - 1)]))
      throw std::invalid_argument("piecewise fit: knots must increase strictly");
  // hat-function weights of every observation on the knots
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(ni, nj);
  for (Eigen::Index i = 0; i < ni; ++i) {
    const double e = energy[static_cast<std::size_t>(i)];
    if (nj == 1 || e <= knots.front()) {
      a(i, 0) = 1.0;
    } else if (e >= knots.back()) {
      a(i, nj - 1) = 1.0;
    } else {
      Eigen::Index k = 1;
      while (knots[static_cast<std::size_t>(k)] < e) ++k;
      const double w = (e - knots[static_cast<std::size_t>(k - 1)]) /
                       (knots[static_cast<std::size_t>(k)] - knots[static_cast<std::size_t>(k - 1)]);
      a(i, k - 1) = 1.0 - w;
      a(i, k) = w;
    }
  }
  // variables z = [V(:,0); V(:,1); ...] (column-major: class k occupies block k)
  const Eigen::Index n = nj * nk;
  const Eigen::MatrixXd ata = a.transpose() * a;
  const double ridge = 1e-12 * (1.0 + ata.diagonal().maxCoeff());
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g(n);
  for (Eigen::Index k = 0; k < nk; ++k) {
    h.block(k * nj, k * nj, nj, nj) = ata + ridge * Eigen::MatrixXd::Identity(nj, nj);
    g.segment(k * nj, nj) = a.transpose() * y.col(k) + ridge * Eigen::VectorXd::Constant(nj, 1.0 / static_cast<double>(nk));
  }
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(nj, n);
  for (Eigen::Index j = 0; j < nj; ++j)
    for (Eigen::Index k = 0; k < nk; ++k) c(j, k * nj + j) = 1.0;
  const Eigen::VectorXd d = Eigen::VectorXd::Ones(nj);
  std::vector<std::pair<Eigen::Index, double>> fixed;
  for (const auto& [row, v] : pinned_rows) {
    if (static_cast<Eigen::Index>(row) >= nj || v.size() != nk || std::abs(v.sum() - 1.0) > 1e-12 || v.minCoeff() < 0.0)
      throw std::invalid_argument("piecewise fit: a pinned row must be a knot row of non-negative values summing to 1");
    for (Eigen::Index k = 0; k < nk; ++k) fixed.emplace_back(k * nj + static_cast<Eigen::Index>(row), v(k));
  }
  Eigen::VectorXd z = Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(nk));  // feasible start
  PiecewiseFit out;
  out.iterations = active_set_qp(h, g, c, d, fixed, z);
  out.knots = knots;
  out.values.resize(nj, nk);
  for (Eigen::Index k = 0; k < nk; ++k) out.values.col(k) = z.segment(k * nj, nj).cwiseMax(0.0);
  for (Eigen::Index j = 0; j < nj; ++j) out.values.row(j) /= out.values.row(j).sum();  // round-off only
  out.rss = (a * out.values - y).squaredNorm();
  return out;
}

}  // namespace st::calibration
