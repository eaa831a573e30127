#pragma once
/// VTK XML PolyData files (.vtp) and their .pvd collection, the formats ParaView's collection reader
/// accepts (a .pvd may point to XML files only; legacy .vtk files crash ParaView 5.11's reader).
///
/// Arrays are stored raw in one appended block (`header_type="UInt64"`, the machine's byte order), so a
/// snapshot of 10^5 particles is written without formatting numbers as text. Files are written atomically.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dem/geometry.hpp"

namespace st::dem {

/// One PolyData piece: points, then either vertex cells (one per point: particle centres) or triangles.
class VtpPiece {
 public:
  /// Point coordinates [m].
  std::vector<Vec3> points;
  /// Triangles as point indices (empty for a vertex cloud).
  std::vector<std::array<std::int64_t, 3>> triangles;

  /// A per-point array of `components` values per point, named `name` (values point-major).
  void add_point_array(const std::string& name, int components, std::vector<double> values);
  /// A per-cell array (one cell per vertex for a cloud, per triangle otherwise).
  void add_cell_array(const std::string& name, int components, std::vector<double> values);

  /// Writes the piece to `path` (a .vtp), atomically; throws std::invalid_argument when an array's length
  /// does not match its points or cells.
  void write(const std::string& path) const;

 private:
  struct Array {
    std::string name;
    int components = 1;
    std::vector<double> values;
  };
  std::vector<Array> m_point_arrays, m_cell_arrays;
};

/// One entry of a .pvd collection: simulated time [s], part index and the file's name relative to the .pvd.
struct PvdEntry {
  double time = 0.0;  ///< simulated time [s]
  int part = 0;       ///< part of the multiblock (particles, shapes, walls) [-]
  std::string file;   ///< file name relative to the collection
};

/// Writes a .pvd collection of `entries` to `path`, atomically.
void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries);

}  // namespace st::dem
