# calibration: the material calibration from impact-test series (thesis chapter 6 and section 10.1):
# tester CSV, evaluation, curve fits, constrained piecewise-linear replacement tables, synthetic series,
# material file and HTML report.
add_library(calibration impact_tests.cpp evaluation.cpp fit.cpp calibrate.cpp generator.cpp report.cpp)
target_link_libraries(calibration PUBLIC pbm core)
