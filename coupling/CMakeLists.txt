# coupling: the DEM answers the flowsheet. Transfer-point scenarios generated from a flowsheet node, short
# polyhedral-breakage DEM runs that yield its breakage matrix with standard errors, an HDF5 cache keyed by
# content; registered as the plant's `dem` matrix source by the program.
add_library(coupling transfer_scenario.cpp dem_source.cpp bunker_fill.cpp)
find_package(Threads REQUIRED)
target_link_libraries(coupling PUBLIC plant dem core pbm PRIVATE ${HDF5_C_LIBRARIES} Threads::Threads)
target_include_directories(coupling PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(coupling PRIVATE SINTERTWIN_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
