#pragma once
/// Size classes of a population balance. Index 0 is the coarsest class (the mineral-processing
/// convention), so breakage moves mass to higher indices and breakage matrices are lower triangular.
#include <string>
#include <vector>

namespace st::pbm {

class SizeClasses {
 public:
  SizeClasses() = default;
  /// `edges_ascending`: class boundaries in m, strictly increasing, the first usually 0;
  /// `fines_cut`: the return-fines cut in m, one of the edges (not the first or last).
  SizeClasses(std::vector<double> edges_ascending, double fines_cut);

  /// The default grid of the thesis: 0-6.3, 6.3-10, 10-16, 16-25, 25-40, 40-50, 50-100 mm, cut 6.3 mm.
  static SizeClasses standard();
  /// From upper edges, coarsest first [m] (the finest class reaches 0, as a DEM breakage setup lists them);
  /// `fines_cut` [m], 0: the finest class's upper edge. std::invalid_argument for fewer than two classes,
  /// edges not decreasing, or a cut that is not an inner edge.
  static SizeClasses from_uppers(const std::vector<double>& upper_coarsest_first, double fines_cut = 0.0);

  std::size_t size() const { return m_upper.size(); }
  double upper(std::size_t i) const { return m_upper[i]; }      ///< upper edge of class i [m]
  double lower(std::size_t i) const { return m_lower[i]; }      ///< lower edge of class i [m]
  /// Representative size [m]: the passing (upper) size, as the thesis uses for x in E_cs/x^2.
  double passing_size(std::size_t i) const { return m_upper[i]; }
  /// Mean size [m] for partition curves: geometric mean of the edges (upper/2 for a class from 0).
  double mean_size(std::size_t i) const;
  bool is_fines(std::size_t i) const { return i >= m_first_fines; }  ///< below the return-fines cut
  std::size_t first_fines() const { return m_first_fines; }          ///< index of the coarsest fines class
  std::size_t n_fines() const { return size() - m_first_fines; }
  std::size_t n_coarse() const { return m_first_fines; }
  double fines_cut() const { return m_cut; }                         ///< [m]
  /// "50-100 mm", "<6.3 mm".
  std::string label(std::size_t i) const;
  /// Edges ascending [m].
  std::vector<double> edges() const;
  /// Upper edges, coarsest first [m].
  const std::vector<double>& uppers() const { return m_upper; }
  /// The class of a particle of passing size `x` [m] (by whatever dimension the caller passes: the
  /// flowsheet, the pattern library and the DEM sensors all class by this one rule): the finest class whose
  /// upper edge is not below `x` (a size on an edge, to 1e-9 relative, belongs to the class below it);
  /// size() for a size above the coarsest class.
  std::size_t index_of(double x) const;
  bool operator==(const SizeClasses& o) const { return m_upper == o.m_upper && m_lower == o.m_lower && m_cut == o.m_cut; }

 private:
  std::vector<double> m_upper;  // descending
  std::vector<double> m_lower;
  double m_cut = 0.0;
  std::size_t m_first_fines = 0;
};

/// The rule of SizeClasses::index_of over upper edges in ascending order (a DEM PSD sensor's list): the index
/// of the first edge not below `size`, edges.size() above the last.
std::size_t ascending_class_index(const std::vector<double>& upper_ascending, double size);

}  // namespace st::pbm
