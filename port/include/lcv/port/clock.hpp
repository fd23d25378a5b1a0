// Clock: where time comes from. lib/ never reads a clock; the application (firmware demo, tools,
// benchmarks) owns a Clock from port/ and passes timestamps in. Model: ArduPilot AP_HAL micros64().
#pragma once

#include <cstdint>

namespace lcv::port {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Monotonic microseconds since an arbitrary origin; never goes backwards.
  [[nodiscard]] virtual std::uint64_t now_us() const noexcept = 0;
};

/// CLOCK_MONOTONIC of Linux (port/linux). Allocation-free, a system call (vDSO) per read.
class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] std::uint64_t now_us() const noexcept override;
};

/// A clock that moves only when told: for simulation and for tests of deadline handling.
class ManualClock final : public Clock {
 public:
  [[nodiscard]] std::uint64_t now_us() const noexcept override { return now_us_; }
  void set_us(std::uint64_t now_us) noexcept { now_us_ = now_us; }
  void advance_us(std::uint64_t delta_us) noexcept { now_us_ += delta_us; }

 private:
  std::uint64_t now_us_ = 0;
};

}  // namespace lcv::port
