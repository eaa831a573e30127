# study: the thesis's validation and application cases as runnable, reported studies (`sintertwin study`):
# a transfer point of a flowsheet under several options, each by DEM replicates, with the spread over
# replicates, the thesis's statements from a reference file and their verdicts; HDF5, CSV, HTML, Markdown.
add_library(study study.cpp)
target_link_libraries(study PUBLIC coupling plant core PRIVATE ${HDF5_C_LIBRARIES})
target_include_directories(study PRIVATE ${HDF5_INCLUDE_DIRS})
