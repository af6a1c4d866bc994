# The Python package: agglofit/__init__.py over the extension agglofit._core (bindings.cpp). Both land
# in ${CMAKE_CURRENT_BINARY_DIR}/agglofit, so PYTHONPATH=<build>/python imports the build tree's.
# protocol_outputs.cpp: summary.json's values, the same for `agglofit simulate` and run_scenario().
pybind11_add_module(agglofit_python bindings.cpp ${PROJECT_SOURCE_DIR}/app/protocol_outputs.cpp ${PROJECT_SOURCE_DIR}/app/plot.cpp)
target_include_directories(agglofit_python PRIVATE ${PROJECT_SOURCE_DIR}/app)
set_target_properties(agglofit_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/agglofit)
target_link_libraries(agglofit_python PRIVATE agglofit::engine agglofit::protocol agglofit::calibration agglofit_app_pieces)
set(AGGLOFIT_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
configure_file(agglofit/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/agglofit/__init__.py COPYONLY)
install(TARGETS agglofit_python LIBRARY DESTINATION ${AGGLOFIT_PYTHON_INSTALL_DIR}/agglofit)
install(FILES agglofit/__init__.py DESTINATION ${AGGLOFIT_PYTHON_INSTALL_DIR}/agglofit)
