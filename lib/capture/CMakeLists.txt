# lcv::capture — getting grey images into the pipeline: PGM image files (own reader/writer),
# camera calibration (YAML through lcv/core/yaml.hpp, lcv's layout and EuRoC's sensor.yaml), and
# stereo rectification (maps from calib3d, applied by lcv's own fixed-point lookup table).
# Depends on lcv::core, OpenCV core and calib3d (init only), Eigen.
lcv_ubsan_full()  # every UBSan check in the asan build (cmake/LcvCompilerOptions.cmake)
lcv_add_module(capture
  SOURCES
    src/calibration.cpp
    src/file_io.cpp
    src/pgm.cpp
    src/rectification.cpp
    src/stereo_decoder.cpp
  PUBLIC_DEPENDS
    lcv::core
    lcv_deps::opencv_core
    Eigen3::Eigen
  PRIVATE_DEPENDS
    lcv_deps::opencv_calib3d)
