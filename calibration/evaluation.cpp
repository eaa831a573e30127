#include "calibration/evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <tuple>

namespace st::calibration {

SorterConversion::SorterConversion(std::vector<double> share) : m_share(std::move(share)) {
  for (std::size_t b = 1; b < m_share.size(); ++b)
    if (!(m_share[b] > 0.0 && m_share[b] <= 1.0))
      throw std::invalid_argument("sorter conversion: same-class shares in (0, 1]");
}

SorterConversion SorterConversion::table_6_6(const SorterBoxes& boxes) {
  std::vector<double> s(boxes.size(), 1.0);
  auto set = [&](double lo, double hi, double v) {
    if (auto b = boxes.find(lo, hi)) s[*b] = v;
  };
  set(10e-3, 16e-3, 0.369);
  set(16e-3, 25e-3, 0.548);
  set(25e-3, 40e-3, 0.89);
  return SorterConversion(s);
}

Eigen::VectorXd SorterConversion::to_sorter(const Eigen::VectorXd& sieve) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(sieve.size());
  for (Eigen::Index b = sieve.size() - 1; b >= 1; --b) {
    const double s = share(static_cast<std::size_t>(b));
    out(b) += s * sieve(b);
    out(b - 1) += sieve(b) - s * sieve(b);
  }
  out(0) += sieve(0);
  return out;
}

Eigen::VectorXd SorterConversion::to_sieve(const Eigen::VectorXd& sorter) const {
  Eigen::VectorXd rest = sorter;
  Eigen::VectorXd out = Eigen::VectorXd::Zero(sorter.size());
  for (Eigen::Index b = sorter.size() - 1; b >= 1; --b) {
    const double s = share(static_cast<std::size_t>(b));
    // sieve mass x of box b put s x into b and (1 - s) x into b - 1
    const double x = rest(b) / s;
    out(b) = x;
    rest(b - 1) -= x - rest(b);
  }
  out(0) = rest(0);
  return out;
}

Eigen::MatrixXd SorterConversion::matrix(Eigen::Index n) const {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index b = 0; b < n; ++b) m.col(b) = to_sorter(Eigen::VectorXd::Unit(n, b));
  return m;
}

namespace {
/// Lawson and Hanson's active-set algorithm for min |A x - y| subject to x >= 0 (Solving Least Squares
/// Problems, 1974, chapter 23); small dense problems.
Eigen::VectorXd nonnegative_least_squares(const Eigen::MatrixXd& a, const Eigen::VectorXd& y) {
  const Eigen::Index n = a.cols();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(static_cast<std::size_t>(n), false);
  const double tol = 1e-13 * std::max(1.0, a.cwiseAbs().maxCoeff() * y.cwiseAbs().sum());
  const auto solve_passive = [&] {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < n; ++j)
      if (passive[static_cast<std::size_t>(j)]) idx.push_back(j);
    Eigen::MatrixXd ap(a.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) ap.col(static_cast<Eigen::Index>(k)) = a.col(idx[k]);
    const Eigen::VectorXd zp = ap.colPivHouseholderQr().solve(y);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    for (std::size_t k = 0; k < idx.size(); ++k) z(idx[k]) = zp(static_cast<Eigen::Index>(k));
    return z;
  };
  for (int outer = 0; outer < 3 * n + 3; ++outer) {
    const Eigen::VectorXd w = a.transpose() * (y - a * x);
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && w(j) > tol && (best < 0 || w(j) > w(best))) best = j;
    if (best < 0) break;  // Kuhn-Tucker conditions hold
    passive[static_cast<std::size_t>(best)] = true;
    for (int inner = 0; inner < 3 * n + 3; ++inner) {
      const Eigen::VectorXd z = solve_passive();
      double alpha = 1.0;
      bool feasible = true;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && z(j) <= 0.0) {
          feasible = false;
          alpha = std::min(alpha, x(j) / (x(j) - z(j)));
        }
      if (feasible) {
        x = z;
        break;
      }
      x += alpha * (z - x);
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && x(j) <= tol) {
          passive[static_cast<std::size_t>(j)] = false;
          x(j) = 0.0;
        }
    }
  }
  return x;
}
}  // namespace

Eigen::VectorXd SorterConversion::to_sieve_nonnegative(const Eigen::VectorXd& sorter) const {
  const Eigen::VectorXd exact = to_sieve(sorter);
  if (exact.minCoeff() >= 0.0) return exact;
  // the total as one more, heavily weighted, equation: the fit is the nearest among nonnegative sieve PSDs of
  // the same mass (the scaling below only removes the last round-off)
  const Eigen::Index n = sorter.size();
  const double weight = 1e4;
  Eigen::MatrixXd a(n + 1, n);
  a << matrix(n), Eigen::RowVectorXd::Constant(n, weight);
  Eigen::VectorXd y(n + 1);
  y << sorter, weight * sorter.sum();
  Eigen::VectorXd x = nonnegative_least_squares(a, y);
  const double total = sorter.sum(), sum = x.sum();
  if (sum > 0.0) x *= total / sum;
  return x;
}

double passing(const Eigen::VectorXd& psd, std::size_t mesh_box) {
  return psd.head(static_cast<Eigen::Index>(mesh_box + 1)).sum();
}

std::vector<std::size_t> Evaluation::fractions() const {
  std::vector<std::size_t> out;
  for (const auto& l : levels)
    if (l.used && std::find(out.begin(), out.end(), l.fraction) == out.end()) out.push_back(l.fraction);
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

BoxStats box_stats(std::vector<double> v) {
  BoxStats b;
  if (v.empty()) return b;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    const double pos = p * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  b.min = v.front();
  b.q1 = q(0.25);
  b.median = q(0.5);
  b.q3 = q(0.75);
  b.max = v.back();
  return b;
}

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

Evaluation evaluate(const ImpactSeries& series, const SorterBoxes& boxes, const EvaluationOptions& opt,
                    const SorterConversion& conversion) {
  Evaluation ev;
  ev.boxes = boxes;
  ev.options = opt;
  const auto nb = static_cast<Eigen::Index>(boxes.size());
  ev.shots.resize(series.shots.size());
  for (std::size_t i = 0; i < series.shots.size(); ++i) {
    const Shot& s = series.shots[i];
    ShotResult& r = ev.shots[i];
    if (s.m.size() != boxes.size()) throw std::invalid_argument("evaluate: shot with the wrong number of boxes");
    r.id = s.id;
    const double total = std::accumulate(s.m.begin(), s.m.end(), 0.0);
    r.deviation = (total - s.m0) / s.m0;
    r.valid = std::abs(r.deviation) < opt.validity_tolerance;
    r.e_cs = 0.5 * s.v * s.v;
    double coarse = 0.0;
    for (std::size_t b = 1; b < s.m.size(); ++b) coarse += s.m[b];
    r.fines = std::max(0.0, s.m0 - coarse);  // eq. 6.4: box 1 is only a check
    r.rel_fines = r.fines / s.m0;
    r.lost_fines = (r.fines - s.m[0]) / s.m0;
    Eigen::VectorXd psd(nb);
    psd(0) = r.fines;
    for (Eigen::Index b = 1; b < nb; ++b) psd(b) = s.m[static_cast<std::size_t>(b)];
    psd /= psd.sum();
    // eq. 6.7 on the data as sorted: with the 1D sorter the next finer box counts as the own class
    const auto j = static_cast<Eigen::Index>(s.fraction);
    const double kept = psd(j) + (opt.sorting == Sorting::one_d && j > 1 ? psd(j - 1) : 0.0);
    r.broken = kept < 1.0 - opt.broken_loss;
    r.psd = (opt.to_sieve && opt.sorting == Sorting::one_d) ? conversion.to_sieve(psd) : psd;
    if (r.valid)
      ++ev.n_valid;
    else
      ++ev.n_invalid;
  }
  // energy levels: per batch and fraction, by level label, pressure or velocity gaps
  std::map<std::tuple<std::string, std::size_t>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < series.shots.size(); ++i)
    groups[{series.shots[i].batch, series.shots[i].fraction}].push_back(i);
  for (auto& [gk, idx] : groups) {
    std::map<std::string, std::vector<std::size_t>> by_key;
    std::vector<std::string> order;
    const Shot& first = series.shots[idx.front()];
    if (first.level || first.pressure) {
      for (std::size_t i : idx) {
        const Shot& s = series.shots[i];
        const std::string key = s.level ? *s.level : fmt::format("{:g} bar", s.pressure.value_or(0.0) / 1e5);
        if (!by_key.count(key)) order.push_back(key);
        by_key[key].push_back(i);
      }
    } else {
      std::vector<std::size_t> sorted = idx;
      std::sort(sorted.begin(), sorted.end(), [&](std::size_t a, std::size_t b) { return series.shots[a].v < series.shots[b].v; });
      std::vector<std::size_t> cur;
      for (std::size_t k = 0; k < sorted.size(); ++k) {
        if (!cur.empty() && series.shots[sorted[k]].v - series.shots[sorted[k - 1]].v > opt.level_gap) {
          const std::string key = fmt::format("cluster {}", order.size() + 1);
          order.push_back(key);
          by_key[key] = cur;
          cur.clear();
        }
        cur.push_back(sorted[k]);
      }
      const std::string key = fmt::format("cluster {}", order.size() + 1);
      order.push_back(key);
      by_key[key] = cur;
    }
    for (const auto& key : order) {
      Level l;
      l.batch = std::get<0>(gk);
      l.fraction = std::get<1>(gk);
      l.key = key;
      for (std::size_t i : by_key[key]) {
        if (ev.shots[i].valid)
          l.shots.push_back(i);
        else
          ++l.n_invalid;
      }
      l.used = l.shots.size() >= std::max<std::size_t>(opt.min_shots, 1);
      std::vector<double> v, e, m0, rf, rfa;
      l.psd_mean = Eigen::VectorXd::Zero(nb);
      std::size_t broken = 0;
      for (std::size_t i : l.shots) {
        v.push_back(series.shots[i].v);
        e.push_back(ev.shots[i].e_cs);
        m0.push_back(series.shots[i].m0);
        rf.push_back(ev.shots[i].rel_fines);
        rfa.push_back(ev.shots[i].fines);
        l.psd_mean += ev.shots[i].psd;
        broken += ev.shots[i].broken ? 1 : 0;
      }
      if (!l.shots.empty()) {
        l.psd_mean /= static_cast<double>(l.shots.size());
        l.v_mean = mean_of(v);
        l.v_std = std_of(v);
        l.e_mean = mean_of(e);
        l.m0_mean = mean_of(m0);
        l.fines_mean = mean_of(rfa);
        l.rel_fines_mean = mean_of(rf);
        l.rel_fines_std = std_of(rf);
        l.rel_fines_box = box_stats(rf);
        l.p_broken = static_cast<double>(broken) / static_cast<double>(l.shots.size());
        const double x = boxes.upper(l.fraction);
        for (std::size_t mb = 0; mb < l.fraction; ++mb) {  // meshes at or below the fraction's lower edge
          l.tn_n.push_back(x / boxes.upper(mb));
          l.tn_mean.push_back(passing(l.psd_mean, mb));
        }
      }
      const std::size_t index = ev.levels.size();
      for (std::size_t i : by_key[key]) ev.shots[i].level = index;
      ev.levels.push_back(std::move(l));
    }
  }
  // levels sorted by batch, fraction and energy for reports
  std::vector<std::size_t> perm(ev.levels.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::sort(perm.begin(), perm.end(), [&](std::size_t a, std::size_t b) {
    const Level &x = ev.levels[a], &y = ev.levels[b];
    return std::tie(x.batch, x.fraction, x.e_mean) < std::tie(y.batch, y.fraction, y.e_mean);
  });
  std::vector<std::size_t> inverse(perm.size());
  std::vector<Level> sorted;
  for (std::size_t k = 0; k < perm.size(); ++k) {
    inverse[perm[k]] = k;
    sorted.push_back(std::move(ev.levels[perm[k]]));
  }
  ev.levels = std::move(sorted);
  for (auto& s : ev.shots) s.level = inverse[s.level];
  bool any = false;
  for (const auto& l : ev.levels) any |= l.used;
  if (!any)
    throw std::invalid_argument(fmt::format("{}: no energy level has {} valid shots ({} valid, {} invalid shots in {} levels); "
                                            "lower --min-shots or check --level-gap",
                                            series.file, opt.min_shots, ev.n_valid, ev.n_invalid, ev.levels.size()));
  return ev;
}

}  // namespace st::calibration
