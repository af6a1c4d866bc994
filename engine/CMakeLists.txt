add_library(agglofit_engine
  src/psd.cpp
  src/model.cpp
  src/json_reader.cpp
  src/input_file.cpp
  src/json_file.cpp
  src/particles.cpp
  src/pair_index.cpp
  src/neighbour_list.cpp
  src/walls.cpp
  src/bonds.cpp
  src/bond_formation.cpp
  src/simulation.cpp
  src/thread_governor.cpp
  src/time_step_guard.cpp
  src/observables.cpp
  src/checkpoint.cpp
  src/file_publish.cpp
  src/file_lock.cpp
  src/output_folder.cpp
  src/checkpoint_checks.cpp
  src/vtk_writer.cpp
  src/lammps_data.cpp
  src/model_config.cpp
  src/packing.cpp
  src/contact_forces.cpp
  src/memory_use.cpp
)
add_library(agglofit::engine ALIAS agglofit_engine)
target_include_directories(agglofit_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
set_target_properties(agglofit_engine PROPERTIES EXPORT_NAME engine)
target_link_libraries(agglofit_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
# The engine compiles file by file, outside the unity build of the other targets (CMakeLists.txt):
# the step loop's code is then what the benchmarks measured, and the instrumented tree's coverage
# ignorelist (sanitizers/), which the compiler matches against the file it compiles, finds its files.
set_target_properties(agglofit_engine PROPERTIES UNITY_BUILD OFF)
