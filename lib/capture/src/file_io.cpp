#include "lcv/capture/file_io.hpp"

#include <cerrno>

#include <unistd.h>

namespace lcv {

long read_fully(int descriptor, void* buffer, std::size_t bytes) noexcept {
  std::size_t done = 0;
  auto* out = static_cast<unsigned char*>(buffer);
  while (done < bytes) {
    const ssize_t got = ::read(descriptor, out + done, bytes - done);
    if (got < 0) {
      if (errno == EINTR) {
        continue;
      }
      return -1;
    }
    if (got == 0) {
      break;
    }
    done += static_cast<std::size_t>(got);
  }
  return static_cast<long>(done);
}

bool write_fully(int descriptor, const void* buffer, std::size_t bytes) noexcept {
  std::size_t done = 0;
  const auto* in = static_cast<const unsigned char*>(buffer);
  while (done < bytes) {
    const ssize_t put = ::write(descriptor, in + done, bytes - done);
    if (put < 0) {
      if (errno == EINTR) {
        continue;
      }
      return false;
    }
    done += static_cast<std::size_t>(put);
  }
  return true;
}

}  // namespace lcv
