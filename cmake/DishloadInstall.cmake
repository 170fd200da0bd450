
include(CMakePackageConfigHelpers)

set(DISHLOAD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dishload)
install(TARGETS dishload EXPORT dishloadTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/dishload DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT dishloadTargets NAMESPACE dishload:: DESTINATION ${DISHLOAD_CMAKE_DIR})
string(REPLACE ";" " " DISHLOAD_PCL_COMPONENTS "${DISHLOAD_PCL_COMPONENTS}")
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/dishloadConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/dishloadConfig.cmake
                              INSTALL_DESTINATION ${DISHLOAD_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dishloadConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dishloadConfig.cmake ${PROJECT_BINARY_DIR}/dishloadConfigVersion.cmake
        DESTINATION ${DISHLOAD_CMAKE_DIR})
if(TARGET dishload_apps)
  # apps install themselves in apps/CMakeLists.txt
endif()
