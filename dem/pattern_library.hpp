#pragma once
/// The pattern library of the breakage model (sections 10.1 and 10.7): for every breakable body, one
/// breakage pattern per finer size class, built once before the run (and cached in HDF5).
///
/// Bodies and levels (Figure 10.10): the root template is level 1 in its own class. A body at level
/// l breaks into the next finer class by `seeds_per_level` Voronoi seeds (a "step" pattern); when
/// l < L its fragments are breakable bodies of level l + 1, so the classes c, c+1, ..., c+L-1 form a
/// chain of breakable bodies. A jump over a level (50 -> 25 mm) is a "compound" pattern: the step
/// fragments each replaced by their own pattern for the target class, so a direct jump gives exactly
/// the fragments of two steps. Every other class (below the chain's reach, and the fines) is a
/// "direct" pattern of s = round(m_body / m_class) seeds (eq. 10.1), at most `max_seeds` (fines are
/// then represented by coarser fragments of the fines class, as the thesis's 6 mm fragments).
///
/// Names (Figure 10.11, Table 10.3): a running pattern number n over the whole library (the first root
/// is number 1, its first step pattern 2, ...; step patterns breadth first, so 50_ptc_1 ->
/// 40_ptc_2_v0/v1 -> 25_ptc_3_v0/v1 and 25_ptc_4_v0/v1 as in Table 10.3); a pattern's fragments are
/// templates named `<class>_ptc_<n>_v<k>`, the class being its upper edge in mm. The leading number
/// is what the name-based size analysis reads (section 10.6). Compound patterns reuse the templates of
/// the step fragments they are assembled from.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/breakage.hpp"
#include "pbm/size_classes.hpp"

namespace st::dem {

/// How a library is built.
struct LibraryOptions {
  pbm::SizeClasses classes;             ///< the size classes (the flowsheet's grid type; index 0 coarsest, the finest reaches 0)
  std::vector<double> class_mean_mass;  ///< mean particle mass per class, the eq. 10.1 target [kg]
  int levels = 1;                       ///< breakage levels L [-] (when breakable_down_to is 0)
  /// > 0: instead of a fixed L, a step fragment is breakable again while its class's upper edge is at least
  /// this [m]; 16 mm gives the thesis's 16/25/40 mm bodies L = 1/2/3 (section 12.4.2) and a 100 mm body L = 5.
  double breakable_down_to = 0.0;
  int seeds_per_level = 2;              ///< seeds of a step pattern s [-]
  int max_seeds = 60;                   ///< most seeds of a direct pattern [-]
  double min_volume_fraction = 0.1;     ///< sliver merge threshold (tessellate) [-]
  std::uint32_t seed = 1;               ///< the tessellations' seeds derive from this and the pattern number [-]
};

/// One pattern of the library.
struct LibraryPattern {
  enum class Kind { step, compound, direct };
  Pattern pattern;           ///< fragments as templates with their pose in the body's frame
  Kind kind = Kind::direct;
  int body = -1;             ///< the breaking body (index into bodies())
  std::size_t target = 0;    ///< class of every fragment
  int number = 0;            ///< n of the name
  double new_surface = 0.0;  ///< fragments' area minus the body's [m2] (Griffith's energy)
  std::vector<int> fragment_bodies;  ///< per fragment: its breakable body, -1 if it is not breakable
};

/// A breakable body: a template with its class, level and one pattern per finer class.
struct BreakableBody {
  int tmpl = -1;                 ///< template in the system
  std::size_t cls = 0;           ///< its size class
  int level = 1;                 ///< 1 = root [-]
  int number = 0;                ///< n of the pattern that made it (root: its own number)
  std::vector<int> pattern;      ///< per class: index into patterns(), -1 for its own and coarser classes
};

class PatternLibrary {
 public:
  explicit PatternLibrary(LibraryOptions options);
  /// Adds a breakable root template of class `cls` and builds its patterns (registering the fragment
  /// templates in the system). Throws if the template is not a polyhedron or is breakable already.
  void add_root(System& system, int root_template, std::size_t cls);

  const LibraryOptions& options() const { return m_options; }
  const std::vector<BreakableBody>& bodies() const { return m_bodies; }
  const std::vector<LibraryPattern>& patterns() const { return m_patterns; }
  /// Body index per template of the system (-1: not breakable); sized to the system's templates.
  const std::vector<int>& body_of_template() const { return m_body_of_template; }
  /// "40" for 40 mm, "6.3" for 6.3 mm.
  std::string class_label(std::size_t cls) const;
  std::size_t fragment_templates() const;  ///< templates the library registered [-]
  /// Whether the step fragments (class `target`) of a body at `level` are breakable bodies themselves.
  bool step_fragments_breakable(int level, std::size_t target) const;

  /// Writes the library's fragment meshes and structure (a cache keyed by the options and the roots).
  void save(const std::string& path) const;
  /// Builds a library into `system` from a cache written by save() for the same options and roots,
  /// registering the same templates in the same order. Returns false (system untouched) when the
  /// cache does not match (other options, other root shapes) or cannot be read.
  static bool load(const std::string& path, System& system, const LibraryOptions& options,
                   const std::vector<std::pair<int, std::size_t>>& roots, PatternLibrary& out);

 private:
  int add_body(int tmpl, std::size_t cls, int level, int number);
  int ensure_pattern(System& system, int body, std::size_t target);
  int register_pattern(System& system, int body, std::size_t target, LibraryPattern::Kind kind,
                       const std::vector<Fragment>& fragments);
  std::vector<Fragment> body_fragments(const System& system, int body, int seeds, int number) const;
  void index_templates();

  LibraryOptions m_options;
  std::vector<BreakableBody> m_bodies;
  std::vector<LibraryPattern> m_patterns;
  std::vector<int> m_body_of_template;
  std::vector<std::pair<int, std::size_t>> m_roots;
  std::vector<double> m_root_shapes;  // class, density and vertices of every root (the cache key)
  int m_counter = 0;
  // cache replay: fragment meshes by pattern number, used instead of tessellating
  const std::vector<std::vector<Fragment>>* m_replay = nullptr;
  std::vector<std::vector<Fragment>> m_made;  // fragments of every step/direct pattern, by pattern index
};

}  // namespace st::dem
