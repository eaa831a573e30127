add_executable(sintertwin main.cpp)
target_link_libraries(sintertwin PRIVATE plant CLI11::CLI11)
set_target_properties(sintertwin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
