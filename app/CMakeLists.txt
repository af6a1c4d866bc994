# The app's pieces that need no DEM run, in a library of their own so that the tests use them without
# the commands: report.html (report_html.h), the mode map's label places (map_labels.h), the die
# curve's branches (die_branches.h).
add_library(agglofit_app_pieces STATIC report_html.cpp map_labels.cpp die_branches.cpp)
target_include_directories(agglofit_app_pieces PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agglofit_app_pieces PUBLIC agglofit::calibration)

add_executable(agglofit main.cpp wait_policy.cpp bench_command.cpp simulate_command.cpp protocol_outputs.cpp plot.cpp calibration_commands.cpp fit_report.cpp table_command.cpp classify_command.cpp gap_command.cpp gap_report.cpp)
target_link_libraries(agglofit PRIVATE agglofit::engine agglofit::protocol agglofit::calibration agglofit_app_pieces CLI11::CLI11)
# The progress writer of every command (progress_line.h), with the pieces the tests use.
target_sources(agglofit_app_pieces PRIVATE progress_line.cpp)
# agglofit --version and complete.json (app/outputs.h): the version and the git revision, refreshed at
# every build.
add_custom_target(agglofit_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DIN=${PROJECT_SOURCE_DIR}/cmake/version.h.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/version.h -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/version.h)
add_dependencies(agglofit agglofit_version)
target_include_directories(agglofit PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
