#include <ctime>

#include "lcv/port/clock.hpp"

namespace lcv::port {

std::uint64_t MonotonicClock::now_us() const noexcept {
  timespec time{};
  clock_gettime(CLOCK_MONOTONIC, &time);
  return static_cast<std::uint64_t>(time.tv_sec) * 1000000U +
         static_cast<std::uint64_t>(time.tv_nsec) / 1000U;
}

}  // namespace lcv::port
