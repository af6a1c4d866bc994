# report.html (report_html.h): a library of its own, so that the tests build pages without the commands.
add_library(agglofit_report STATIC report_html.cpp)
target_include_directories(agglofit_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agglofit_report PUBLIC agglofit::calibration)

add_executable(agglofit main.cpp bench_command.cpp simulate_command.cpp protocol_outputs.cpp plot.cpp calibration_commands.cpp fit_report.cpp table_command.cpp classify_command.cpp gap_command.cpp gap_report.cpp)
target_link_libraries(agglofit PRIVATE agglofit::engine agglofit::protocol agglofit::calibration agglofit_report CLI11::CLI11)
