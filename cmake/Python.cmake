# The Python module `agglofit` (python/, pybind11): AGGLOFIT_PYTHON is ON by default when Python 3's
# development files and pybind11 are found. Debian's interpreter is preferred to whatever `python3`
# comes first on PATH (a pyenv shim has no numpy and no pytest of Debian's packages).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python_FOUND AND pybind11_FOUND)
  set(agglofit_python_default ON)
else()
  set(agglofit_python_default OFF)
endif()
option(AGGLOFIT_PYTHON "Build the Python module (needs Python 3 development files and pybind11)"
       ${agglofit_python_default})
set(AGGLOFIT_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the agglofit Python package, relative to the prefix")
if(AGGLOFIT_PYTHON)
  if(NOT Python_FOUND OR NOT pybind11_FOUND)
    message(FATAL_ERROR "AGGLOFIT_PYTHON needs Python 3 development files and pybind11 "
                        "(Debian: python3-dev pybind11-dev; scripts/deps.sh)")
  endif()
  # The static libraries (and the app's pieces that protocol_outputs.cpp uses) are linked into the
  # module, a shared object. Without semantic interposition the compiler may still inline and call
  # directly inside a library, as without -fPIC.
  foreach(layer agglofit_engine agglofit_protocol agglofit_calibration agglofit_app_pieces)
    set_target_properties(${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(${layer} PRIVATE -fno-semantic-interposition)
  endforeach()
  add_subdirectory(python)
endif()
