# ctest install.consumer: installs the build tree into a fresh prefix, checks what is there, builds
# tests/consumer/ against it with find_package(agglofit) and runs it on inputs whose answers are
# known by construction.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK=... -DVERSION=... [-DCXX=...] [-DLAUNCHER=...]
#         [-DLINK_FLAGS=...] [-DPYTHON=... -DPYTHON_DIR=...] -P consumer.cmake
# LINK_FLAGS: what a program linking the installed libraries needs besides them (the instrumented
# tree's sanitizer runtimes).
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    string(JOIN " " command ${ARGN})
    message(FATAL_ERROR "${command}: exit ${status}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

foreach(f bin/agglofit lib/libagglofit_engine.a lib/libagglofit_protocol.a lib/libagglofit_calibration.a
          include/agglofit/engine/simulation.h include/agglofit/engine/laws/parallel_bond.h
          include/agglofit/protocol/scenario.h include/agglofit/calibration/curves.h
          include/agglofit/calibration/gap/diagnosis.h
          lib/cmake/agglofit/agglofitConfig.cmake lib/cmake/agglofit/agglofitConfigVersion.cmake
          lib/cmake/agglofit/agglofitTargets.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()

run(${prefix}/bin/agglofit --version)
if(NOT out MATCHES "^agglofit ${VERSION} \\(git ")
  message(FATAL_ERROR "installed agglofit --version: expected 'agglofit ${VERSION} (git ...)', got '${out}'")
endif()

# The inputs: 1234 particles; a curve of 25 rows (dL/D = 0.001 k) rising by 0.1 MPa per row to 1.5 MPa at row 16, then
# falling: its peak is 1.5e6 Pa.
file(WRITE ${WORK}/scenario.json "{\"sample\": {\"particles\": 1234}}\n")
set(csv "dLD,sigma1_MPa\n")
foreach(k RANGE 0 24)
  if(k LESS_EQUAL 15)
    math(EXPR tenths "${k}")
  else()
    math(EXPR tenths "30 - ${k}")
  endif()
  math(EXPR whole "${tenths} / 10")
  math(EXPR frac "${tenths} % 10")
  if(k LESS 10)
    set(dld "0.00${k}")
  else()
    set(dld "0.0${k}")
  endif()
  string(APPEND csv "${dld},${whole}.${frac}\n")
endforeach()
file(WRITE ${WORK}/curve.csv "${csv}")

set(configure ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(CXX)
  list(APPEND configure -DCMAKE_CXX_COMPILER=${CXX})
endif()
if(LAUNCHER)
  list(APPEND configure -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
if(LINK_FLAGS)
  list(APPEND configure -DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS})
endif()
run(${configure})
run(${CMAKE_COMMAND} --build ${WORK}/build)
run(${WORK}/build/consumer ${WORK}/scenario.json ${WORK}/curve.csv)
set(expected "particles 1234\nrows 25\npeak_Pa 1500000.0\n")
if(NOT out STREQUAL expected)
  message(FATAL_ERROR "consumer printed\n${out}\nexpected\n${expected}")
endif()
# With the Python module built (PYTHON: its interpreter), the installed package imports from the prefix.
if(PYTHON)
  # A file, not -c: the semicolons of a one-liner would split this script's argument lists.
  file(WRITE ${WORK}/import.py "import agglofit\nprint(agglofit.__file__)\n"
       "print(agglofit.classify('${WORK}/curve.csv')['curves'][0]['features']['peak_MPa'] > 0)\n")
  run(${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR} ${PYTHON} ${WORK}/import.py)
  if(NOT out MATCHES "^${prefix}/${PYTHON_DIR}/agglofit/__init__.py\nTrue\n$")
    message(FATAL_ERROR "the installed Python package: expected it under ${prefix}/${PYTHON_DIR}, got\n${out}")
  endif()
endif()
message(STATUS "installed to ${prefix}; the consumer built against it printed the expected values")
