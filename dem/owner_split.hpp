#pragma once
// The particles' split among threads: contiguous shares of whole blocks, moved toward equal measured times.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace st::dem {

/// Which thread owns which particles for the costly loops: contiguous shares of the index range, made of
/// whole blocks.
///
/// The narrow phases (a share's pairs: those whose lower index it owns; its particles' wall contacts) and
/// the sums with the loads' reset run on the owner thread, so the contacts' jobs and histories and the
/// particles' loads stay in the cache of one core from step to step (a dynamic schedule hands them to
/// either core each step, and every line then moves). The shares follow the cost: after each step the cuts
/// move part of the way toward the points that would have given every thread the same time in the narrow
/// phases (the cost taken as uniform within each share), so a pile that gathers at one end of the index
/// range is still split evenly (window C: the first quarter of the particles holds half the contact work).
/// The cheap per-particle loops (half kicks, drift, rotation, poses, skin test) split the particles by
/// count instead: on the cost split they would wait for the longer share at every join (measured:
/// 168.5 s against 130.5 s for the whole run), and moving a particle's lines once per step costs less.
/// Which thread owns a particle never changes a result: each particle's sums have the same terms in the
/// same order on any share, and the step's global sums (dissipation, wall loads) are summed per block, a
/// split of the particles that depends only on their number.
class OwnerSplit {
 public:
  /// The blocks of n particles: at most 64 (their partial sums are added serially), each at least one particle.
  static std::size_t block_size(std::size_t n) { return std::max<std::size_t>(1, (n + 63) / 64); }

  /// `shares` equal shares (at least one); the cuts are kept when the count does not change.
  void set_shares(std::size_t shares) {
    shares = std::max<std::size_t>(1, shares);
    if (m_frac.size() == shares + 1) return;
    m_frac.resize(shares + 1);
    for (std::size_t t = 0; t <= shares; ++t) m_frac[t] = static_cast<double>(t) / static_cast<double>(shares);
    m_time.assign(shares, 0.0);
  }
  std::size_t shares() const { return m_frac.empty() ? 1 : m_frac.size() - 1; }

  /// The cuts for n particles: cut[t] .. cut[t + 1] is share t's index range, whole blocks (the last may be short).
  void cuts(std::size_t n, std::vector<std::size_t>& cut) const {
    const std::size_t s = shares(), b = block_size(n), nb = (n + b - 1) / b;
    cut.resize(s + 1);
    cut[0] = 0;
    for (std::size_t t = 1; t < s; ++t) {
      const auto blocks = static_cast<std::size_t>(std::llround(m_frac[t] * static_cast<double>(nb)));
      cut[t] = std::max(cut[t - 1], std::min(n, blocks * b));
    }
    cut[s] = n;
  }

  /// Books share t's time of this step [s] (each thread its own entry).
  void record(std::size_t t, double seconds) {
    if (t < m_time.size()) m_time[t] += seconds;
  }

  /// Moves the cuts a fifth of the way toward equal times from the times booked since the last call,
  /// then clears them. Nothing moves when too little was booked to tell (under a microsecond).
  void rebalance() {
    const std::size_t s = shares();
    if (s < 2) return;
    double total = 0.0;
    for (double x : m_time) total += x;
    if (!(total > 1e-6)) {
      std::fill(m_time.begin(), m_time.end(), 0.0);
      return;
    }
    // cost density per share (time per unit fraction); an empty share takes the mean density
    std::vector<double> density(s);
    for (std::size_t t = 0; t < s; ++t) {
      const double width = m_frac[t + 1] - m_frac[t];
      density[t] = width > 1e-12 ? m_time[t] / width : total;
    }
    std::vector<double> target(s + 1);
    target[0] = 0.0;
    target[s] = 1.0;
    std::size_t seg = 0;
    double before = 0.0;  // the cost of the shares left of segment seg
    for (std::size_t c = 1; c < s; ++c) {
      const double want = total * static_cast<double>(c) / static_cast<double>(s);
      while (seg + 1 < s && before + m_time[seg] < want) before += m_time[seg++];
      const double x = m_frac[seg] + (density[seg] > 0.0 ? (want - before) / density[seg] : 0.0);
      target[c] = std::clamp(x, m_frac[seg], m_frac[seg + 1] > m_frac[seg] ? m_frac[seg + 1] : 1.0);
    }
    for (std::size_t c = 1; c < s; ++c) m_frac[c] += 0.2 * (target[c] - m_frac[c]);
    for (std::size_t c = 1; c < s; ++c) m_frac[c] = std::clamp(m_frac[c], m_frac[c - 1], 1.0);
    std::fill(m_time.begin(), m_time.end(), 0.0);
  }

  /// The cuts as fractions of the index range (0 .. 1), shares + 1 of them [-].
  const std::vector<double>& fractions() const { return m_frac; }

 private:
  std::vector<double> m_frac{0.0, 1.0};  // cut t as a fraction of the index range [-]
  std::vector<double> m_time{0.0};       // per share: time booked since the last rebalance [s]
};

}  // namespace st::dem
