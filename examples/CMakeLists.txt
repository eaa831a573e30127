# Examples: short programs that read like tutorials (what is simulated and why, the code, the results
# they print). Built with the project, run by hand (they are physics runs, not tests).
add_executable(impact_test impact_test/impact_test.cpp)
target_link_libraries(impact_test PRIVATE dem)
add_executable(angle_of_repose angle_of_repose/angle_of_repose.cpp)
target_link_libraries(angle_of_repose PRIVATE dem)
set_target_properties(impact_test angle_of_repose PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
add_executable(impact_breakage impact_breakage/impact_breakage.cpp)
target_link_libraries(impact_breakage PRIVATE dem calibration)
add_executable(shatter_test shatter_test/shatter_test.cpp)
target_link_libraries(shatter_test PRIVATE dem)
set_target_properties(impact_breakage shatter_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/examples)
