add_executable(agglofit main.cpp bench_command.cpp demo_command.cpp)
target_link_libraries(agglofit PRIVATE agglofit::engine CLI11::CLI11)
