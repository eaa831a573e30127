cmake_minimum_required(VERSION 3.22)
project(sintertwin VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SINTERTWIN_WERROR   "Treat warnings as errors (-Wall -Wextra -Werror)" ON)
option(SINTERTWIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SINTERTWIN_BENCH    "Build the Google Benchmark programs in bench/" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(SINTERTWIN_WERROR)
  add_compile_options(-Werror)
endif()
if(SINTERTWIN_SANITIZE)
  # -O1, as the AddressSanitizer's documentation advises for usable speed: the DEM tests at -O0 under the
  # sanitizers take hours, at -O1 the whole suite runs in one go (the checks are the same). GCC 12's flow
  # analysis of the instrumented code reports uninitialised values inside std::regex and CGAL's property
  # maps that are not there; those two warnings are the Release build's to enforce (-Werror there).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1
                      -Wno-maybe-uninitialized -Wno-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

add_subdirectory(core)
add_subdirectory(pbm)
add_subdirectory(plant)
add_subdirectory(calibration)
add_subdirectory(dem)
add_subdirectory(coupling)
add_subdirectory(study)
add_subdirectory(app)

enable_testing()
find_package(GTest REQUIRED)
add_subdirectory(tests)
add_subdirectory(examples)
if(SINTERTWIN_BENCH AND NOT SINTERTWIN_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
