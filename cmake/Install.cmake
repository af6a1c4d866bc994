# `cmake --install build --prefix P`: the agglofit command, the three libraries, their public headers
# and the CMake package (find_package(agglofit) gives agglofit::engine, ::protocol, ::calibration).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(AGGLOFIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/agglofit)
install(TARGETS agglofit_engine agglofit_protocol agglofit_calibration agglofit
        EXPORT agglofitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})  # the exported targets' include folder
foreach(layer engine protocol calibration)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT agglofitTargets NAMESPACE agglofit:: DESTINATION ${AGGLOFIT_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/agglofitConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/agglofitConfig.cmake INSTALL_DESTINATION ${AGGLOFIT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/agglofitConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/agglofitConfig.cmake ${PROJECT_BINARY_DIR}/agglofitConfigVersion.cmake
        DESTINATION ${AGGLOFIT_CMAKE_DIR})
