# Installation: headers, libraries and an exported CMake package, so that a consumer writes
#   find_package(lcv REQUIRED)
#   target_link_libraries(app PRIVATE lcv::lcv)
include(CMakePackageConfigHelpers)

install(TARGETS ${LCV_INSTALLED_TARGETS}
  EXPORT lcvTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(lcv_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/lcv)
install(EXPORT lcvTargets NAMESPACE lcv:: DESTINATION ${lcv_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/lcvConfig.cmake.in
  ${PROJECT_BINARY_DIR}/lcvConfig.cmake INSTALL_DESTINATION ${lcv_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lcvConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lcvConfig.cmake ${PROJECT_BINARY_DIR}/lcvConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/LcvDependencies.cmake
  DESTINATION ${lcv_cmake_dir})
