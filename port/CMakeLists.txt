# lcv::port — the platform layer: clock, log and camera interfaces (include/lcv/port/), the Linux
# clock and log, the frame mailbox, the capture thread, the real-time settings, durable files
# (atomic write, bounded read) and the asynchronous log writer (linux/), and the camera
# implementations as siblings, each its own library:
#   v4l2/    lcv::port_v4l2    V4L2 streaming capture (Bumblebee2 Y16, GREY)
#   replay/  lcv::port_replay  KITTI odometry, EuRoC, a folder of raw frames
#   sim/     lcv::port_sim     the software-in-the-loop campus camera
# lib/ never includes port/; port/ may use lib/ (Status, RawFrame, the campus route).
lcv_ubsan_full()  # every UBSan check in the asan build (cmake/LcvCompilerOptions.cmake)
add_library(lcv_port STATIC
  linux/monotonic_clock.cpp linux/log.cpp linux/sd_notify.cpp linux/futex.cpp
  linux/frame_mailbox.cpp linux/capture_thread.cpp linux/realtime.cpp linux/durable_file.cpp
  linux/log_writer.cpp linux/reconnecting_camera.cpp)
lcv_library_defaults(lcv_port)
target_include_directories(lcv_port PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lcv_port PUBLIC lcv::core Threads::Threads)
install(DIRECTORY include/lcv/port DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcv
        PATTERN allocation_counter.hpp EXCLUDE)
set(LCV_INSTALLED_TARGETS ${LCV_INSTALLED_TARGETS} lcv_port CACHE INTERNAL "")

# The counting allocator (include/lcv/port/allocation_counter.hpp): an object library, because
# its malloc/operator new replacements must be part of the executable to interpose. Linked by the
# firmware demo and lcv_eval in every preset and by every test through tests/support; never by a
# library, and not installed.
add_library(lcv_port_allocation_counter OBJECT linux/allocation_counter.cpp)
target_include_directories(lcv_port_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lcv_port_allocation_counter PRIVATE lcv_compile_options)

# lcv_add_port(<name> SOURCES ... DEPENDS ...): the static library lcv_port_<name> (alias
# lcv::port_<name>); its public headers live in include/lcv/port/ beside the interfaces.
function(lcv_add_port name)
  cmake_parse_arguments(arg "" "" "SOURCES;DEPENDS" ${ARGN})
  set(target lcv_port_${name})
  add_library(${target} STATIC ${arg_SOURCES})
  lcv_library_defaults(${target})
  target_link_libraries(${target} PUBLIC lcv_port ${arg_DEPENDS})
  set(LCV_INSTALLED_TARGETS ${LCV_INSTALLED_TARGETS} ${target} CACHE INTERNAL "")
endfunction()

foreach(implementation IN ITEMS v4l2 replay sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${implementation}/CMakeLists.txt)
    add_subdirectory(${implementation})
  endif()
endforeach()
