# pbm: size classes, streams with fines attribution, breakage matrices, registered breakage functions
# and probability models, materials, and continuous degradation integrated with SUNDIALS CVODE.
add_library(pbm size_classes.cpp breakage_matrix.cpp stream.cpp probability.cpp breakage_function.cpp
            material.cpp replacement.cpp cvode.cpp degradation.cpp special.cpp particle_outcomes.cpp)
target_link_libraries(pbm PUBLIC core Eigen3::Eigen SUNDIALS::cvode SUNDIALS::nvecserial
                      SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense SUNDIALS::sunlinsolspgmr)
