# The test suite: GoogleTest executables run through CTest, each test labelled `fast` or `slow`.
#   ctest -j2            everything (scripts/test.sh, CI)
#   ctest -j2 -L fast    the fast subset, for every change (scripts/test_fast.sh)
# Tablets that several test processes need are prepared once per ctest run by the setup tests of
# agglofit_test_tablets (fixtures/prepare_tablets.cpp) into ${AGGLOFIT_TEST_TABLETS}; a test that
# reads them requires their fixture (fixtures/shared_tablets.h lists the fixtures and what they hold).
#
# A new test file goes into the sources of the executable of its folder below; its tests get the label
# and fixtures of the agglofit_discover_tests() call whose filter they match:
#   agglofit_unit_tests         fast, no shared tablets (laws, engine, scenario, measures, curves, modes,
#                               the command line on bad input, report.html in headless chromium)
#   agglofit_protocol_tests     fast, may read the shared protocol run (fixture protocol_run)
#   agglofit_calibration_tests  fast, may read the shared loose tablets (fixture loose_tablets); slow:
#                               the twin fits (fixtures twin_packings, twin_all) and the killed fit
# A test that takes more than a few seconds is slow: give its suite a filter of its own.
include(GoogleTest)

set(AGGLOFIT_TEST_TABLETS "${CMAKE_CURRENT_BINARY_DIR}/shared_tablets")

function(agglofit_test_target target)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Tests that read files shipped in the repository (data/) find them here.
  target_compile_definitions(${target} PRIVATE AGGLOFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               AGGLOFIT_BINARY="$<TARGET_FILE:agglofit>"
                                               AGGLOFIT_TEST_TABLETS="${AGGLOFIT_TEST_TABLETS}")
  target_link_libraries(${target} PRIVATE agglofit::engine agglofit::protocol agglofit::calibration OpenMP::OpenMP_CXX)
endfunction()

# agglofit_add_test_executable(NAME SOURCES ...): a GoogleTest executable (tests are added by
# agglofit_discover_tests).
function(agglofit_add_test_executable name)
  add_executable(${name} ${ARGN})
  agglofit_test_target(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
endfunction()

# agglofit_discover_tests(TARGET LABEL fast|slow [FILTER gtest-filter] [FIXTURE fixture]
#                         [ENVIRONMENT var=value] [COST seconds]): the target's tests that match FILTER
# (all by default) as ctest tests with that label, requiring that fixture. gtest_discover_tests passes
# a property's list on as separate words, so each of these takes one value.
# COST: about how long each of these tests runs. ctest -j starts the costliest ready test first; on a
# fresh machine (CI: no CTestCostData.txt yet) the long chains (a twin fixture, then the fits on its
# tablets) would otherwise start only after every fast test, in the order of this file.
function(agglofit_discover_tests target)
  cmake_parse_arguments(ARG "" "LABEL;FILTER;FIXTURE;ENVIRONMENT;COST" "" ${ARGN})
  if(NOT ARG_FILTER)
    set(ARG_FILTER "*")
  endif()
  # ctest runs test processes side by side: threads that wait passively do not steal the cores.
  if(NOT ARG_ENVIRONMENT)
    set(ARG_ENVIRONMENT OMP_WAIT_POLICY=passive)
  endif()
  set(properties LABELS ${ARG_LABEL} ENVIRONMENT ${ARG_ENVIRONMENT})
  if(ARG_COST)
    list(APPEND properties COST ${ARG_COST})
  endif()
  if(ARG_FIXTURE)
    list(APPEND properties FIXTURES_REQUIRED ${ARG_FIXTURE})
  endif()
  gtest_discover_tests(${target} TEST_FILTER "${ARG_FILTER}" DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

# -- the shared tablets
add_executable(agglofit_test_tablets fixtures/prepare_tablets.cpp)
agglofit_test_target(agglofit_test_tablets)

# agglofit_add_fixture(NAME "FIXTURES" LABEL COST ARGS...): a setup test that runs agglofit_test_tablets
# ARGS and sets up those fixtures. One thread per setup process: two of them run side by side.
# COST as for agglofit_discover_tests; a fixture's cost includes the tests waiting for it.
function(agglofit_add_fixture name fixtures label cost)
  add_test(NAME fixture.${name} COMMAND agglofit_test_tablets ${ARGN})
  set_tests_properties(fixture.${name} PROPERTIES FIXTURES_SETUP "${fixtures}" LABELS ${label}
                       ENVIRONMENT OMP_NUM_THREADS=1 COST ${cost})
endfunction()
agglofit_add_fixture(protocol_run protocol_run fast 100 protocol)
agglofit_add_fixture(loose_tablets loose_tablets fast 300 loose)
# twin_all: both twin groups (the across-packing fits need the tablets of one and the curves of the other).
agglofit_add_fixture(twin_packings "twin_packings;twin_all" slow 1000 twin 1)
agglofit_add_fixture(twin_lab twin_all slow 1000 twin 17)

# -- the tests
agglofit_add_test_executable(agglofit_unit_tests
  laws/hysteretic_normal_test.cpp
  laws/tangential_spring_test.cpp
  laws/rolling_resistance_test.cpp
  laws/parallel_bond_test.cpp
  laws/linear_spring_dashpot_test.cpp
  laws/lanes_test.cpp
  engine/psd_test.cpp
  engine/neighbour_list_test.cpp
  engine/two_body_test.cpp
  engine/wall_test.cpp
  engine/conservation_test.cpp
  engine/determinism_test.cpp
  engine/checkpoint_test.cpp
  engine/file_publish_test.cpp
  engine/bond_formation_test.cpp
  engine/bonds_test.cpp
  engine/time_step_guard_test.cpp
  engine/thread_governor_test.cpp
  engine/model_config_test.cpp
  engine/lammps_data_test.cpp
  engine/vtk_writer_test.cpp
  protocol/scenario_test.cpp
  protocol/tablet_measures_test.cpp
  calibration/curves_test.cpp
  calibration/parameter_space_test.cpp
  calibration/paper_table_test.cpp
  calibration/mode_map_test.cpp
  calibration/breakage_mode_test.cpp
  calibration/breakage_rule_test.cpp
  calibration/gap_regions_test.cpp
  calibration/gap_attribution_test.cpp
  calibration/gap_diagnosis_test.cpp
  calibration/farm_test.cpp
  calibration/fitters_test.cpp
  calibration/fit_warnings_test.cpp
  calibration/plateau_restart_test.cpp
  app/bad_input_test.cpp
  app/report_html_test.cpp
  app/plot_layout_test.cpp
  app/output_folder_test.cpp
  app/progress_line_test.cpp
)
add_dependencies(agglofit_unit_tests agglofit)  # the bad-input tests run the command line
target_link_libraries(agglofit_unit_tests PRIVATE agglofit_app_pieces)  # report.html, plot layout
agglofit_discover_tests(agglofit_unit_tests LABEL fast)

# Each effect's tests are in protocol/effects/<name>_test.cpp (picked up here, like the effects'
# sources in protocol/CMakeLists.txt).
file(GLOB effect_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/protocol/effects/*_test.cpp)
agglofit_add_test_executable(agglofit_protocol_tests
  protocol/protocol_test.cpp
  protocol/bonded_stage_test.cpp
  protocol/effects_test.cpp
  ${effect_tests}
)
agglofit_discover_tests(agglofit_protocol_tests LABEL fast FIXTURE protocol_run)

agglofit_add_test_executable(agglofit_calibration_tests
  calibration/objective_test.cpp
  calibration/fit_test.cpp
  calibration/fit_resume_test.cpp
  calibration/gap_harness_test.cpp
  calibration/twins_test.cpp
  calibration/degenerate_fit_test.cpp
  calibration/command_outputs_test.cpp
  calibration/paper_table_packings_test.cpp
)
add_dependencies(agglofit_calibration_tests agglofit)  # the resume test runs the command line
agglofit_discover_tests(agglofit_calibration_tests LABEL fast FILTER "-TwinFit.*:FitResume.*:GapCheck.*:Synth.*" FIXTURE loose_tablets)
# The twin fits on one tablet: one thread per process (two of them share the two cores under ctest -j2).
# The across-packing fits run their 16 tablets one per thread on all threads: the one that ends last
# has the machine to itself.
agglofit_discover_tests(agglofit_calibration_tests LABEL slow FILTER "TwinFit.*:-TwinFit.*OtherPackings*"
                        FIXTURE twin_packings ENVIRONMENT OMP_NUM_THREADS=1 COST 100)
agglofit_discover_tests(agglofit_calibration_tests LABEL slow FILTER "TwinFit.*OtherPackings*" FIXTURE twin_all COST 350)
agglofit_discover_tests(agglofit_calibration_tests LABEL slow FILTER "FitResume.*" FIXTURE loose_tablets COST 60)
# The small gap-check harness on the shared twin tablets: one thread, beside the other slow tests.
agglofit_discover_tests(agglofit_calibration_tests LABEL slow FILTER "GapCheck.*" FIXTURE twin_all ENVIRONMENT OMP_NUM_THREADS=1
                        COST 400)

# synth's replacement of tablets that slid, on the shared lab tablets (their bonded stage only).
agglofit_discover_tests(agglofit_calibration_tests LABEL slow FILTER "Synth.*" FIXTURE twin_all ENVIRONMENT OMP_NUM_THREADS=1
                        COST 20)

# -- install and package (tests/install/): `agglofit --version`, and a project outside the tree built
# against a fresh install with find_package(agglofit).
add_test(NAME install.version
         COMMAND ${CMAKE_COMMAND} -DAGGLOFIT=$<TARGET_FILE:agglofit> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/install/version.cmake)
add_test(NAME install.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_consumer -DVERSION=${PROJECT_VERSION}
                 -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 "$<$<BOOL:${AGGLOFIT_FUZZ}>:-DLINK_FLAGS=-fsanitize=address,undefined>"
                 "$<$<BOOL:${AGGLOFIT_PYTHON}>:-DPYTHON=${Python_EXECUTABLE}>"
                 -DPYTHON_DIR=${AGGLOFIT_PYTHON_INSTALL_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer.cmake)
set_tests_properties(install.version install.consumer PROPERTIES LABELS fast)

# -- the Python module (tests/python/, pytest): the build tree's package, Debian's interpreter.
if(AGGLOFIT_PYTHON)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES LABELS fast
                       ENVIRONMENT "PYTHONPATH=${AGGLOFIT_PYTHON_PACKAGE_DIR};AGGLOFIT_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_WAIT_POLICY=passive")
endif()

# The evaluation farm over MPI (AGGLOFIT_MPI): a small fit without mpirun and on 2 and 4 ranks of
# mpirun --oversubscribe, the table's sweep on 3, a two-case gap-check on 2 and its rerun after a
# mimicked kill (~3 min of CPU in all), on
# the loose tablets' scenario.
if(AGGLOFIT_MPI)
  agglofit_add_test_executable(agglofit_mpi_tests mpi/farm_fit_test.cpp)
  target_compile_definitions(agglofit_mpi_tests PRIVATE AGGLOFIT_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(agglofit_mpi_tests agglofit)
  agglofit_discover_tests(agglofit_mpi_tests LABEL slow FIXTURE loose_tablets ENVIRONMENT OMP_NUM_THREADS=1 COST 50)
endif()
