#include "plant/tear.hpp"

#include <algorithm>
#include <cmath>

namespace st::plant {

namespace {
/// Direct substitution: the next sweep uses what this one produced. Converges like r^k for a recycle
/// fraction r.
class Substitution final : public TearMethod {
 public:
  void reset(std::size_t) override {}
  pbm::Stream next(std::size_t, const pbm::Stream&, const pbm::Stream& g) override { return g; }
};

/// Wegstein's method, bounded, component by component as flowsheet simulators apply it: with the secant
/// slope s = (g_k - g_{k-1}) / (x_k - x_{k-1}) of each size class's mass flow, x_{k+1} = q x_k + (1 - q) g_k,
/// q = s / (s - 1) clipped to [q_min, q_max]. For a linear recycle of fraction r (s = r) an unbounded q
/// converges in one step; the bounds keep it stable where s is noisy or the loop is non-linear. One q per
/// class applies to the class's mass and to all its attribution rows (projected back onto their constraints),
/// so attribution stays consistent; a class whose extrapolation would turn negative falls back to
/// substitution for that sweep.
class Wegstein final : public TearMethod {
 public:
  explicit Wegstein(const core::Params& p)
      : m_q_min(p.number("q_min")), m_q_max(p.number("q_max")), m_delay(static_cast<int>(p.integer("delay"))) {
    if (m_q_min > m_q_max) p.node("q_min").fail("q_min <= q_max");
  }
  void reset(std::size_t n_tears) override { m_hist.assign(n_tears, History{}); }
  pbm::Stream next(std::size_t tear, const pbm::Stream& x, const pbm::Stream& g) override {
    History& h = m_hist.at(tear);
    ++h.sweeps;
    pbm::Stream out = g;
    if (h.sweeps > m_delay && h.x.mass.size() == x.mass.size()) {
      const Eigen::Index nc = x.misplaced.cols();
      for (Eigen::Index i = 0; i < x.mass.size(); ++i) {
        const double dx = x.mass(i) - h.x.mass(i), dg = g.mass(i) - h.g.mass(i);
        if (!(std::abs(dx) > 1e-14 * std::max(1.0, std::abs(x.mass(i))))) continue;
        const double s = dg / dx;
        if (!std::isfinite(s) || s == 1.0) continue;
        const double q = std::clamp(s / (s - 1.0), m_q_min, m_q_max);
        const double m = q * x.mass(i) + (1.0 - q) * g.mass(i);
        if (!(m >= 0.0)) continue;
        out.mass(i) = m;
        // the class's origins extrapolated with the same q, then projected back onto the constraints (no
        // negative origin; fines origins sum to the class mass, marks at most to it): without the projection
        // the round-off of one sweep would be extrapolated again by every later one
        if (i < nc) {
          Eigen::VectorXd v = (q * x.misplaced.col(i) + (1.0 - q) * g.misplaced.col(i)).cwiseMax(0.0);
          if (v.sum() > m) v *= m / v.sum();
          out.misplaced.col(i) = v;
        } else {
          const Eigen::Index f = i - nc;
          Eigen::VectorXd v = (q * x.fines_origin.col(f) + (1.0 - q) * g.fines_origin.col(f)).cwiseMax(0.0);
          const double sum = v.sum();
          if (sum > 0.0) out.fines_origin.col(f) = v * (m / sum);
          else if (g.mass(i) > 0.0) out.fines_origin.col(f) = g.fines_origin.col(f) * (m / g.mass(i));
          else out.mass(i) = g.mass(i);  // nothing to carry the origins: substitution for this class
        }
      }
    }
    h.x = x;
    h.g = g;
    return out;
  }

 private:
  struct History {
    pbm::Stream x, g;  // the previous sweep's used and produced values
    int sweeps = 0;
  };
  double m_q_min, m_q_max;
  int m_delay;
  std::vector<History> m_hist;
};
}  // namespace

const TearRegistry& tear_methods() {
  static const TearRegistry registry = [] {
    TearRegistry r("tear-stream method", "method", "wegstein");
    r.add("wegstein",
          core::Schema("wegstein", "bounded Wegstein acceleration per size class (the default)")
              .number("q_min", "dimensionless", "", -50.0, -1000.0, 0.0,
                      "lower bound of q (acceleration: q extrapolates at most 1 - q times the last change)")
              .number("q_max", "dimensionless", "", 0.0, -1000.0, 0.99, "upper bound of q (above 0: damping)")
              .integer("delay", 2, 1, 1000, "sweeps of direct substitution before the first acceleration"),
          [](const core::Params& p, const core::ConfigNode&) { return std::make_unique<Wegstein>(p); });
    r.add("substitution", core::Schema("substitution", "direct substitution: the next sweep uses what this one produced"),
          [](const core::Params&, const core::ConfigNode&) { return std::make_unique<Substitution>(); });
    return r;
  }();
  return registry;
}

}  // namespace st::plant
