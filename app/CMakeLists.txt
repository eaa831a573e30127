add_executable(sintertwin main.cpp fit_material.cpp dem_command.cpp calibrate_command.cpp matrices_command.cpp)
target_link_libraries(sintertwin PRIVATE plant calibration dem coupling CLI11::CLI11)
set_target_properties(sintertwin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(sintertwin PRIVATE ${PROJECT_SOURCE_DIR})
