/// VTK XML PolyData with raw appended data; see vtk_xml.hpp. Layout (VTK file formats, "XML File Formats"):
/// every appended array is a UInt64 byte count followed by its bytes; `offset` counts from the byte after
/// the `_` that opens the appended block.
#include "dem/vtk_xml.hpp"

#include <fmt/format.h>

#include <bit>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/text.hpp"  // html_escape: the same five entities escape XML attribute values

namespace st::dem {

namespace {

const char* byte_order() { return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian"; }

/// Collects the appended block and the XML that points into it.
class Appended {
 public:
  /// Adds an array's bytes; returns its offset.
  template <typename T>
  std::uint64_t add(const std::vector<T>& v) {
    const std::uint64_t off = m_bytes.size(), n = v.size() * sizeof(T);
    append(&n, sizeof n);
    if (n > 0) append(v.data(), n);
    return off;
  }
  const std::string& bytes() const { return m_bytes; }

 private:
  void append(const void* p, std::size_t n) { m_bytes.append(static_cast<const char*>(p), n); }
  std::string m_bytes;
};

std::string data_array(const char* type, const std::string& name, int components, std::uint64_t offset) {
  return fmt::format("<DataArray type=\"{}\"{} NumberOfComponents=\"{}\" format=\"appended\" offset=\"{}\"/>\n", type,
                     name.empty() ? "" : " Name=\"" + name + "\"", components, offset);
}

}  // namespace

void VtpPiece::add_point_array(const std::string& name, int components, std::vector<double> values) {
  m_point_arrays.push_back({name, components, std::move(values)});
}

void VtpPiece::add_cell_array(const std::string& name, int components, std::vector<double> values) {
  m_cell_arrays.push_back({name, components, std::move(values)});
}

void VtpPiece::write(const std::string& path) const {
  const std::size_t np = points.size(), nc = triangles.empty() ? np : triangles.size();
  for (const auto& t : triangles)
    for (const std::int64_t i : t)
      if (i < 0 || static_cast<std::size_t>(i) >= np)
        throw std::invalid_argument(fmt::format("vtp '{}': triangle point index {} outside 0..{}", path, i, np));
  for (const auto* arrays : {&m_point_arrays, &m_cell_arrays})
    for (const Array& a : *arrays) {
      const std::size_t n = arrays == &m_point_arrays ? np : nc;
      if (a.components < 1 || a.values.size() != n * static_cast<std::size_t>(a.components))
        throw std::invalid_argument(fmt::format("vtp '{}': array '{}' has {} values, expected {} x {}", path, a.name,
                                                a.values.size(), n, a.components));
    }

  Appended app;
  std::string xml;
  xml += fmt::format("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"{}\" header_type=\"UInt64\">\n<PolyData>\n",
                     byte_order());
  const bool cloud = triangles.empty();
  xml += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n", np,
                     cloud ? np : 0, cloud ? 0 : triangles.size());
  const auto arrays = [&](const char* tag, const std::vector<Array>& list) {
    xml += fmt::format("<{}>\n", tag);
    for (const Array& a : list) xml += data_array("Float64", core::html_escape(a.name), a.components, app.add(a.values));
    xml += fmt::format("</{}>\n", tag);
  };
  arrays("PointData", m_point_arrays);
  arrays("CellData", m_cell_arrays);
  std::vector<double> xyz;
  xyz.reserve(3 * np);
  for (const Vec3& p : points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  xml += "<Points>\n" + data_array("Float64", "Points", 3, app.add(xyz)) + "</Points>\n";
  std::vector<std::int64_t> conn, offsets;
  if (cloud) {
    for (std::size_t i = 0; i < np; ++i) {
      conn.push_back(static_cast<std::int64_t>(i));
      offsets.push_back(static_cast<std::int64_t>(i + 1));
    }
  } else {
    for (const auto& t : triangles) {
      conn.insert(conn.end(), t.begin(), t.end());
      offsets.push_back(static_cast<std::int64_t>(conn.size()));
    }
  }
  const char* cells = cloud ? "Verts" : "Polys";
  xml += fmt::format("<{}>\n", cells);
  xml += data_array("Int64", "connectivity", 1, app.add(conn));
  xml += data_array("Int64", "offsets", 1, app.add(offsets));
  xml += fmt::format("</{}>\n", cells);
  xml += "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << xml;
    o.write(app.bytes().data(), static_cast<std::streamsize>(app.bytes().size()));
    o << "\n</AppendedData>\n</VTKFile>\n";
  });
}

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"" << byte_order() << "\">\n<Collection>\n";
    for (const PvdEntry& e : entries)
      o << fmt::format("  <DataSet timestep=\"{:.17g}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", e.time, e.part, core::html_escape(e.file));
    o << "</Collection>\n</VTKFile>\n";
  });
}

}  // namespace st::dem
