add_executable(agglofit main.cpp bench_command.cpp simulate_command.cpp protocol_outputs.cpp plot.cpp calibration_commands.cpp fit_report.cpp table_command.cpp classify_command.cpp gap_command.cpp gap_report.cpp)
target_link_libraries(agglofit PRIVATE agglofit::engine agglofit::protocol agglofit::calibration CLI11::CLI11)
