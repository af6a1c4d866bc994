add_library(agglofit_calibration
  src/curves.cpp
  src/parameter_space.cpp
  src/objective.cpp
  src/joint_objective.cpp
  src/fitters.cpp
  src/breakage_mode.cpp
  src/breakage_rule.cpp
  src/curve_csv.cpp
  src/fit_run.cpp
  src/fit_warnings.cpp
  src/plateau_restart.cpp
  src/mode_map.cpp
  src/paper_table.cpp
  src/twins.cpp
  src/farm.cpp
  src/gap/regions.cpp
  src/gap/attribution.cpp
  src/gap/diagnosis.cpp
  src/gap/harness.cpp
)
add_library(agglofit::calibration ALIAS agglofit_calibration)
target_include_directories(agglofit_calibration PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
set_target_properties(agglofit_calibration PROPERTIES EXPORT_NAME calibration)
if(TARGET NLopt::nlopt_cxx)
  set(AGGLOFIT_NLOPT NLopt::nlopt_cxx)
else()
  set(AGGLOFIT_NLOPT NLopt::nlopt)
endif()
target_link_libraries(agglofit_calibration PUBLIC agglofit::protocol PRIVATE ${AGGLOFIT_NLOPT} Ceres::ceres)
if(AGGLOFIT_MPI)
  # Private: farm.cpp is the only file that includes mpi.h.
  target_compile_definitions(agglofit_calibration PRIVATE AGGLOFIT_WITH_MPI)
  target_link_libraries(agglofit_calibration PRIVATE MPI::MPI_CXX)
endif()
