// OpenCV runtime settings that lcv relies on.
//
// lcv runs OpenCV single-threaded: a real-time loop wants one thread of known cost, the same
// decisions in every run, and OpenCV's thread pool hangs in ORB under qemu-aarch64
// (docs/building.md). Every lcv component that calls OpenCV calls use_single_threaded_opencv() in
// its init.
#pragma once

namespace lcv {

/// Sets OpenCV to one thread (cv::setNumThreads(1)). Idempotent, cheap, allocation-free after the
/// first call.
void use_single_threaded_opencv() noexcept;

/// Number of threads OpenCV's parallel loops currently use.
[[nodiscard]] int opencv_thread_count() noexcept;

}  // namespace lcv
