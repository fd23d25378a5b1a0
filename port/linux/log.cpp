#include "lcv/port/log.hpp"

#include <cstdarg>
#include <cstdio>

namespace lcv::port {

void Log::write(LogLevel level, const char* format, ...) noexcept {
  if (level < min_level_) {
    return;
  }
  char line[kMaxLineLength];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof(line), format, args);
  va_end(args);
  emit(level, line);
}

void StderrLog::emit(LogLevel level, const char* line) noexcept {
  static constexpr const char* kPrefix[] = {"D", "I", "W", "E"};
  std::fprintf(stderr, "%s: %s\n", kPrefix[static_cast<int>(level)], line);
}

}  // namespace lcv::port
