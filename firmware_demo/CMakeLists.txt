# The application layer, above lib/ and port/: the onboard application lcv_firmware_demo (issue 7,
# planned) and the command-line tools in tools/ (each in <build>/bin).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
