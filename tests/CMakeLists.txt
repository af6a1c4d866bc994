include(GoogleTest)
add_executable(agglofit_engine_tests
  laws/hysteretic_normal_test.cpp
  laws/tangential_spring_test.cpp
  laws/rolling_resistance_test.cpp
  laws/parallel_bond_test.cpp
  engine/psd_test.cpp
  engine/neighbour_list_test.cpp
  engine/two_body_test.cpp
  engine/wall_test.cpp
  engine/conservation_test.cpp
  engine/determinism_test.cpp
  engine/checkpoint_test.cpp
  engine/time_step_guard_test.cpp
  engine/model_config_test.cpp
  engine/lammps_data_test.cpp
  engine/vtk_writer_test.cpp
  protocol/scenario_test.cpp
  protocol/tablet_measures_test.cpp
  protocol/protocol_test.cpp
  calibration/curves_test.cpp
  calibration/objective_test.cpp
  calibration/fit_test.cpp
  calibration/fit_resume_test.cpp
  calibration/breakage_mode_test.cpp
)
target_include_directories(agglofit_engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Tests that read files shipped in the repository (data/) find them here.
target_compile_definitions(agglofit_engine_tests PRIVATE AGGLOFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   AGGLOFIT_BINARY="$<TARGET_FILE:agglofit>")
add_dependencies(agglofit_engine_tests agglofit)  # the resume test runs the command line
target_link_libraries(agglofit_engine_tests PRIVATE agglofit::engine agglofit::protocol agglofit::calibration GTest::gtest_main)
# ctest runs test processes side by side: threads that wait passively do not steal the cores.
gtest_discover_tests(agglofit_engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT OMP_WAIT_POLICY=passive)
