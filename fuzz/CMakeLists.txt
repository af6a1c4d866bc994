# libFuzzer targets (option AGGLOFIT_FUZZ, clang only; the whole tree is then instrumented with ASan
# and UBSan): one per reader of outside input. scripts/fuzz.sh builds them in build-fuzz/ and runs
# each for a bounded time from its seed corpus in corpus/<target>/.
foreach(target curve_reader scenario_reader checkpoint_reader)
  add_executable(fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(fuzz_${target} PRIVATE agglofit::calibration agglofit::protocol agglofit::engine)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The checkpoint target's seeds come from a real run (make_checkpoint_seeds corpus/checkpoint_reader).
add_executable(make_checkpoint_seeds make_checkpoint_seeds.cpp)
target_link_libraries(make_checkpoint_seeds PRIVATE agglofit::protocol agglofit::engine)
