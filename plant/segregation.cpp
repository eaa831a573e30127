/// Segregation profiles, their CSV form and the built-in sources (see segregation.hpp).
#include "plant/segregation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace st::plant {

SegregationProfile::SegregationProfile(Eigen::MatrixXd discharge) : m_discharge(std::move(discharge)) {
  const Eigen::Index k = m_discharge.rows(), n = m_discharge.cols();
  if (k == 0 || n == 0) throw std::invalid_argument("a segregation profile needs at least one bin and one class");
  for (Eigen::Index b = 0; b < k; ++b) {
    if ((m_discharge.row(b).array() < 0.0).any()) throw std::invalid_argument(fmt::format("segregation profile: bin {} has a negative fraction", b + 1));
    if (std::abs(m_discharge.row(b).sum() - 1.0) > 1e-6)
      throw std::invalid_argument(fmt::format("segregation profile: bin {} sums to {:.9g}, not 1", b + 1, m_discharge.row(b).sum()));
  }
  // g = c / p per (bin, class): the discharge share over the charge share; absent classes (p = 0) keep 1
  const Eigen::VectorXd p = charge();
  m_relative.resize(k, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index b = 0; b < k; ++b) m_relative(b, i) = p(i) > 0.0 ? m_discharge(b, i) / p(i) : 1.0;
}

std::size_t SegregationProfile::bin_of(double phi) const {
  const double x = std::clamp(phi, 0.0, 1.0) * static_cast<double>(bins());
  return std::min(bins() - 1, static_cast<std::size_t>(std::floor(x)));
}

Eigen::VectorXd SegregationProfile::mobility(double phi, int bin) const {
  // the hazard rate of the piecewise-constant profile, exact: mu_i = g_i(phi) / (1 - G_i(phi)), with
  // 1 - G_i(phi) = (sum of g_i over the later bins + g_i(b) (b + 1 - K phi)) / K in bin b
  const Eigen::Index k = m_relative.rows(), n = m_relative.cols();
  const double x = std::clamp(phi, 0.0, 1.0) * static_cast<double>(k);
  const Eigen::Index b = bin >= 0 ? std::min<Eigen::Index>(k - 1, bin) : static_cast<Eigen::Index>(bin_of(phi));
  const double left = std::max(1e-9, static_cast<double>(b + 1) - x);  // of bin b, in bin widths
  Eigen::VectorXd mu(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double later = 0.0;
    for (Eigen::Index l = b + 1; l < k; ++l) later += m_relative(l, i);
    const double g = m_relative(b, i), remaining = (later + g * left) / static_cast<double>(k);
    mu(i) = remaining > 0.0 ? g / remaining : 0.0;
  }
  return mu;
}

Eigen::VectorXd SegregationProfile::discharge_mobility(double phi, int bin) const {
  // a switch to the holdup's mix at the moment the mobile classes are exhausted (a bunker filled while it
  // discharges holds another mix than the profile's charge) would be a jump in the right-hand side, which
  // stopped CVODE on a profile with a bin of only coarse particles; a uniform profile stays the well-mixed
  // holdup exactly
  constexpr double kFloor = 1e-3;
  const double mixed = kFloor / std::max(1e-9, 1.0 - std::clamp(phi, 0.0, 1.0));
  return (mobility(phi, bin).array() + mixed).matrix();
}

Eigen::VectorXd SegregationProfile::discharge_from(const Eigen::VectorXd& holdup, double phi, int bin) const {
  Eigen::VectorXd w = discharge_mobility(phi, bin).cwiseProduct(holdup);
  const double s = w.sum();
  if (s > 0.0) return w / s;
  // every class left has zero mobility here (the profile's own charge is exhausted): the holdup's mix
  const double h = holdup.sum();
  return h > 0.0 ? Eigen::VectorXd(holdup / h) : Eigen::VectorXd(Eigen::VectorXd::Zero(holdup.size()));
}

std::pair<double, double> SegregationProfile::share_range(std::size_t first, std::size_t last) const {
  double lo = 1.0, hi = 0.0;
  for (Eigen::Index b = 0; b < m_discharge.rows(); ++b) {
    const double s = m_discharge.row(b).segment(static_cast<Eigen::Index>(first), static_cast<Eigen::Index>(last - first + 1)).sum();
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return {lo, hi};
}

std::string SegregationProfile::csv(const pbm::SizeClasses& classes) const {
  std::string s = "# discharge PSD of a charged bunker (mass fraction per class in %), one row per equal bin of the discharged\n"
                  "# fraction, first discharged first; the first column is the discharged fraction at the bin's end in %\n";
  s += "discharged_pct";
  for (std::size_t i = 0; i < classes.size(); ++i) s += fmt::format(",{:g} mm", classes.upper(i) * 1e3);
  s += "\n";
  for (Eigen::Index b = 0; b < m_discharge.rows(); ++b) {
    s += fmt::format("{:.6g}", 100.0 * static_cast<double>(b + 1) / static_cast<double>(m_discharge.rows()));
    for (Eigen::Index i = 0; i < m_discharge.cols(); ++i) s += fmt::format(",{:.9g}", 100.0 * m_discharge(b, i));
    s += "\n";
  }
  return s;
}

SegregationProfile read_segregation_csv(const std::string& path, const core::ConfigNode& where, std::size_t n) {
  std::ifstream in(path);
  if (!in) where.fail("a readable segregation profile (CSV)", "'" + path + "' (cannot open)");
  std::vector<std::vector<double>> rows;
  std::vector<int> row_lines;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    char* end = nullptr;
    std::strtod(cells.empty() ? "" : cells[0].c_str(), &end);
    if (!header_seen && rows.empty() && !cells.empty() && end == cells[0].c_str()) {  // a header row
      header_seen = true;
      if (cells.size() != n + 1)
        throw core::ConfigError({path, line_no, 1}, "", fmt::format("{} columns (discharged fraction, then {} classes)", n + 1, n),
                                fmt::format("{}", cells.size()));
      continue;
    }
    if (cells.size() != n + 1)
      throw core::ConfigError({path, line_no, 1}, "", fmt::format("{} columns (discharged fraction, then {} classes)", n + 1, n),
                              fmt::format("{}", cells.size()));
    std::vector<double> v;
    int column = 1;
    for (const std::string& c : cells) {
      const double x = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || c.find_first_not_of(" \t\r", static_cast<std::size_t>(end - c.c_str())) != std::string::npos || !std::isfinite(x))
        throw core::ConfigError({path, line_no, column}, "", "a number", "'" + c + "'");
      if (x < 0.0) throw core::ConfigError({path, line_no, column}, "", "a fraction >= 0", fmt::format("{}", x));
      v.push_back(x);
      column += static_cast<int>(c.size()) + 1;
    }
    rows.push_back(std::move(v));
    row_lines.push_back(line_no);
  }
  if (rows.empty()) throw core::ConfigError({path, std::max(1, line_no), 1}, "", "at least one row of discharge fractions", "none");
  Eigen::MatrixXd d(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(n));
  const double k = static_cast<double>(rows.size());
  for (std::size_t b = 0; b < rows.size(); ++b) {
    // the first column: the discharged fraction at the bin's end, equal bins in %
    const double expected = 100.0 * static_cast<double>(b + 1) / k;
    if (std::abs(rows[b][0] - expected) > 1e-3 * 100.0 / k)
      throw core::ConfigError({path, row_lines[b], 1}, "", fmt::format("equal bins: {:.6g} % discharged at the end of row {}", expected, b + 1),
                              fmt::format("{:g}", rows[b][0]));
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += rows[b][i + 1];
    if (!(s > 0.0)) throw core::ConfigError({path, row_lines[b], 1}, "", "a row with mass in some class", "all zero");
    for (std::size_t i = 0; i < n; ++i) d(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(i)) = rows[b][i + 1] / s;
  }
  return SegregationProfile(std::move(d));
}

namespace {
class MixedSource final : public SegregationSource {
 public:
  const SegregationProfile& profile(const SegregationSpec&) override { return m_none; }
  std::vector<std::pair<std::string, std::string>> details(const SegregationSpec&) const override {
    return {{"segregation", "none: the holdup is well mixed"}};
  }

 private:
  SegregationProfile m_none;
};

class FileSource final : public SegregationSource {
 public:
  FileSource(const core::Params& p, const SegregationSpec& x)
      : m_file(core::resolve_path(x.flowsheet, p.text("file"))),
        m_profile(read_segregation_csv(m_file, p.node("file"), x.classes->size())) {}
  const SegregationProfile& profile(const SegregationSpec&) override { return m_profile; }
  std::vector<std::pair<std::string, std::string>> details(const SegregationSpec&) const override {
    return {{"segregation", fmt::format("discharge profile from {} ({} bins)", m_file, m_profile.bins())}};
  }

 private:
  std::string m_file;
  SegregationProfile m_profile;
};
}  // namespace

SegregationSourceRegistry& segregation_sources() {
  static SegregationSourceRegistry registry = [] {
    SegregationSourceRegistry r("segregation source", "source", "mixed");
    r.add("mixed", core::Schema("mixed", "no segregation: the holdup is well mixed"),
          [](const core::Params&, const core::ConfigNode&, const SegregationSpec&) { return std::make_unique<MixedSource>(); });
    r.add("file",
          core::Schema("file", "a discharge profile from a CSV file: one row per equal bin of the discharged fraction, the discharge's "
                               "mass fraction per class (what the dem source writes)")
              .text("file", std::nullopt, "the CSV file (relative to the flowsheet)"),
          [](const core::Params& p, const core::ConfigNode&, const SegregationSpec& x) { return std::make_unique<FileSource>(p, x); });
    return r;
  }();
  return registry;
}

}  // namespace st::plant
