// Whole-buffer reads and writes on POSIX file descriptors, retried on EINTR: what the PGM reader,
// the replay cameras and the raw frame recorder share. No allocation, no exceptions.
#pragma once

#include <cstddef>

namespace lcv {

/// Reads until `bytes` bytes are in `buffer` or the end of the file; returns the count read
/// (fewer than `bytes` only at the end of the file) or -1 on a read error (errno tells which).
[[nodiscard]] long read_fully(int descriptor, void* buffer, std::size_t bytes) noexcept;

/// Writes all `bytes` bytes; false on a write error (errno tells which).
[[nodiscard]] bool write_fully(int descriptor, const void* buffer, std::size_t bytes) noexcept;

}  // namespace lcv
