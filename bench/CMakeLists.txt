add_executable(sintertwin_bench bench_plant.cpp bench_calibration.cpp bench_dem.cpp bench_coupling.cpp)
target_link_libraries(sintertwin_bench PRIVATE plant calibration dem coupling benchmark::benchmark)
target_compile_definitions(sintertwin_bench PRIVATE SINTERTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
