# lcv::core — the building blocks every other module uses: Status/Result, fixed-capacity containers
# (RingBuffer, StaticVector, BitSet/BitMatrix, Arena), the deterministic generator Pcg32, YAML
# configuration, the OpenCV runtime settings, CRC-32 / FNV-1a and the record file (checkpoint)
# format. Depends on OpenCV core only.
lcv_ubsan_full()  # every UBSan check in the asan build (cmake/LcvCompilerOptions.cmake)
lcv_add_module(core
  SOURCES
    src/arena.cpp
    src/bit_set.cpp
    src/config.cpp
    src/yaml.cpp
    src/crc32.cpp
    src/json_writer.cpp
    src/decision_digest.cpp
    src/det_math.cpp
    src/opencv_runtime.cpp
    src/parse_number.cpp
    src/random.cpp
    src/record_file.cpp
    src/status.cpp
    src/text_format.cpp
  PUBLIC_DEPENDS
    lcv_deps::opencv_core)
