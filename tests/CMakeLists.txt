add_executable(sintertwin_tests test_units.cpp test_config.cpp test_pbm.cpp test_flowsheet.cpp test_dynamic.cpp test_calibration.cpp)
target_link_libraries(sintertwin_tests PRIVATE plant calibration GTest::gtest GTest::gtest_main)
target_include_directories(sintertwin_tests PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(sintertwin_tests PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(sintertwin_tests PRIVATE SINTERTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(sintertwin_tests DISCOVERY_TIMEOUT 60)

# the program end to end: the default forecast, validation of every shipped flowsheet, schema, bad input
add_test(NAME cli_run_default COMMAND sintertwin run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_default)
add_test(NAME cli_schema COMMAND sintertwin schema)
file(GLOB SHIPPED_FLOWSHEETS ${PROJECT_SOURCE_DIR}/configs/plant/*.yaml)
add_test(NAME cli_validate_shipped COMMAND sintertwin validate ${SHIPPED_FLOWSHEETS})
add_test(NAME cli_bad_input_fails COMMAND sintertwin validate ${PROJECT_SOURCE_DIR}/tests/data/bad_unknown_key.yaml)
set_tests_properties(cli_bad_input_fails PROPERTIES WILL_FAIL TRUE)
