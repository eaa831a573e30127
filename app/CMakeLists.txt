add_executable(sintertwin main.cpp fit_material.cpp dem_command.cpp calibrate_command.cpp matrices_command.cpp shape_command.cpp compare_command.cpp study_command.cpp mpi_farm.cpp)
# the MPI farm of `mpirun sintertwin matrices` (OpenMPI); MPI starts only under an MPI launcher
find_package(MPI REQUIRED COMPONENTS C)
target_link_libraries(sintertwin PRIVATE plant calibration dem coupling study CLI11::CLI11 MPI::MPI_C)
set_target_properties(sintertwin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(sintertwin PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
# `sintertwin --version`: the version, the git commit of this build (refreshed at every build), the build type
# and the dependencies' versions
add_custom_target(sintertwin_version
                  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sintertwin_version.hpp
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
                  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/sintertwin_version.hpp)
add_dependencies(sintertwin sintertwin_version)
target_compile_definitions(sintertwin PRIVATE SINTERTWIN_VERSION="${PROJECT_VERSION}" SINTERTWIN_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
                           SINTERTWIN_YAML_CPP_VERSION="${yaml-cpp_VERSION}")
