#include "pbm/replacement.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "core/schema.hpp"

namespace st::pbm {

ReplacementTable::ReplacementTable(double parent_lower, double parent_upper, std::vector<double> class_upper,
                                   std::vector<double> energy, Eigen::MatrixXd probability)
    : m_parent_lower(parent_lower), m_parent_upper(parent_upper), m_class_upper(std::move(class_upper)),
      m_energy(std::move(energy)), m_probability(std::move(probability)) {
  if (!(parent_upper > parent_lower) || parent_lower < 0.0)
    throw std::invalid_argument("fraction: lower edge >= 0 and below the upper edge");
  if (m_class_upper.empty()) throw std::invalid_argument("classes: at least one resulting class");
  if (std::abs(m_class_upper.front() - parent_upper) > 1e-9 * parent_upper)
    throw std::invalid_argument(fmt::format("classes: the first (coarsest) class is the parent's own, upper edge {:g} mm",
                                            parent_upper * 1e3));
  for (std::size_t k = 1; k < m_class_upper.size(); ++k)
    if (!(m_class_upper[k] < m_class_upper[k - 1]) || !(m_class_upper[k] > 0.0))
      throw std::invalid_argument("classes: upper edges strictly decreasing and positive");
  if (m_energy.empty()) throw std::invalid_argument("energy: at least one knot");
  for (std::size_t k = 0; k < m_energy.size(); ++k)
    if (!(m_energy[k] >= 0.0) || (k > 0 && !(m_energy[k] > m_energy[k - 1])))
      throw std::invalid_argument("energy: knots >= 0 and strictly increasing");
  if (m_probability.rows() != static_cast<Eigen::Index>(m_energy.size()) ||
      m_probability.cols() != static_cast<Eigen::Index>(m_class_upper.size()))
    throw std::invalid_argument(fmt::format("probability: {} rows (one per knot) of {} values (one per class)",
                                            m_energy.size(), m_class_upper.size()));
  for (Eigen::Index r = 0; r < m_probability.rows(); ++r) {
    for (Eigen::Index c = 0; c < m_probability.cols(); ++c)
      if (!(m_probability(r, c) >= 0.0) || !std::isfinite(m_probability(r, c)))
        throw std::invalid_argument(fmt::format("probability: row {} has a negative or non-finite value", r + 1));
    const double s = m_probability.row(r).sum();
    if (std::abs(s - 1.0) > 1e-6)
      throw std::invalid_argument(fmt::format("probability: row {} sums to {:.9g}, not 1", r + 1, s));
    m_probability.row(r) /= s;
  }
}

ReplacementTable ReplacementTable::from_node(const core::ConfigNode& node) {
  static const core::Schema schema =
      core::Schema("replacement_probabilities entry", "replacement probabilities of one parent fraction (Figure 10.3)")
          .number_list("fraction", "length", "mm", true, 0.0, 1e4, "lower and upper edge of the parent fraction")
          .number_list("classes", "length", "mm", true, 1e-3, 1e4, "upper edges of the resulting classes, coarsest first")
          .number_list("energy", "specific_energy", "J/kg", true, 0.0, 1e9, "knots of the piecewise-linear table")
          .node("probability", true, "one row per knot: one probability per class, summing to one");
  const core::Params p = core::read_params(node, schema);
  const auto& fr = p.number_list("fraction");
  if (fr.size() != 2) p.node("fraction").fail("two edges [lower, upper]");
  const core::ConfigNode rows = p.node("probability");
  rows.require_list("a list of rows, one per energy knot");
  const auto& energy = p.number_list("energy");
  const auto& classes = p.number_list("classes");
  if (rows.size() != energy.size()) rows.fail(fmt::format("{} rows (one per energy knot)", energy.size()),
                                              fmt::format("{} rows", rows.size()));
  Eigen::MatrixXd m(static_cast<Eigen::Index>(energy.size()), static_cast<Eigen::Index>(classes.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const core::ConfigNode row = rows.at(r);
    row.require_list("a list of probabilities, one per class");
    if (row.size() != classes.size())
      row.fail(fmt::format("{} probabilities (one per class)", classes.size()), fmt::format("{}", row.size()));
    for (std::size_t c = 0; c < classes.size(); ++c)
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = core::read_quantity(row.at(c), "fraction", "");
    const double s = m.row(static_cast<Eigen::Index>(r)).sum();
    if (std::abs(s - 1.0) > 1e-6) row.fail("probabilities summing to 1", fmt::format("a sum of {:.9g}", s));
    for (std::size_t c = 0; c < classes.size(); ++c)
      if (m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) < 0.0) row.at(c).fail("a probability >= 0");
  }
  try {
    return ReplacementTable(fr[0], fr[1], classes, energy, m);
  } catch (const std::invalid_argument& e) {
    node.fail(e.what(), "an inconsistent table");
  }
}

Eigen::VectorXd interpolate_rows(const std::vector<double>& knots, const Eigen::MatrixXd& values, double x) {
  const std::size_t n = knots.size();
  if (x <= knots.front()) return values.row(0).transpose();
  if (x >= knots.back()) return values.row(static_cast<Eigen::Index>(n - 1)).transpose();
  std::size_t k = 1;
  while (knots[k] < x) ++k;
  const double w = (x - knots[k - 1]) / (knots[k] - knots[k - 1]);
  return ((1.0 - w) * values.row(static_cast<Eigen::Index>(k - 1)) + w * values.row(static_cast<Eigen::Index>(k)))
      .transpose();
}

Eigen::VectorXd ReplacementTable::at(double e) const { return interpolate_rows(m_energy, m_probability, e); }

void ReplacementTable::write_yaml(std::ostream& out, int indent) const {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  auto mm_list = [](const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += fmt::format("{}{:.6g} mm", s.empty() ? "" : ", ", x * 1e3);
    return s;
  };
  out << pad << "- fraction: [" << mm_list({m_parent_lower, m_parent_upper}) << "]\n";
  out << pad << "  classes: [" << mm_list(m_class_upper) << "]\n";
  std::string e;
  for (double x : m_energy) e += fmt::format("{}{:.6g} J/kg", e.empty() ? "" : ", ", x);
  out << pad << "  energy: [" << e << "]\n";
  out << pad << "  probability:\n";
  for (Eigen::Index r = 0; r < m_probability.rows(); ++r) {
    std::string row;
    for (Eigen::Index c = 0; c < m_probability.cols(); ++c)
      row += fmt::format("{}{:.17g}", c ? ", " : "", m_probability(r, c));
    out << pad << "    - [" << row << "]\n";
  }
}

}  // namespace st::pbm
