add_executable(sintertwin_tests test_units.cpp test_config.cpp test_pbm.cpp test_flowsheet.cpp test_attribution.cpp test_dynamic.cpp test_calibration.cpp test_dem.cpp test_dem_builders.cpp test_dem_interrupt.cpp test_geometry_prep.cpp test_breakage.cpp test_coupling.cpp test_intervals.cpp test_two_way.cpp test_matrix_grid.cpp test_wall_solids.cpp test_rolling.cpp test_study.cpp test_segregation.cpp test_contact_benchmarks.cpp)
target_link_libraries(sintertwin_tests PRIVATE plant calibration dem coupling study GTest::gtest GTest::gtest_main)
# the interruption tests run the program itself (killed, interrupted) and resume it in process
add_dependencies(sintertwin_tests sintertwin)
target_compile_definitions(sintertwin_tests PRIVATE SINTERTWIN_EXE="$<TARGET_FILE:sintertwin>")
target_include_directories(sintertwin_tests PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(sintertwin_tests PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(sintertwin_tests PRIVATE SINTERTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(sintertwin_tests DISCOVERY_TIMEOUT 60)

# the command-line contract (README): usage errors exit with 2, one line saying what is wrong and the
# subcommand's usage; --version names the commit and the dependencies
function(cli_exit name code stderr)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:sintertwin>;${ARGN}" -DCODE=${code} "-DSTDERR=${stderr}"
                                -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
endfunction()

# the program end to end: the default forecast, validation of every shipped flowsheet, schema, bad input
# (the default plant's transfer points are DEM nodes: here with test-sized matrices, in a cache of the build)
add_test(NAME cli_run_default COMMAND sintertwin run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_default --cache ${CMAKE_CURRENT_BINARY_DIR}/cli_default_cache
         --set "transfer_matrix={source: dem, particles: 12, replicates: 2, precision: 0, calibration_impacts: 20}")
add_test(NAME cli_run_default_analytic COMMAND sintertwin run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_default_analytic --set transfer_matrix=analytic)
set_tests_properties(cli_run_default_analytic PROPERTIES PASS_REGULAR_EXPRESSION "return fines +[0-9.]+ t/h")
add_test(NAME cli_schema COMMAND sintertwin schema)
file(GLOB SHIPPED_FLOWSHEETS ${PROJECT_SOURCE_DIR}/configs/plant/*.yaml)
add_test(NAME cli_validate_shipped COMMAND sintertwin validate ${SHIPPED_FLOWSHEETS})
# the shipped studies with their flowsheets (every option's) and the thesis's reference file
file(GLOB SHIPPED_STUDY_FILES ${PROJECT_SOURCE_DIR}/configs/studies/*.yaml)
list(FILTER SHIPPED_STUDY_FILES EXCLUDE REGEX "thesis_reference\\.yaml$")
add_test(NAME cli_validate_studies COMMAND sintertwin validate ${SHIPPED_STUDY_FILES})
set_tests_properties(cli_validate_studies PROPERTIES PASS_REGULAR_EXPRESSION "plant.yaml: ok \\(study")
add_test(NAME cli_bad_input_fails COMMAND sintertwin validate ${PROJECT_SOURCE_DIR}/tests/data/bad_unknown_key.yaml)
set_tests_properties(cli_bad_input_fails PROPERTIES WILL_FAIL TRUE)

# material calibration end to end: the shipped synthetic series is reproduced bit for bit by its spec
# (same seed, same shots), fitted, and a malformed CSV fails with a location and writes nothing
add_test(NAME cli_generate_impact_tests
         COMMAND sintertwin generate-impact-tests ${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.yaml
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_fit/sinter_A_synthetic.csv)
set_tests_properties(cli_generate_impact_tests PROPERTIES FIXTURES_SETUP generated_series)
add_test(NAME cli_generated_series_matches_shipped
         COMMAND ${CMAKE_COMMAND} -E compare_files ${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.csv
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_fit/sinter_A_synthetic.csv)
set_tests_properties(cli_generated_series_matches_shipped PROPERTIES FIXTURES_REQUIRED generated_series)
add_test(NAME cli_fit_material_shipped
         COMMAND sintertwin fit-material ${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.csv --to-sieve --quiet
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_fit/sinter_A_fitted.yaml)
add_test(NAME cli_fit_material_bad_csv
         COMMAND sintertwin fit-material ${PROJECT_SOURCE_DIR}/tests/data/bad_impact_negative_mass.csv
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_fit/bad.yaml)
set_tests_properties(cli_fit_material_bad_csv PROPERTIES WILL_FAIL TRUE FIXTURES_SETUP bad_csv)
add_test(NAME cli_fit_material_bad_csv_message
         COMMAND sintertwin fit-material ${PROJECT_SOURCE_DIR}/tests/data/bad_impact_negative_mass.csv
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_fit/bad.yaml)
set_tests_properties(cli_fit_material_bad_csv_message PROPERTIES
                     PASS_REGULAR_EXPRESSION "bad_impact_negative_mass.csv:4:25: 'column 'm4'': expected a non-negative")
# an output that cannot be written (its report into /proc) fails the command and leaves none of its files behind
cli_exit(cli_fit_material_unwritable_report 1 "cannot open '/proc/.*x.html.tmp.*No such file or directory"
         fit-material ${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.csv --out ${CMAKE_CURRENT_BINARY_DIR}/cli_fit_unwritable/m.yaml
         --report /proc/x.html)
add_test(NAME cli_fit_material_unwritable_report_writes_nothing COMMAND sh -c "! test -e ${CMAKE_CURRENT_BINARY_DIR}/cli_fit_unwritable/m.yaml && ! test -e ${CMAKE_CURRENT_BINARY_DIR}/cli_fit_unwritable/m_levels.csv")
set_tests_properties(cli_fit_material_unwritable_report_writes_nothing PROPERTIES DEPENDS cli_fit_material_unwritable_report)
add_test(NAME cli_fit_material_bad_csv_writes_nothing
         COMMAND sh -c "! test -e ${CMAKE_CURRENT_BINARY_DIR}/cli_fit/bad.yaml && ! test -e ${CMAKE_CURRENT_BINARY_DIR}/cli_fit/bad.html")
set_tests_properties(cli_fit_material_bad_csv_writes_nothing PROPERTIES FIXTURES_REQUIRED bad_csv)

# the DEM from the command line: the Figure 10.4 example scenario and a malformed one
add_test(NAME cli_dem_impact_example COMMAND sintertwin dem ${PROJECT_SOURCE_DIR}/examples/impact_test/impact_test.yaml --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_impact)
set_tests_properties(cli_dem_impact_example PROPERTIES FIXTURES_SETUP dem_impact_out)
# ParaView's own collection reader opens run.pvd (and h5py results.h5): every time step, every part, the
# same particles as results.h5. pvbatch comes with Debian's paraview + python3-paraview (scripts/install-deps.sh).
find_program(SINTERTWIN_PVBATCH pvbatch)
if(SINTERTWIN_PVBATCH)
  add_test(NAME paraview_reads_dem_impact COMMAND ${SINTERTWIN_PVBATCH} --force-offscreen-rendering
           ${CMAKE_CURRENT_SOURCE_DIR}/paraview_reads_run.py ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_impact)
  set_tests_properties(paraview_reads_dem_impact PROPERTIES FIXTURES_REQUIRED dem_impact_out
                       PASS_REGULAR_EXPRESSION "each matches results.h5")
  # fragments appear (2 bodies break into 10) and 2 bodies leave the domain between snapshots
  add_test(NAME cli_dem_paraview_fragments COMMAND sintertwin dem ${PROJECT_SOURCE_DIR}/tests/data/dem/paraview_fragments.yaml
           --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_fragments)
  set_tests_properties(cli_dem_paraview_fragments PROPERTIES FIXTURES_SETUP dem_fragments_out)
  add_test(NAME paraview_reads_dem_fragments COMMAND ${SINTERTWIN_PVBATCH} --force-offscreen-rendering
           ${CMAKE_CURRENT_SOURCE_DIR}/paraview_reads_run.py ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_fragments)
  set_tests_properties(paraview_reads_dem_fragments PROPERTIES FIXTURES_REQUIRED dem_fragments_out
                       PASS_REGULAR_EXPRESSION "each matches results.h5")
else()
  message(WARNING "pvbatch not found: the ParaView reader tests are skipped (scripts/install-deps.sh installs paraview)")
endif()
add_test(NAME cli_dem_bad_scenario COMMAND sintertwin dem ${PROJECT_SOURCE_DIR}/tests/data/dem/bad_unknown_key.yaml --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_bad)
set_tests_properties(cli_dem_bad_scenario PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_schema_dem COMMAND sintertwin schema dem)

# breakage from the command line: a breakage case prints its decisions, calibrate-force writes a file the
# case can read back, calibrate-restitution reaches its target
add_test(NAME cli_dem_breakage COMMAND sintertwin dem ${PROJECT_SOURCE_DIR}/tests/data/dem/breakage/label_only.yaml
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_breakage)
set_tests_properties(cli_dem_breakage PROPERTIES PASS_REGULAR_EXPRESSION "breakage: 9 decisions, [0-9]+ broke")
add_test(NAME cli_calibrate_force COMMAND sintertwin calibrate-force ${PROJECT_SOURCE_DIR}/tests/data/dem/breakage/label_only.yaml
         --impacts 20 --velocities 6,12 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_calibration/force.yaml)
set_tests_properties(cli_calibrate_force PROPERTIES PASS_REGULAR_EXPRESSION "power law: a = [0-9.]+ N s/m")
add_test(NAME cli_calibrate_restitution COMMAND sintertwin calibrate-restitution
         ${PROJECT_SOURCE_DIR}/examples/impact_test/impact_test.yaml --template 40_sinterC --target 0.4 --impacts 10 --quiet)

# the coupling from the command line: a DEM matrix built into an empty cache, then read from it by run
add_test(NAME cli_matrices_build COMMAND ${CMAKE_COMMAND} -E env sh -c
         "rm -rf ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_cache && $<TARGET_FILE:sintertwin> matrices ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml --cache ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_cache")
set_tests_properties(cli_matrices_build PROPERTIES PASS_REGULAR_EXPRESSION "tp +free_drop +[0-9]+ +[0-9]+ .* built" FIXTURES_SETUP dem_cache)
add_test(NAME cli_run_reads_dem_cache COMMAND sintertwin run ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml
         --cache ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_cache --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_run)
set_tests_properties(cli_run_reads_dem_cache PROPERTIES PASS_REGULAR_EXPRESSION "tp +free_drop .* cache" FIXTURES_REQUIRED dem_cache)
# the forecast's 95 % intervals from bootstrap draws of the DEM matrix's fed particles
add_test(NAME cli_run_dem_intervals COMMAND sintertwin run ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml
         --cache ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_cache --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_run_intervals)
set_tests_properties(cli_run_dem_intervals PROPERTIES PASS_REGULAR_EXPRESSION "95 % intervals \\(400 bootstrap draws of the DEM matrices of tp, seed 1\\)\n  return fines +[0-9.]+ t/h  \\[[0-9.]+, [0-9.]+\\]"
                     FIXTURES_REQUIRED dem_cache FIXTURES_SETUP dem_run_intervals)
# its report: the impact spectra of the DEM node (chart and table), error bars; forecast.json carries both
add_test(NAME cli_run_dem_report COMMAND ${CMAKE_COMMAND} -E cat ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_run_intervals/report.html
         ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_run_intervals/forecast.json)
set_tests_properties(cli_run_dem_report PROPERTIES FIXTURES_REQUIRED dem_run_intervals PASS_REGULAR_EXPRESSION
                     "class=\"error-bar\".*Impact energy spectra.*<svg class=\"spectrum\".*receiving_steel \\([0-9.]+ per particle\\).*\"intervals\": \\{.*\"impact_spectrum\": \\{\"edges_j_per_kg\": \\[0.1, ")
# the device comparison at a node: every option in the table with its interval and a verdict; the DEM one
# builds each device's matrix (test-sized); usage errors exit with 2 before any DEM run
add_test(NAME cli_compare_devices_dem COMMAND sintertwin compare ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml --node tp
         --device free_drop --device "chute_baffle:baffle_drop=1 m" --cache ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_cache
         --set "tp.matrix={source: dem, particles: 12, replicates: 2, precision: 0, calibration_impacts: 20}"
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_compare_devices)
set_tests_properties(cli_compare_devices_dem PROPERTIES FIXTURES_REQUIRED dem_cache FIXTURES_SETUP compare_devices PASS_REGULAR_EXPRESSION
                     "free_drop +[0-9.]+ +\\[[0-9.]+, [0-9.]+\\] +[0-9.]+ +\\[[0-9.]+, [0-9.]+\\].*chute_baffle:baffle_drop=1 m +[0-9.]+ +\\[.*Verdicts.*Results written to")
add_test(NAME cli_compare_devices_files COMMAND ${CMAKE_COMMAND} -E cat ${CMAKE_CURRENT_BINARY_DIR}/cli_compare_devices/compare.csv
         ${CMAKE_CURRENT_BINARY_DIR}/cli_compare_devices/compare.html)
set_tests_properties(cli_compare_devices_files PROPERTIES FIXTURES_REQUIRED compare_devices
                     PASS_REGULAR_EXPRESSION "\"free_drop\",tp,.*\"chute_baffle:baffle_drop=1 m\",tp,.*class=\"error-bar\"")
cli_exit(cli_compare_devices_one_option 2 "at least two devices" compare ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml --node tp --device free_drop)
cli_exit(cli_compare_devices_unknown_node 2 "'tpx' is not a transfer point .* \\(its transfer points: tp\\)" compare
         ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml --node tpx --device free_drop --device rock_box)
cli_exit(cli_compare_devices_unknown_key 2 "units\\[1\\].device.rpm': expected a known key" compare
         ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml --node tp --device free_drop --device cross_flow_turbine:rpm=30 --set tp.matrix=analytic)
# the MPI farm: 2 ranks give a serial run's matrix files bit for bit; a failing node stops every rank
add_test(NAME mpi_farm_two_ranks COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi_farm.sh $<TARGET_FILE:sintertwin> ${PROJECT_SOURCE_DIR}
                                         ${CMAKE_CURRENT_BINARY_DIR}/mpi_farm)
set_tests_properties(mpi_farm_two_ranks PROPERTIES PROCESSORS 2 PASS_REGULAR_EXPRESSION "mpi farm: ok")
if(SINTERTWIN_SANITIZE)
  # Open MPI does not free what its plugins allocate before MPI_Finalize unloads them (LeakSanitizer reports
  # some 120 kB per rank in libmpi and unloaded modules, stacks that no suppression can name); the MPI run's
  # address and undefined-behaviour checks stay on, its leak check is off (every other test keeps it)
  set_tests_properties(mpi_farm_two_ranks PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
# a what-if variant whose DEM node changes device builds the variant's own matrix (cached) and compares
add_test(NAME cli_compare_variant_dem COMMAND sintertwin compare ${PROJECT_SOURCE_DIR}/tests/data/coupling/free_drop.yaml
         --cache ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_cache
         --variant "flowscrape:tp.device=dynamic_chute,tp.surface=conveyor_belt,tp.feed_speed=1.6 m/s,tp.receiving_speed=2 m/s,tp.matrix={source: dem, particles: 12, replicates: 2, precision: 0, calibration_impacts: 20}")
set_tests_properties(cli_compare_variant_dem PROPERTIES PASS_REGULAR_EXPRESSION "flowscrape" FIXTURES_REQUIRED dem_cache)
add_test(NAME cli_schema_lists_dem_source COMMAND sintertwin schema units)
set_tests_properties(cli_schema_lists_dem_source PROPERTIES PASS_REGULAR_EXPRESSION "smallest_breakable")

cli_exit(cli_usage_missing_argument 2 "error: file is required\nUsage: sintertwin run" run)
cli_exit(cli_usage_unknown_option 2 "not expected: --bogus" run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml --bogus)
cli_exit(cli_usage_bad_number 2 "--hours: 'abc' is not a number" run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml --hours abc)
cli_exit(cli_usage_unknown_command 2 "unknown command 'rnu' \\(did you mean 'run'\\?\\)" rnu x.yaml)
cli_exit(cli_usage_no_command 2 "A subcommand is required" "")
cli_exit(cli_config_error 2 "bad_duplicate_key.yaml:6:61" validate ${PROJECT_SOURCE_DIR}/tests/data/bad_duplicate_key.yaml)
add_test(NAME cli_version COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:sintertwin>;--version" -DCODE=0
                                  "-DSTDOUT=sintertwin [0-9.]+ \\(git [^,]+, [A-Za-z]+ build\\).*Eigen 3.*SUNDIALS.*HDF5"
                                  -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
# --set: an error in an overridden value names the option; a documented section absent from the file is created
cli_exit(cli_set_error_names_the_option 2 "error: --set tp_1.drop_height=abc: 'units\\[5\\].drop_height': expected a length"
         run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml --set transfer_matrix=analytic --set tp_1.drop_height=abc)
cli_exit(cli_set_unknown_section 2 "--set stedy.tolerance=1e-3: 'stedy.tolerance': expected a unit name or top-level key \\(closest: 'steady'\\)"
         run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml --set stedy.tolerance=1e-3)
cli_exit(cli_set_absent_section 0 "" run ${PROJECT_SOURCE_DIR}/configs/plant/default.yaml --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/cli_set_section
         --set transfer_matrix=analytic --set steady.tolerance=1e-3 --set economics.return_fines_cost=25)
# validate recognises every file type the program reads, or says which command checks it
add_test(NAME cli_validate_every_type
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:sintertwin>;validate;${PROJECT_SOURCE_DIR}/configs/plant/default.yaml;${PROJECT_SOURCE_DIR}/examples/impact_test/impact_test.yaml;${PROJECT_SOURCE_DIR}/configs/materials/sinter_A.yaml;${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.yaml;${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.csv;${PROJECT_SOURCE_DIR}/configs/dem/thesis_ch10.yaml"
                 -DCODE=0 "-DSTDOUT=ok \\(flowsheet.*ok \\(DEM scenario.*ok \\(material.*ok \\(impact-test generator.*ok \\(impact-test CSV, 1238 shots.*a DEM parameter file"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
cli_exit(cli_validate_csv_error 2 "bad_impact_negative_mass.csv:4:25" validate ${PROJECT_SOURCE_DIR}/tests/data/bad_impact_negative_mass.csv)
cli_exit(cli_validate_dem_error 2 "bad_gravity.yaml:5:10" validate ${PROJECT_SOURCE_DIR}/tests/data/dem/bad_gravity.yaml)
# --restart into the output directory of the first part would overwrite it: refused
add_test(NAME cli_dem_first_part COMMAND sintertwin dem ${PROJECT_SOURCE_DIR}/examples/impact_test/impact_test.yaml --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_part1)
set_tests_properties(cli_dem_first_part PROPERTIES FIXTURES_SETUP dem_part1)
# particles placed into each other or into a wall: located at the factory, before anything runs or is written
cli_exit(cli_dem_initial_overlap 2 "bad_initial_overlap.yaml:14:5: 'factories\\[0\\]': expected particles that do not overlap at the start.*found particle 1 .* and particle 3"
         dem ${PROJECT_SOURCE_DIR}/tests/data/dem/bad_initial_overlap.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_overlap)
cli_exit(cli_dem_initial_wall_overlap 2 "bad_initial_wall_overlap.yaml:14:5: .*and wall 'plate'"
         dem ${PROJECT_SOURCE_DIR}/tests/data/dem/bad_initial_wall_overlap.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_overlap)
add_test(NAME cli_dem_initial_overlap_writes_nothing COMMAND sh -c "! test -e ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_overlap")
set_tests_properties(cli_dem_initial_overlap_writes_nothing PROPERTIES DEPENDS "cli_dem_initial_overlap;cli_dem_initial_wall_overlap")
# an output that cannot fit on the disk is refused before the first step, with the estimate, and nothing is written
cli_exit(cli_dem_output_too_large 1 "the output would not fit: up to 1e\\+04 particles.*MB are free on the disk"
         dem ${PROJECT_SOURCE_DIR}/tests/data/dem/huge_output.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_huge)
add_test(NAME cli_dem_output_too_large_writes_nothing COMMAND sh -c "! test -e ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_huge")
set_tests_properties(cli_dem_output_too_large_writes_nothing PROPERTIES DEPENDS cli_dem_output_too_large)
# a restart into its own output directory appends: the results hold both parts (Interrupt.* checks the contents)
add_test(NAME cli_dem_restart_into_its_own_output COMMAND ${CMAKE_COMMAND}
         "-DCMD=$<TARGET_FILE:sintertwin>;dem;${PROJECT_SOURCE_DIR}/examples/impact_test/impact_test.yaml;--out;${CMAKE_CURRENT_BINARY_DIR}/cli_dem_part1;--restart;${CMAKE_CURRENT_BINARY_DIR}/cli_dem_part1/results.h5"
         -DCODE=0 "-DSTDOUT=restart: extends a finished run from t = 0.006 s by 0.006 s.*13 snapshots"
         -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
set_tests_properties(cli_dem_restart_into_its_own_output PROPERTIES FIXTURES_REQUIRED dem_part1)
cli_exit(cli_fit_bad_e_max 2 "--e-max -5: expected a positive energy" fit-material ${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.csv
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_fit_bad/m.yaml --e-max -5)
cli_exit(cli_fit_bad_min_shots 2 "--min-shots: Value 0 not in range 1 to" fit-material ${PROJECT_SOURCE_DIR}/configs/impact_tests/sinter_A_synthetic.csv
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_fit_bad/m.yaml --min-shots 0)
# a restart file that is not HDF5: one line, no HDF5 error stack
cli_exit(cli_dem_restart_not_hdf5 1 "^error: HDF5: '[^']+' is not an HDF5 file \\(H5Fis_hdf5\\)\n$"
         dem ${PROJECT_SOURCE_DIR}/examples/impact_test/impact_test.yaml --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/cli_dem_not_hdf5
         --restart ${PROJECT_SOURCE_DIR}/tests/data/bad_yaml.yaml)
cli_exit(cli_set_absent_top_key 0 "" run ${PROJECT_SOURCE_DIR}/configs/plant/bunker_week.yaml --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_set_top_key --set transfer_matrix=analytic)

# geometry preparation with CGAL: a template from a scan, degenerate scans refused, wall meshes checked
add_test(NAME cli_shape_from_scan COMMAND sintertwin shape ${PROJECT_SOURCE_DIR}/tests/data/shape/rock_scan.ply --faces 100
         --density 3300 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_shape/rock.stl)
set_tests_properties(cli_shape_from_scan PROPERTIES PASS_REGULAR_EXPRESSION "simplified to (9[0-9]|100) triangles.*d_min 2[45]\\.")
cli_exit(cli_shape_flat_scan 2 "flat_scan.xyz: expected points that enclose a solid, found the 300 points are flat"
         shape ${PROJECT_SOURCE_DIR}/tests/data/shape/flat_scan.xyz --out ${CMAKE_CURRENT_BINARY_DIR}/cli_shape/flat.stl)
cli_exit(cli_check_mesh_defects 2 "wall_defects.stl: expected a wall mesh without defects.*cut each other: 6 and 11, 7 and 11"
         check-mesh ${PROJECT_SOURCE_DIR}/tests/data/shape/wall_defects.stl)
add_test(NAME cli_check_mesh_repair COMMAND sintertwin check-mesh ${PROJECT_SOURCE_DIR}/tests/data/shape/wall_repairable.stl
         --repair ${CMAKE_CURRENT_BINARY_DIR}/cli_shape/repaired.stl)
set_tests_properties(cli_check_mesh_repair PROPERTIES PASS_REGULAR_EXPRESSION "turned 1 triangle.*Written .*repaired.stl \\(8 triangles\\)")

# a shape library per size class of Table 5.1: the means printed against the table's, bad options refused
add_test(NAME cli_shape_library COMMAND sintertwin shape-library --class 25-40 --count 10 --density "1470 kg/m3"
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_shape_library)
set_tests_properties(cli_shape_library PROPERTIES PASS_REGULAR_EXPRESSION
                     "25-40_10 .*\nmean +27\\.10 +31\\.30 +35\\.20 .*\nTable 5\\.1 +27\\.10 +31\\.30 +35\\.20.*Written 10 STL files")
cli_exit(cli_shape_library_bad_class 2 "--class: 6-10 not in \\{6\\.3-10,10-16,16-25,25-40,40-50\\}"
         shape-library --class 6-10 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_shape_library_bad)
cli_exit(cli_shape_library_bad_density 2 "--density: expected a density such as '1470 kg/m3', found unit 'm' is not a unit of density"
         shape-library --class 6.3-10 --density "2 m" --out ${CMAKE_CURRENT_BINARY_DIR}/cli_shape_library_bad)

# bench-drop's windows of ../shared/peers: the peers' summary line; --window and --steps exclude each other
add_test(NAME cli_bench_drop_window COMMAND sintertwin bench-drop -N 8 --window A --shape poly200)
set_tests_properties(cli_bench_drop_window PROPERTIES PASS_REGULAR_EXPRESSION
                     "^sintertwin polyhedra N=8 faces=200 steps=6000 threads=1 wall_s=[0-9.]+ particle_steps_per_s=[0-9.e+]+ contacts_end=")
cli_exit(cli_bench_drop_window_and_steps 2 "--steps excludes --window" bench-drop --window C --steps 10)
# --timing: the phase table after the summary line, ending with the total and the share on one thread
add_test(NAME cli_bench_drop_timing COMMAND sintertwin bench-drop -N 20 --steps 400 --timing)
set_tests_properties(cli_bench_drop_timing PROPERTIES PASS_REGULAR_EXPRESSION
                     "wall_s=[^\n]*\nphase +seconds +share +on threads\npair list[^\n]+partly\n.*pair narrow phase \\+ continuing laws +[0-9.]+ +[0-9.]+% +yes\n.*total \\(share: the phases on one thread\\) +[0-9.]+ +[0-9.]+%")

# the angle-of-repose example's options: section 7.3's capped spheres run (a 10-body toy, the line printed),
# a bad value is a usage error (exit 2) naming the option
add_test(NAME example_angle_of_repose_capped COMMAND angle_of_repose --sample 10 --shape sphere --rotation capped --mu-s 0.15
         --rolling none --model hertz_mindlin)
set_tests_properties(example_angle_of_repose_capped PROPERTIES PASS_REGULAR_EXPRESSION
                     "10 bodies \\(sphere, rotation capped\\), hertz_mindlin, no rolling friction, mu_s 0.15, seed 7, pile radius [0-9]+ mm: cone angle")
add_test(NAME example_angle_of_repose_bad_rotation COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:angle_of_repose>;--rotation;sometimes" -DCODE=2
         "-DSTDERR=--rotation expects free or capped, found 'sometimes'" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)

# the shipped studies (configs/studies) in small versions: 36 breakable particles per option, one breakage
# level, the force calibration with 20 impacts per speed; each writes its report; then the validation page
# of two is assembled from their cached matrices (the same keys: nothing is built again)
set(STUDY_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli_study)
file(REMOVE_RECURSE ${STUDY_OUT})
set(STUDY_SMALL --cache ${STUDY_OUT}/cache --matrix particles=36 --matrix levels=1 --matrix calibration_impacts=20
    --set "transfer_matrix={source: dem, particles: 12, replicates: 2, precision: 0, calibration_impacts: 20}")
# the turbine and the plant in two of their options (a turbine at 5 rpm holds its stream for seconds; the
# plant's options rebuild the points downstream of the one they change)
set(STUDY_OPTIONS_conveying "")
set(STUDY_OPTIONS_shatter "")
set(STUDY_OPTIONS_turbine --options "no turbine" --options "30 rpm")
set(STUDY_OPTIONS_plant --options "as built" --options "tp_1 FlowScrape")
foreach(study conveying turbine shatter plant)
  add_test(NAME cli_study_${study}_small COMMAND sintertwin study ${PROJECT_SOURCE_DIR}/configs/studies/${study}.yaml ${STUDY_SMALL}
           ${STUDY_OPTIONS_${study}} --quiet --out ${STUDY_OUT}/${study})
  set_tests_properties(cli_study_${study}_small PROPERTIES FIXTURES_SETUP study_small RESOURCE_LOCK study_cache)
endforeach()
add_test(NAME cli_study_validation_page COMMAND sintertwin study ${PROJECT_SOURCE_DIR}/configs/studies/conveying.yaml
         ${PROJECT_SOURCE_DIR}/configs/studies/shatter.yaml ${STUDY_SMALL} --out ${STUDY_OUT}/page
         --validation-page ${STUDY_OUT}/validation.md)
# read from the cache: every option's node is 'cache' in the DEM table, none 'built'
set_tests_properties(cli_study_validation_page PROPERTIES FIXTURES_REQUIRED study_small FIXTURES_SETUP study_page RESOURCE_LOCK study_cache
                     PASS_REGULAR_EXPRESSION "Results written to .*/page/shatter/" FAIL_REGULAR_EXPRESSION " built +[0-9]")
add_test(NAME cli_study_validation_page_contents COMMAND ${CMAKE_COMMAND} -DFILE=${STUDY_OUT}/validation.md
         "-DTEXTS=# Validation: the thesis's cases against ours;| study | agrees | disagrees | inconclusive | not compared |;| Conveying trials;## Conveying trials;## Shatter test;| **"
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_file.cmake)
set_tests_properties(cli_study_validation_page_contents PROPERTIES FIXTURES_REQUIRED study_page)
foreach(study conveying turbine shatter plant)
  foreach(out study.h5 study.csv study.html validation.md)
    list(APPEND STUDY_FILES ${STUDY_OUT}/${study}/${out})
  endforeach()
endforeach()
add_test(NAME cli_study_outputs_written COMMAND ${CMAKE_COMMAND} -E sha256sum ${STUDY_FILES})
set_tests_properties(cli_study_outputs_written PROPERTIES FIXTURES_REQUIRED study_small)
# a bunker cycle with the segregation profile from a small DEM of its filling through the turbine and of its
# discharge through the outlet: the discharge PSD series in the time series, the profile, its pile and the
# scenario in the cache (80 spheres: one 50 mm sphere left on a blade is 15 % of the charge, and one still tumbling off
# the blades keeps the pile from settling for a few seconds)
add_test(NAME cli_run_bunker_cycle_small COMMAND sintertwin run ${PROJECT_SOURCE_DIR}/configs/plant/bunker_cycle.yaml --hours 2.5 --quiet
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bunker_cycle --cache ${CMAKE_CURRENT_BINARY_DIR}/cli_bunker_cycle_cache
         --set "bunker.segregation={source: dem, particles: 80, replicates: 1, turbine: true, fill_time: 1 s, settle_time: 5 s, bins: 4, retained_limit: 40 %}")
set_tests_properties(cli_run_bunker_cycle_small PROPERTIES FIXTURES_SETUP bunker_cycle)
add_test(NAME cli_run_bunker_cycle_series COMMAND ${CMAKE_COMMAND} -DFILE=${CMAKE_CURRENT_BINARY_DIR}/cli_bunker_cycle/timeseries.csv
         "-DTEXTS=bunker.discharge_100mm_pct;bunker.discharge_16mm_pct;bunker.discharge_6.3mm_pct" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_file.cmake)
set_tests_properties(cli_run_bunker_cycle_series PROPERTIES FIXTURES_REQUIRED bunker_cycle)
add_test(NAME cli_schema_segregation COMMAND sintertwin schema units)
set_tests_properties(cli_schema_segregation PROPERTIES PASS_REGULAR_EXPRESSION "segregation sources.*mixed.*file.*dem: the DEM of the bunker's filling.*crater_angle")
