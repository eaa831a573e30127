#pragma once
/// A library of sinter-like particle shapes per size class, in place of the scans of Table 5.1.
///
/// The thesis scanned 25 particles of each size fraction of sinter A (section 5.1, [276]) and gives their
/// mean principal dimensions (Table 5.1); the scans and the box plot of their scatter (Figure 5.1) are not
/// available. This module builds a documented, plausible stand-in: per class, `count` convex bodies that
/// look like fragments of a sinter cake (an ellipsoid cut by random fracture planes) and whose principal
/// extents d_min <= d_med <= d_max scatter around the class means, with the library's means equal to
/// Table 5.1's. Geometry preparation only (CGAL hull and simplification, dem/shape_prep.hpp).
///
///     const auto& c = dem::table_5_1_class("25-40");
///     std::vector<dem::LibraryShape> lib = dem::shape_library(c, {.count = 25, .seed = 1});
///     dem::Shape s = dem::polyhedron_shape(lib[6].mesh);   // a template's shape
#include <random>
#include <string>
#include <vector>

#include "dem/geometry.hpp"
#include "dem/shape_prep.hpp"

namespace st::dem {

/// A size fraction of sinter A with the mean dimensions of its 25 scanned particles (Table 5.1).
struct SizeClassDimensions {
  std::string name;               ///< "25-40" [mm]
  double lower = 0.0;             ///< lower sieve size [m]
  double upper = 0.0;             ///< upper sieve size [m]
  Vec3 mean_extents = Vec3::Zero();  ///< mean d_min, d_med, d_max [m]
};
/// The five classes of Table 5.1 (6.3-10, 10-16, 16-25, 25-40, 40-50 mm).
const std::vector<SizeClassDimensions>& table_5_1();
/// One of them by name; std::invalid_argument naming the classes for another name.
const SizeClassDimensions& table_5_1_class(const std::string& name);

/// How one fragment-like body is cut.
struct FragmentShapeOptions {
  int faces = 200;           ///< triangle budget of the body [-]
  int cuts = 16;             ///< fracture planes cutting the ellipsoid [-]
  double cut_depth = 0.5;    ///< largest depth of a cut, as a fraction of the ellipsoid's extent along its normal [-]
  int points = 1500;         ///< points on the ellipsoid before the cuts [-]
};

/// A convex fragment-like body whose extents along its principal axes are exactly `extents` (d_min,
/// d_med, d_max, any order) [m]: points on an ellipsoid of those proportions, projected into `cuts`
/// random half-spaces (each a fracture face), hulled and simplified to the face budget (CGAL,
/// make_convex_shape), then stretched along its principal axes to the extents (a stretch along principal
/// axes keeps them principal, so the extents come out exact). Centred at its centroid, principal axes
/// along x, y, z. Draws only from `rng`.
TriMesh fragment_shape(const Vec3& extents, const FragmentShapeOptions& options, std::mt19937& rng);

/// What a library holds and how its dimensions scatter.
struct ShapeLibraryOptions {
  int count = 25;            ///< bodies in the library (the thesis scanned 25 per class) [-]
  /// Coefficient of variation of the size (log-normal, the same factor on all three extents) [-]; < 0:
  /// that of a size spread uniformly over the sieve interval, (upper - lower) / (upper + lower) / sqrt(3).
  double size_scatter = -1.0;
  double aspect_scatter = 0.06;  ///< coefficient of variation of d_med / d_min and d_max / d_med (log-normal) [-]
  unsigned seed = 1;         ///< seed of the dimensions and of every body (body k: the seed sequence {seed, k}) [-]
  FragmentShapeOptions fragment;
};

/// A body of a library and what it measures.
struct LibraryShape {
  TriMesh mesh;          ///< principal frame, centred [m]
  Vec3 target = Vec3::Zero();  ///< the drawn d_min, d_med, d_max [m]
  PrincipalFrame frame;  ///< its measures (volume, sphericity, extents)
};

/// The drawn dimensions of a library alone (cheap: no geometry): per body d_min <= d_med <= d_max, the
/// means over the library equal the class's mean extents to round-off [m].
std::vector<Vec3> library_dimensions(const SizeClassDimensions& size_class, const ShapeLibraryOptions& options);
/// Body `index` (0-based) of the library: the same body shape_library() gives at that index.
LibraryShape library_shape(const SizeClassDimensions& size_class, const ShapeLibraryOptions& options, int index);
/// The whole library.
std::vector<LibraryShape> shape_library(const SizeClassDimensions& size_class, const ShapeLibraryOptions& options);

}  // namespace st::dem
