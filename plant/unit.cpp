#include "plant/unit.hpp"

#include <algorithm>
#include <cmath>

namespace st::plant {

Schedule Schedule::read(const core::ConfigNode& list, const std::string& value_key, const std::string& dimension,
                        const std::string& unit, double initial) {
  Schedule s;
  if (!list.defined()) return Schedule(initial);
  list.require_list("a list of {at: TIME, " + value_key + ": VALUE} entries");
  for (const auto& e : list.elements()) {
    e.require_map("a map {at: TIME, " + value_key + ": VALUE}");
    core::reject_unknown_keys(e, {"at", value_key});
    const core::ConfigNode at = e.child("at");
    if (!at.defined()) e.fail("a map with the key 'at'");
    const double t = core::read_quantity(at, "time", "h");
    const core::ConfigNode v = e.child(value_key);
    if (!v.defined()) e.fail("a map with the key '" + value_key + "'");
    const double value = core::read_quantity(v, dimension, unit);
    if (value < 0.0) v.fail("a value >= 0");
    if (!s.m_times.empty() && !(t > s.m_times.back())) at.fail("a time later than the previous entry's");
    if (s.m_times.empty() && t > 0.0) {
      s.m_times.push_back(0.0);
      s.m_values.push_back(initial);
    }
    s.m_times.push_back(t);
    s.m_values.push_back(value);
  }
  if (s.m_times.empty()) return Schedule(initial);
  return s;
}

double Schedule::at(double t) const {
  if (m_times.empty()) return 0.0;
  std::size_t k = 0;
  while (k + 1 < m_times.size() && m_times[k + 1] <= t) ++k;
  return m_values[k];
}

Stream Unit::mix(const std::vector<Stream>& inlets) const {
  Stream s = empty_stream();
  bool first = true;
  for (const auto& in : inlets) {
    if (first) {
      s = in;
      first = false;
    } else {
      s.add(in);
    }
  }
  return s;
}

void Unit::pack(const Stream& s, double* y) const {
  const std::size_t n = m_classes->size();
  for (std::size_t i = 0; i < n; ++i) y[i] = s.mass(static_cast<Eigen::Index>(i));
  const auto nf = static_cast<Eigen::Index>(m_classes->n_fines());
  const auto nc = static_cast<Eigen::Index>(m_classes->n_coarse());
  std::size_t k = n;
  for (Eigen::Index o = 0; o < static_cast<Eigen::Index>(m_n_origins); ++o)
    for (Eigen::Index f = 0; f < nf; ++f) y[k++] = s.fines_origin(o, f);
  for (std::size_t o : m_marker_rows)
    for (Eigen::Index c = 0; c < nc; ++c) y[k++] = s.misplaced(static_cast<Eigen::Index>(o), c);
}

Stream Unit::unpack(const double* y, double temperature) const {
  Stream s = empty_stream();
  const std::size_t n = m_classes->size();
  for (std::size_t i = 0; i < n; ++i) s.mass(static_cast<Eigen::Index>(i)) = y[i];
  const auto nf = static_cast<Eigen::Index>(m_classes->n_fines());
  const auto nc = static_cast<Eigen::Index>(m_classes->n_coarse());
  std::size_t k = n;
  for (Eigen::Index o = 0; o < static_cast<Eigen::Index>(m_n_origins); ++o)
    for (Eigen::Index f = 0; f < nf; ++f) s.fines_origin(o, f) = y[k++];
  for (std::size_t o : m_marker_rows)
    for (Eigen::Index c = 0; c < nc; ++c) s.misplaced(static_cast<Eigen::Index>(o), c) = y[k++];
  s.temperature = temperature;
  return s;
}

void Unit::add_degradation(const pbm::DegradationKinetics& kinetics, const double* y, double age, double* dydt) const {
  if (!kinetics.active()) return;
  const std::size_t n = m_classes->size(), nf = m_classes->n_fines(), nc = m_classes->n_coarse();
  std::vector<double> rate(n);
  kinetics.rate(y, age, rate.data());
  for (std::size_t i = 0; i < n; ++i) dydt[i] += rate[i];
  for (std::size_t f = 0; f < nf; ++f) dydt[n + m_index * nf + f] += rate[m_classes->first_fines() + f];
  const double factor = kinetics.factor(y, age);
  const std::size_t marks = n + m_n_origins * nf;
  for (std::size_t r = 0; r < m_marker_rows.size(); ++r)
    kinetics.add_coarse_part_rate(y + marks + r * nc, factor, dydt + marks + r * nc);
}

double surface_factor(const pbm::Material& material, const std::string& surface, const core::ConfigNode& where) {
  const auto all = material.surfaces();
  if (std::find(all.begin(), all.end(), surface) == all.end()) {
    std::string list;
    for (const auto& a : all) list += (list.empty() ? "" : ", ") + a;
    where.fail("a surface of material '" + material.name() + "' (" + list + ")", "'" + surface + "'");
  }
  return material.surface_factor(surface);
}

const std::vector<std::string>& common_unit_keys() {
  static const std::vector<std::string> keys = {"name", "type", "feed", "material", "doc"};
  return keys;
}

}  // namespace st::plant
