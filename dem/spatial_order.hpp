#pragma once
// The particles' order in space: an order of the index range in which neighbours are near each other
// (LAMMPS's `atom_modify sort`), so that the threads' contiguous shares of the particles are compact regions.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "dem/geometry.hpp"

namespace st::dem {

/// The axes a spatial order sorts by, first to last: the horizontal axis (across gravity) along which the
/// particles extend furthest, then the other horizontal one, the vertical last. Split along the first,
/// contiguous shares of the order are slabs standing on the floor, and a pile on that floor gives each
/// slab about the same contact work as particles (a split along the vertical would give one share the
/// pile and the other the particles still falling). Without gravity: the axes by decreasing extent.
/// The vertical is the axis of the largest gravity component (ties: the lower axis).
inline std::array<int, 3> spatial_axes(const std::vector<Vec3>& x, const Vec3& gravity) {
  Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
  if (!x.empty()) lo = hi = x[0];
  for (const Vec3& p : x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 extent = hi - lo;
  std::array<int, 3> axes{0, 1, 2};
  int vertical = -1;
  if (gravity.squaredNorm() > 0.0) gravity.cwiseAbs().maxCoeff(&vertical);
  std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) {
    if ((a == vertical) != (b == vertical)) return b == vertical;  // the vertical last
    return extent[a] > extent[b];
  });
  return axes;
}

/// The spatial order of the particles at x: order[k] is the index of the particle that comes k-th. The
/// particles are binned in cubic cells `cell` wide and sorted by cell (along spatial_axes: the first one
/// slowest), within a cell by index; a deterministic function of the positions, gravity and cell (not of
/// the threads). A cell that is not finite and positive sorts by position directly.
inline std::vector<std::size_t> spatial_order(const std::vector<Vec3>& x, const Vec3& gravity, double cell) {
  const std::size_t n = x.size();
  const std::array<int, 3> axes = spatial_axes(x, gravity);
  const double inv = std::isfinite(cell) && cell > 0.0 ? 1.0 / cell : 0.0;
  struct Entry {
    std::array<double, 3> key;
    std::size_t i;
  };
  std::vector<Entry> entries(n);
  for (std::size_t i = 0; i < n; ++i) {
    Entry& e = entries[i];
    e.i = i;
    for (int k = 0; k < 3; ++k) {
      const double c = x[i][axes[static_cast<std::size_t>(k)]];
      e.key[static_cast<std::size_t>(k)] = inv > 0.0 ? std::floor(c * inv) : c;
      if (!std::isfinite(e.key[static_cast<std::size_t>(k)])) e.key[static_cast<std::size_t>(k)] = 0.0;  // (the guards name such a particle)
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key != b.key ? a.key < b.key : a.i < b.i; });
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = entries[k].i;
  return order;
}

}  // namespace st::dem
