#include "dem/shape_library.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace st::dem {

const std::vector<SizeClassDimensions>& table_5_1() {
  static const std::vector<SizeClassDimensions> t = [] {
    auto c = [](const char* name, double lo, double hi, double dmin, double dmed, double dmax) {
      return SizeClassDimensions{name, lo * 1e-3, hi * 1e-3, Vec3(dmin, dmed, dmax) * 1e-3};
    };
    return std::vector<SizeClassDimensions>{c("6.3-10", 6.3, 10, 5.9, 7.2, 8.0), c("10-16", 10, 16, 11.5, 14.2, 15.2),
                                            c("16-25", 16, 25, 16.3, 19.3, 20.2), c("25-40", 25, 40, 27.1, 31.3, 35.2),
                                            c("40-50", 40, 50, 42.1, 46.7, 50.3)};
  }();
  return t;
}

const SizeClassDimensions& table_5_1_class(const std::string& name) {
  std::string names;
  for (const auto& c : table_5_1()) {
    if (c.name == name || c.name + " mm" == name) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw std::invalid_argument(fmt::format("'{}' is not a size class of Table 5.1 ({})", name, names));
}

TriMesh fragment_shape(const Vec3& extents, const FragmentShapeOptions& o, std::mt19937& rng) {
  if (!(extents.allFinite() && extents.minCoeff() > 0.0)) throw std::invalid_argument("fragment shape: positive, finite extents");
  if (o.faces < 4) throw std::invalid_argument("fragment shape: at least 4 faces");
  if (o.cuts < 0) throw std::invalid_argument("fragment shape: a number of cuts >= 0");
  if (!(o.cut_depth >= 0.0 && o.cut_depth < 1.0)) throw std::invalid_argument("fragment shape: a cut depth in [0, 1)");
  if (o.points < 50) throw std::invalid_argument("fragment shape: at least 50 points");
  const Vec3 a = 0.5 * extents;  // semi-axes
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto direction = [&] {
    for (;;) {
      const Vec3 v(gauss(rng), gauss(rng), gauss(rng));
      const double n = v.norm();
      if (n > 1e-12) return Vec3(v / n);
    }
  };
  std::vector<Vec3> pts(static_cast<std::size_t>(o.points));
  for (Vec3& x : pts) x = a.cwiseProduct(direction());
  // fracture planes: n.x = h(n) (1 - depth u), h the ellipsoid's support along n
  std::vector<std::pair<Vec3, double>> planes;
  for (int c = 0; c < o.cuts; ++c) {
    const Vec3 n = direction();
    const double h = a.cwiseProduct(n).norm();
    planes.emplace_back(n, h * (1.0 - o.cut_depth * uniform(rng)));
  }
  // alternating projections into the half-spaces: the points converge into their intersection, and the
  // points of a cut lie on its plane, so the hull has a flat fracture face there
  const double tol = 1e-12 * extents.maxCoeff();
  for (int pass = 0; pass < 200; ++pass) {
    double worst = 0.0;
    for (Vec3& x : pts)
      for (const auto& [n, d] : planes) {
        const double s = n.dot(x) - d;
        if (s > 0.0) {
          x -= s * n;
          worst = std::max(worst, s);
        }
      }
    if (worst <= tol) break;
  }
  ConvexShapeOptions co;
  co.max_faces = o.faces;
  co.volume_tolerance = 0.05;
  TriMesh m = make_convex_shape(pts, co).mesh;
  // stretch along the principal axes to the extents; the second moments stay diagonal in that frame, so
  // the axes stay principal (a repeat catches axes that a near-tie of two moments lets turn)
  Vec3 target = extents;
  std::sort(target.data(), target.data() + 3);
  for (int it = 0; it < 6; ++it) {
    const PrincipalFrame f = principal_frame(m);
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(), [&](int i, int j) { return f.extents(i) < f.extents(j); });
    Vec3 scale;
    for (int k = 0; k < 3; ++k) scale(order[static_cast<std::size_t>(k)]) = target(k) / f.extents(order[static_cast<std::size_t>(k)]);
    for (Vec3& v : m.vertices) v = (f.axes.transpose() * (v - f.centroid)).cwiseProduct(scale);
    m = convex_hull(m.vertices);  // sound again after the stretch's round-off
    if ((scale - Vec3::Ones()).cwiseAbs().maxCoeff() < 1e-12) break;
  }
  return m;
}

std::vector<Vec3> library_dimensions(const SizeClassDimensions& c, const ShapeLibraryOptions& o) {
  if (o.count < 1) throw std::invalid_argument("shape library: at least one body");
  const Vec3& m = c.mean_extents;
  if (!(m(0) > 0.0 && m(0) <= m(1) && m(1) <= m(2))) throw std::invalid_argument("shape library: mean extents 0 < d_min <= d_med <= d_max");
  if (!(o.aspect_scatter >= 0.0 && o.aspect_scatter < 1.0)) throw std::invalid_argument("shape library: an aspect scatter in [0, 1)");
  const double cv_size = o.size_scatter < 0.0 ? (c.upper - c.lower) / (c.upper + c.lower) / std::sqrt(3.0) : o.size_scatter;
  if (!(cv_size >= 0.0 && cv_size < 1.0)) throw std::invalid_argument("shape library: a size scatter in [0, 1)");
  const double ss = std::sqrt(std::log1p(cv_size * cv_size)), sa = std::sqrt(std::log1p(o.aspect_scatter * o.aspect_scatter));
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Vec3> d(static_cast<std::size_t>(o.count));
  for (Vec3& x : d) {
    const double s = std::exp(ss * gauss(rng) - 0.5 * ss * ss);
    const double r1 = m(1) / m(0) * std::exp(sa * gauss(rng) - 0.5 * sa * sa);
    const double r2 = m(2) / m(1) * std::exp(sa * gauss(rng) - 0.5 * sa * sa);
    x = Vec3(1.0, r1, r1 * r2) * (m(0) * s);
  }
  // sort each body's extents and scale each column to the class's mean, until both hold
  auto sorted = [&] {
    for (const Vec3& x : d)
      if (!(x(0) <= x(1) && x(1) <= x(2))) return false;
    return true;
  };
  for (int it = 0; it < 100; ++it) {
    for (Vec3& x : d) std::sort(x.data(), x.data() + 3);
    Vec3 mean = Vec3::Zero();
    for (const Vec3& x : d) mean += x;
    mean /= static_cast<double>(d.size());
    for (Vec3& x : d) x = x.cwiseProduct(m.cwiseQuotient(mean));
    if (sorted()) return d;
  }
  throw std::invalid_argument("shape library: the drawn extents cannot be both sorted and of the class's means (lower the aspect scatter)");
}

LibraryShape library_shape(const SizeClassDimensions& c, const ShapeLibraryOptions& o, int index) {
  const std::vector<Vec3> d = library_dimensions(c, o);
  if (index < 0 || index >= o.count) throw std::invalid_argument(fmt::format("shape library: body {} of {}", index + 1, o.count));
  std::seed_seq seq{o.seed, static_cast<unsigned>(index)};
  std::mt19937 rng(seq);
  LibraryShape s;
  s.target = d[static_cast<std::size_t>(index)];
  s.mesh = fragment_shape(s.target, o.fragment, rng);
  s.frame = principal_frame(s.mesh);
  return s;
}

std::vector<LibraryShape> shape_library(const SizeClassDimensions& c, const ShapeLibraryOptions& o) {
  std::vector<LibraryShape> lib;
  for (int k = 0; k < o.count; ++k) lib.push_back(library_shape(c, o, k));
  return lib;
}

}  // namespace st::dem
