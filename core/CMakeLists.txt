# core: units, located configuration errors, parameter schemas, atomic file output.
# Shared by pbm/, plant/ and (later) dem/ so that every YAML file gets the same error quality.
add_library(core units.cpp config.cpp schema.cpp atomic_file.cpp text.cpp hdf5.cpp)
target_include_directories(core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(core PUBLIC yaml-cpp fmt::fmt)
target_include_directories(core PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(core PUBLIC ${HDF5_C_LIBRARIES})
