# lcv::port — the platform layer: clock, log and (issue 7) camera interfaces, with sibling
# implementations (linux/ now; v4l2, replay and sim cameras to come). lib/ never includes port/.
add_library(lcv_port STATIC linux/monotonic_clock.cpp linux/log.cpp)
lcv_library_defaults(lcv_port)
target_include_directories(lcv_port PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(DIRECTORY include/lcv/port DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcv)
set(LCV_INSTALLED_TARGETS ${LCV_INSTALLED_TARGETS} lcv_port CACHE INTERNAL "")
