// Where tests find the shared datasets (../shared/data, never copied into the repository).
// The environment variable LCV_DATA_DIR overrides the folder compiled in (the CMake cache variable
// LCV_DATA_DIR, default <source>/../shared/data), e.g. on an ARM board.
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>

namespace lcv::test {

/// The datasets folder, without a trailing slash.
inline std::string data_dir() {
  const char* from_environment = std::getenv("LCV_DATA_DIR");
  return from_environment != nullptr && from_environment[0] != '\0' ? from_environment
                                                                    : LCV_DATA_DIR;
}

/// `relative` (e.g. "posegraph/intel.g2o") inside the datasets folder.
inline std::string data_path(const std::string& relative) {
  return data_dir() + "/" + relative;
}

/// True when the file exists and can be read.
inline bool data_file_available(const std::string& path) {
  return std::ifstream(path).good();
}

}  // namespace lcv::test

/// Skips the current test with a clear message when a dataset file is missing.
#define LCV_SKIP_IF_NO_DATA(path)                                                             \
  do {                                                                                        \
    if (!::lcv::test::data_file_available(path)) {                                            \
      GTEST_SKIP() << "dataset file not found: " << (path)                                    \
                   << " (set LCV_DATA_DIR to the folder of ../shared/data to run this test)"; \
    }                                                                                         \
  } while (false)
