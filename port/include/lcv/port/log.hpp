// Log: where messages go. lib/ never prints; it returns Status values and fills report structs, and
// the application logs them through a Log from port/. Formatting uses a fixed stack buffer
// (kMaxLineLength bytes, longer lines are cut), so logging allocates nothing.
#pragma once

#include <cstddef>

namespace lcv::port {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

class Log {
 public:
  static constexpr std::size_t kMaxLineLength = 512;

  virtual ~Log() = default;
  /// printf-style; one line per call (a trailing newline is added).
  void write(LogLevel level, const char* format, ...) noexcept
      __attribute__((format(printf, 3, 4)));

  void set_min_level(LogLevel level) noexcept { min_level_ = level; }
  [[nodiscard]] LogLevel min_level() const noexcept { return min_level_; }

 protected:
  /// Receives one formatted line without its newline.
  virtual void emit(LogLevel level, const char* line) noexcept = 0;

 private:
  LogLevel min_level_ = LogLevel::kInfo;
};

/// Writes to standard error, prefixed with the level ("W: ...").
class StderrLog final : public Log {
 protected:
  void emit(LogLevel level, const char* line) noexcept override;
};

}  // namespace lcv::port
