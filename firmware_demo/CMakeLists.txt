# The application layer, above lib/ and port/: the onboard application lcv_firmware_demo (setup,
# then a per-frame loop with a deadline) and the command-line tools in tools/ (each in <build>/bin).
add_executable(lcv_firmware_demo src/main.cpp src/demo_outputs.cpp src/checkpoint.cpp)
target_link_libraries(lcv_firmware_demo PRIVATE lcv::pipeline lcv::evaluation lcv::port_sim
                                                lcv::port_replay lcv::port_v4l2 lcv_compile_options)
target_compile_definitions(lcv_firmware_demo PRIVATE
                           LCV_DEFAULT_VOCABULARY="${LCV_DEFAULT_VOCABULARY}"
                           LCV_OPENCV_VOCABULARY="${LCV_OPENCV_VOCABULARY}")
# The demo counts heap allocations per stage (allocations_after_init) with port/'s counting
# allocator, in every preset; it links no test code. (LCV_COUNT_ALLOCATIONS stays defined for the
# #if blocks of src/main.cpp, which predate the counter being always there.)
target_link_libraries(lcv_firmware_demo PRIVATE lcv_port_allocation_counter)
target_compile_definitions(lcv_firmware_demo PRIVATE LCV_COUNT_ALLOCATIONS)
install(TARGETS lcv_firmware_demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES config/campus.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/lcv)

# The service (docs/deployment.md, section 6): the systemd unit into <prefix>/lib/systemd/system
# and the configuration into <sysconfdir>/lcv/lcv.yaml (/etc/lcv with the prefix /usr), both with
# the paths of the install itself, decided at install time (deploy/install_deploy.cmake).
set(LCV_INSTALL_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING
    "Where cmake --install puts lcv-firmware.service (relative: under the prefix)")
install(CODE "
  set(LCV_DEPLOY_SOURCE_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")
  set(LCV_DEPLOY_BINARY_DIR \"${CMAKE_CURRENT_BINARY_DIR}\")
  set(LCV_DEPLOY_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(LCV_DEPLOY_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
  set(LCV_DEPLOY_UNITDIR \"${LCV_INSTALL_SYSTEMD_UNITDIR}\")")
install(SCRIPT deploy/install_deploy.cmake)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()

# The demo end to end (through qemu-aarch64 in the cross build): the simulated campus, and the real
# EuRoC excerpt by replay. Short runs: correctness, not timing (docs/timing_budget.md has those).
if(LCV_BUILD_TESTS)
  set(demo_check ${PROJECT_SOURCE_DIR}/tests/firmware_demo/check_demo.cmake)
  # Under the sanitizers and qemu (10-30x slower) the runs are shorter: the checks are about the
  # outputs and the report's keys, which 30 frames exercise as well as 150 (under qemu the 60-frame
  # campus run was the second-longest test, 108 s).
  if(LCV_SANITIZE OR CMAKE_CROSSCOMPILING)
    set(demo_sim_frames 30)
    set(demo_euroc_frames 20)
  else()
    set(demo_sim_frames 150)
    set(demo_euroc_frames 95)
  endif()
  add_test(NAME FirmwareDemo.SimulatedCampus
           COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:lcv_firmware_demo>
                   "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DOUT=${CMAKE_BINARY_DIR}/demo_sim
                   -DFRAMES=${demo_sim_frames} -DGROUND_TRUTH=ON
                   "-DARGS=--source;sim;--config;${PROJECT_SOURCE_DIR}/firmware_demo/config/campus.yaml"
                   -P ${demo_check}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set(euroc ${LCV_DATA_DIR}/images/euroc_micro)
  if(EXISTS ${euroc}/cam0/data.csv)
    add_test(NAME FirmwareDemo.ReplayEurocMicro
             COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:lcv_firmware_demo>
                     "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                     -DOUT=${CMAKE_BINARY_DIR}/demo_euroc -DFRAMES=${demo_euroc_frames} -DGROUND_TRUTH=OFF
                     "-DARGS=--source;replay:${euroc}" -P ${demo_check}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
  # COST: the longest tests start first, so that ctest -j packs the short ones around them.
  set_tests_properties(FirmwareDemo.SimulatedCampus PROPERTIES TIMEOUT 1200 COST 200)
  if(TEST FirmwareDemo.ReplayEurocMicro)
    set_tests_properties(FirmwareDemo.ReplayEurocMicro PROPERTIES COST 150)
  endif()
  # The runtime's stop and restart guarantees (SIGTERM; kill -9 then --resume at random points):
  # a short 320x240 drive. Host builds only (it runs the demo five times; under qemu the signals
  # reach the emulator); the sanitizer build runs the SIGTERM half.
  if(NOT CMAKE_CROSSCOMPILING)
    if(LCV_SANITIZE)
      set(runtime_parts sigterm)
    else()
      set(runtime_parts all)
    endif()
    add_test(NAME FirmwareDemo.StopAndResume
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/firmware_demo/check_runtime.sh
                     $<TARGET_FILE:lcv_firmware_demo> ${CMAKE_BINARY_DIR}/demo_runtime
                     ${runtime_parts}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(FirmwareDemo.StopAndResume PROPERTIES TIMEOUT 900 COST 100)
    # Outputs complete or absent and the exit codes (tests/firmware_demo/check_outputs.sh): an
    # unwritable --out, raw recordings of another size, all frames corrupt, a vocabulary write
    # that fails over a good file. A few seconds.
    if(EXISTS ${euroc}/cam0/data.csv)
      add_test(NAME FirmwareDemo.OutputsAndExitCodes
               COMMAND bash ${PROJECT_SOURCE_DIR}/tests/firmware_demo/check_outputs.sh
                       $<TARGET_FILE:lcv_firmware_demo> $<TARGET_FILE:lcv_train_vocabulary>
                       ${CMAKE_BINARY_DIR}/demo_outputs ${euroc}/cam0/data
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(FirmwareDemo.OutputsAndExitCodes PROPERTIES TIMEOUT 300)
    endif()
  endif()
  # The soak (tests/firmware_demo/check_soak.sh, docs/reliability.md "Soak"): label soak, outside
  # the default test command (ctest --preset soak: 100 000 frames, about 45 min on one x86 core;
  # ctest --preset soak-asan: 10 000 frames under ASan and UBSan).
  if(NOT CMAKE_CROSSCOMPILING)
    if(LCV_SANITIZE)
      set(soak_frames 10000)
      set(soak_sanitized 1)
    else()
      set(soak_frames 100000)
      set(soak_sanitized 0)
    endif()
    add_test(NAME FirmwareDemo.Soak
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/firmware_demo/check_soak.sh
                     $<TARGET_FILE:lcv_firmware_demo> ${CMAKE_BINARY_DIR}/demo_soak ${soak_frames}
                     ${soak_sanitized}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(FirmwareDemo.Soak PROPERTIES LABELS soak TIMEOUT 14400)
  endif()
  # cmake --install into a scratch folder: the unit, /etc/lcv/lcv.yaml, relocation, DESTDIR.
  add_test(NAME FirmwareDemo.InstallLayout
           COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
                   -DSCRATCH=${CMAKE_BINARY_DIR}/install_layout -DSOURCE=${PROJECT_SOURCE_DIR}
                   -P ${PROJECT_SOURCE_DIR}/tests/firmware_demo/check_install.cmake)
endif()
