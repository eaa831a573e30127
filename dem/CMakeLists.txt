# dem: the polyhedral DEM engine: shapes and mass properties, registered contact laws, narrow phase,
# the particle system with its integrator, walls and sensors.
add_library(dem geometry.cpp tessellation.cpp breakage.cpp pattern_library.cpp breakage_model.cpp breakage_setup.cpp force_calibration.cpp contact_law.cpp narrow_phase.cpp system.cpp shapes.cpp walls.cpp factories.cpp scenario.cpp vtk_xml.cpp run.cpp peer_drop.cpp shape_prep.cpp shape_library.cpp mesh_check.cpp thread_team.cpp binary_impact.cpp)
find_package(Threads REQUIRED)
# CGAL (header-only, Debian libcgal-dev) prepares geometry: hulls and simplification of scanned shapes,
# checks of wall meshes. It stays out of the time loop.
find_package(CGAL REQUIRED)
target_link_libraries(dem PUBLIC core pbm Eigen3::Eigen PRIVATE Threads::Threads CGAL::CGAL)
