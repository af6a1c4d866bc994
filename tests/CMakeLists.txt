add_executable(agglofit_tests test_main.cpp)
