# plant: flowsheet units with their schemas, the flowsheet graph and steady solver, the dynamic run,
# forecasts and their writers (console, CSV, JSON, HTML/SVG, HDF5).
add_library(plant unit.cpp partition.cpp units_basic.cpp transfer.cpp bunker.cpp segregation.cpp registry.cpp flowsheet.cpp compare.cpp matrix_grid.cpp
            forecast.cpp dynamic.cpp tear.cpp)
target_link_libraries(plant PUBLIC pbm core PRIVATE ${HDF5_C_LIBRARIES})
target_include_directories(plant PRIVATE ${HDF5_INCLUDE_DIRS})
