# Command-line tools, one folder each (posegraph/, eval/, train_vocabulary/, ...); executables land
# in <build>/bin.
file(GLOB lcv_tool_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS lcv_tool_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
