# The application layer, above lib/ and port/: the onboard application lcv_firmware_demo (setup,
# then a per-frame loop with a deadline) and the command-line tools in tools/ (each in <build>/bin).
add_executable(lcv_firmware_demo src/main.cpp src/demo_outputs.cpp)
target_link_libraries(lcv_firmware_demo PRIVATE lcv::pipeline lcv::evaluation lcv::port_sim
                                                lcv::port_replay lcv::port_v4l2 lcv_compile_options)
target_compile_definitions(lcv_firmware_demo PRIVATE
                           LCV_DEFAULT_VOCABULARY="${LCV_DEFAULT_VOCABULARY}")
# With the test support built, the demo counts heap allocations per stage (allocations_after_init).
if(TARGET lcv_test_support)
  target_link_libraries(lcv_firmware_demo PRIVATE lcv_test_support)
  target_compile_definitions(lcv_firmware_demo PRIVATE LCV_COUNT_ALLOCATIONS)
endif()
install(TARGETS lcv_firmware_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
