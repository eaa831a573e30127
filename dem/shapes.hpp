#pragma once
/// Particle shapes built from code, and the registry that reads them from a scenario's YAML
/// (`templates: [{shape: {type: uv_sphere, ...}}]`). A scenario built in C++ calls the builders directly:
///
///     dem::Shape body = dem::uv_sphere_shape(0.040, 18, 18);  // the thesis's 40 mm body (section 10.1)
///     scenario.templates.push_back(dem::ParticleTemplate::make("40_sinterC", mat, body, 0.0, scenario.materials));
#include <memory>
#include <string>

#include "core/registry.hpp"
#include "dem/system.hpp"

namespace st::dem {

/// A sphere of `diameter` [m].
Shape sphere_shape(double diameter);
/// A convex polyhedron from a closed convex triangle mesh [m]; std::invalid_argument when it is not one.
Shape polyhedron_shape(const TriMesh& mesh);
/// The polyhedral sphere of the thesis (ParaView's Sphere source, section 10.1): `diameter` of the
/// vertices' sphere [m], `n_phi` segments around the axis, `n_theta` rings from pole to pole.
Shape uv_sphere_shape(double diameter, int n_phi = 18, int n_theta = 18);
/// An ellipsoid-like polyhedron from the particle dimensions of Table 5.1 [m], d_min <= d_med <= d_max.
Shape ellipsoid_shape(double d_min, double d_med, double d_max, int n_phi = 18, int n_theta = 18);
/// A cuboid with edge lengths a, b, c [m].
Shape box_shape(double a, double b, double c);
/// A convex body read from a file's mesh: the exact hull of its vertices (a binary STL rounds to single
/// precision, which tilts coplanar triangles by 1e-7 radii, beyond ConvexPolyhedron's 1e-9), refused
/// (std::invalid_argument) if that hull's volume differs from the mesh's by more than 1e-5: not convex.
TriMesh convex_mesh_from_file(const TriMesh& mesh);
/// A convex polyhedron from an STL file (through convex_mesh_from_file); `scale` is the file's unit in m
/// (1e-3: millimetres).
Shape stl_shape(const std::string& path, double scale = 1e-3);

/// A shape read from YAML (the registry's product).
class ShapeGenerator {
 public:
  virtual ~ShapeGenerator() = default;
  virtual Shape shape() const = 0;
};
/// The registered shape types; the extra argument is the scenario file (relative paths).
using ShapeRegistry = core::Registry<ShapeGenerator, const std::string&>;
const ShapeRegistry& shape_types();

}  // namespace st::dem
