#pragma once
/// Impact-test series of the automated single-particle tester (thesis sections 6.3.1 and 6.3.4): one
/// row per shot with the initial mass m0, the impact velocity v and the fragment masses m1..mN sorted
/// into the boxes of the vibrating sorter (m1 the return-fines box), read from CSV.
///
/// CSV columns (header row required; '#' lines are comments; order free; a unit may follow a column
/// name in brackets, e.g. "m0 [kg]"; masses default to g, v to m/s, pressure to bar):
///   fraction   initial size fraction, e.g. "25-40" or "25-40 mm" (edges of the sorter boxes) or ">50"
///   m0         initial particle mass
///   v          impact velocity
///   m1..mN     fragment mass per box, N = number of boxes (m1: < the first edge, the return fines)
///   shot       optional shot id (reported with invalid shots)
///   batch      optional material batch (fits pool batches; levels never mix them)
///   pressure   optional air-tank pressure: shots of the same pressure form one energy level
///   level      optional explicit energy-level label (overrides pressure and velocity clustering)
#include <optional>
#include <string>
#include <vector>

namespace st::calibration {

/// The boxes of the sorter: box b spans edges[b-1]..edges[b] (box 0 from 0), fine to coarse as the
/// tester numbers them (m1 = box 0 = return fines).
class SorterBoxes {
 public:
  /// `upper_edges` [m], strictly increasing; the last is the top size of the coarsest box.
  explicit SorterBoxes(std::vector<double> upper_edges);
  /// The thesis's boxes: < 6.3, 6.3-10, 10-16, 16-25, 25-40, 40-50, 50-100 mm.
  static SorterBoxes standard();
  std::size_t size() const { return m_upper.size(); }
  double upper(std::size_t b) const { return m_upper[b]; }                  ///< [m]
  double lower(std::size_t b) const { return b == 0 ? 0.0 : m_upper[b - 1]; }  ///< [m]
  double fines_cut() const { return m_upper.front(); }                      ///< [m]
  std::string label(std::size_t b) const;                                   ///< "25-40 mm", "<6.3 mm"
  /// The box whose edges are lower..upper [m] (relative tolerance 1e-6); nullopt if none.
  std::optional<std::size_t> find(double lower, double upper) const;
  const std::vector<double>& upper_edges() const { return m_upper; }

 private:
  std::vector<double> m_upper;
};

/// One shot as read from the file (SI units).
struct Shot {
  std::size_t row = 0;              ///< 1-based line number in the file
  std::string id;                   ///< shot column or "row N"
  std::string batch;                ///< batch column or ""
  std::size_t fraction = 0;         ///< box of the initial size fraction
  double m0 = 0.0;                  ///< initial mass [kg]
  double v = 0.0;                   ///< impact velocity [m/s]
  std::vector<double> m;            ///< fragment mass per box [kg], m[0] = return-fines box
  std::optional<double> pressure;   ///< [Pa]
  std::optional<std::string> level; ///< explicit level label
};

struct ImpactSeries {
  std::string file;
  std::vector<Shot> shots;
};

/// Reads a tester CSV. Malformed input (missing column, text in a number, negative mass, a fragment
/// heavier than its particle, an unknown fraction) throws core::ConfigError located at file:row:column.
ImpactSeries read_impact_csv(const std::string& path, const SorterBoxes& boxes);
/// The same from text (tests); `name` stands for the file name in messages.
ImpactSeries parse_impact_csv(const std::string& text, const std::string& name, const SorterBoxes& boxes);
/// Writes a series in the same format (masses in g, v in m/s, pressure in bar).
void write_impact_csv(const std::string& path, const ImpactSeries& series, const SorterBoxes& boxes,
                      const std::string& comment);

}  // namespace st::calibration
