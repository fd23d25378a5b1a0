#include "lcv/core/opencv_runtime.hpp"

#include <opencv2/core.hpp>

namespace lcv {

void use_single_threaded_opencv() noexcept {
  try {
    if (cv::getNumThreads() != 1) {
      cv::setNumThreads(1);
    }
  } catch (...) {
    // cv::setNumThreads does not throw in practice; a library boundary catches all the same.
  }
}

int opencv_thread_count() noexcept {
  try {
    return cv::getNumThreads();
  } catch (...) {
    return -1;
  }
}

}  // namespace lcv
