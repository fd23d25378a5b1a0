#include "lcv/port/log_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <new>
#include <system_error>

namespace lcv::port {
namespace {

// Records are stored in the ring as a 4-byte length (host order: the ring never leaves memory)
// followed by the bytes.
constexpr std::size_t kLengthPrefixBytes = sizeof(std::uint32_t);

std::size_t round_up_to_power_of_two(std::size_t value) noexcept {
  std::size_t power = 1;
  while (power < value) {
    power <<= 1U;
  }
  return power;
}

// "<path>.<index>" (index 0: "<path>") into `out` (kMaxPathLength bytes). add_file() keeps paths
// 12 bytes below kMaxPathLength, so the suffix always fits; the check is a second line.
void numbered_path(const char* path, std::uint32_t index, char* out) noexcept {
  const int length = index == 0 ? std::snprintf(out, kMaxPathLength, "%s", path)
                                : std::snprintf(out, kMaxPathLength, "%s.%u", path, index);
  if (length < 0 || static_cast<std::size_t>(length) >= kMaxPathLength) {
    out[0] = '\0';  // an empty path: the following system call fails and is reported
  }
}

bool write_all(int descriptor, const std::uint8_t* data, std::size_t size,
               std::size_t* written) noexcept {
  *written = 0;
  while (*written < size) {
    const ssize_t n = ::write(descriptor, data + *written, size - *written);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      if (n == 0) {
        errno = ENOSPC;
      }
      return false;
    }
    *written += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

// ---- LogFile: producer side ----

LogFile::~LogFile() = default;

void LogFile::copy_in(std::uint64_t position, const void* bytes, std::size_t size) noexcept {
  const std::size_t start = static_cast<std::size_t>(position) & (ring_capacity_ - 1);
  const std::size_t first = size < ring_capacity_ - start ? size : ring_capacity_ - start;
  const auto* in = static_cast<const std::uint8_t*>(bytes);
  std::memcpy(ring_.get() + start, in, first);
  if (first < size) {
    std::memcpy(ring_.get(), in + first, size - first);
  }
}

void LogFile::copy_out(std::uint64_t position, void* bytes, std::size_t size) const noexcept {
  const std::size_t start = static_cast<std::size_t>(position) & (ring_capacity_ - 1);
  const std::size_t first = size < ring_capacity_ - start ? size : ring_capacity_ - start;
  auto* out = static_cast<std::uint8_t*>(bytes);
  std::memcpy(out, ring_.get() + start, first);
  if (first < size) {
    std::memcpy(out + first, ring_.get(), size - first);
  }
}

bool LogFile::append(const char* bytes, std::size_t size) noexcept {
  const std::size_t need = kLengthPrefixBytes + size;
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  const std::uint64_t tail = tail_.load(std::memory_order_acquire);
  const auto used = static_cast<std::size_t>(head - tail);
  if (size > max_record_bytes_ || need > ring_capacity_ - used ||
      !writer_->accepting_.load(std::memory_order_relaxed)) {
    records_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const auto length = static_cast<std::uint32_t>(size);
  copy_in(head, &length, kLengthPrefixBytes);
  copy_in(head + kLengthPrefixBytes, bytes, size);
  head_.store(head + need, std::memory_order_release);
  records_appended_.fetch_add(1, std::memory_order_relaxed);
  bytes_appended_.fetch_add(size, std::memory_order_relaxed);
  const std::size_t half = ring_capacity_ / 2;
  if (used < half && used + need >= half) {
    writer_->wake();
  }
  return true;
}

bool LogFile::appendf(const char* format, ...) noexcept {
  char line[kMaxFormattedBytes];
  va_list arguments;
  va_start(arguments, format);
  const int length = std::vsnprintf(line, sizeof(line), format, arguments);
  va_end(arguments);
  if (length < 0 || static_cast<std::size_t>(length) >= sizeof(line)) {
    records_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return append(line, static_cast<std::size_t>(length));
}

LogFileCounters LogFile::counters() const noexcept {
  LogFileCounters counters;
  counters.records_appended = records_appended_.load(std::memory_order_relaxed);
  counters.bytes_appended = bytes_appended_.load(std::memory_order_relaxed);
  counters.records_dropped = records_dropped_.load(std::memory_order_relaxed);
  counters.records_written = records_written_.load(std::memory_order_relaxed);
  counters.bytes_written = bytes_written_.load(std::memory_order_relaxed);
  counters.records_lost = records_lost_.load(std::memory_order_relaxed);
  counters.rotations = rotations_.load(std::memory_order_relaxed);
  counters.write_errors = write_errors_.load(std::memory_order_relaxed);
  const std::lock_guard<std::mutex> lock(error_mutex_);
  std::memcpy(counters.last_error, last_error_, sizeof(last_error_));
  return counters;
}

void LogFile::set_error(const Status& status) noexcept {
  write_errors_.fetch_add(1, std::memory_order_relaxed);
  const std::lock_guard<std::mutex> lock(error_mutex_);
  std::snprintf(last_error_, sizeof(last_error_), "%s", status.message());
}

// ---- AsyncLogWriter ----

AsyncLogWriter::~AsyncLogWriter() {
  stop().ignore();  // the destructor has no one to report to; call stop() to see the error
}

Status AsyncLogWriter::init(const AsyncLogWriterOptions& options) noexcept {
  if (write_buffer_) {
    return Status::error(StatusCode::kFailedPrecondition, "AsyncLogWriter: init() called twice");
  }
  if (options.wake_interval_ms == 0 || options.write_buffer_bytes == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "AsyncLogWriter: wake_interval_ms (%u) and write_buffer_bytes (%zu) "
                         "must be positive",
                         options.wake_interval_ms, options.write_buffer_bytes);
  }
  write_buffer_.reset(new (std::nothrow) std::uint8_t[options.write_buffer_bytes]);
  if (!write_buffer_) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "AsyncLogWriter: out of memory for a %zu-byte write buffer",
                         options.write_buffer_bytes);
  }
  options_ = options;
  accepting_.store(true);
  return Status();
}

Result<LogFile*> AsyncLogWriter::add_file(const LogFileOptions& options) noexcept {
  const char* path = options.path == nullptr ? "" : options.path;
  if (!write_buffer_ || running_) {
    return Status::error(StatusCode::kFailedPrecondition,
                         "%s: add_file() must come after init() and before start()", path);
  }
  if (file_count_ == kMaxLogFiles) {
    return Status::error(StatusCode::kCapacityExceeded,
                         "%s: this writer already has its %zu log files", path, kMaxLogFiles);
  }
  const std::size_t path_length = std::strlen(path);
  // Room for the rotation suffix ".<N>".
  if (path_length == 0 || path_length + 12 >= kMaxPathLength) {
    return Status::error(StatusCode::kInvalidArgument,
                         "log file path '%.100s' is empty or longer than %zu bytes", path,
                         kMaxPathLength - 12);
  }
  const char* header = options.header == nullptr ? "" : options.header;
  const std::size_t header_bytes = std::strlen(header);
  const std::size_t ring = round_up_to_power_of_two(options.ring_bytes);
  if (options.max_record_bytes == 0 || options.max_record_bytes > 0xFFFFFFFFU ||
      kLengthPrefixBytes + options.max_record_bytes > ring / 2 ||
      options.max_record_bytes > options_.write_buffer_bytes) {
    return Status::error(StatusCode::kInvalidArgument,
                         "%s: max_record_bytes %zu must be positive, at most half the ring (%zu "
                         "bytes, less the 4-byte length) and at most the write buffer (%zu)",
                         path, options.max_record_bytes, ring, options_.write_buffer_bytes);
  }
  if (options.max_file_bytes < header_bytes + options.max_record_bytes ||
      options.disk_budget_bytes < options.max_file_bytes) {
    return Status::error(StatusCode::kInvalidArgument,
                         "%s: max_file_bytes %zu must hold the header (%zu) and a record (%zu), "
                         "and disk_budget_bytes %zu at least one file",
                         path, options.max_file_bytes, header_bytes, options.max_record_bytes,
                         options.disk_budget_bytes);
  }
  std::unique_ptr<LogFile> file(new (std::nothrow) LogFile());
  if (file) {
    file->ring_.reset(new (std::nothrow) std::uint8_t[ring]());  // pages touched at init
    file->header_.reset(new (std::nothrow) char[header_bytes + 1]);
  }
  if (!file || !file->ring_ || !file->header_) {
    return Status::error(StatusCode::kCapacityExceeded, "%s: out of memory for a %zu-byte ring",
                         path, ring);
  }
  std::memcpy(file->path_, path, path_length + 1);
  std::memcpy(file->header_.get(), header, header_bytes + 1);
  file->header_bytes_ = header_bytes;
  file->ring_capacity_ = ring;
  file->max_record_bytes_ = options.max_record_bytes;
  file->max_file_bytes_ = options.max_file_bytes;
  const std::size_t kept = options.disk_budget_bytes / options.max_file_bytes;
  file->kept_files_ = kept > 1000 ? 1000U : static_cast<std::uint32_t>(kept);
  file->writer_ = this;

  // A previous run's non-empty file is rotated away, not overwritten.
  struct stat info {};
  if (::stat(path, &info) == 0 && info.st_size > 0) {
    const Status rotated = rotate(*file, false);
    if (!rotated.ok()) {
      return rotated;
    }
  } else {
    const Status opened = open_new(*file);
    if (!opened.ok()) {
      return opened;
    }
  }
  files_[file_count_] = std::move(file);
  return files_[file_count_++].get();
}

Status AsyncLogWriter::start() noexcept {
  if (!write_buffer_) {
    return Status::error(StatusCode::kFailedPrecondition, "AsyncLogWriter: start() before init()");
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (running_) {
      return Status::error(StatusCode::kFailedPrecondition, "AsyncLogWriter: started twice");
    }
    running_ = true;
    stop_requested_ = false;
  }
  try {
    thread_ = std::thread([this] { run(); });
  } catch (const std::system_error& error) {
    const std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
    return Status::error(StatusCode::kUnavailable,
                         "AsyncLogWriter: cannot start the writer thread: %s", error.what());
  }
  return Status();
}

std::uint64_t AsyncLogWriter::total_write_errors() const noexcept {
  std::uint64_t errors = 0;
  for (std::size_t f = 0; f < file_count_; ++f) {
    errors += files_[f]->write_errors_.load(std::memory_order_relaxed);
  }
  return errors;
}

Status AsyncLogWriter::flush() noexcept {
  if (!write_buffer_) {
    return Status::error(StatusCode::kFailedPrecondition, "AsyncLogWriter: flush() before init()");
  }
  const std::uint64_t errors_before = total_write_errors();
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (running_) {
      const std::uint64_t ticket = ++flush_requested_;
      wake_.notify_one();
      flushed_.wait(lock, [&] { return flush_done_ >= ticket || !running_; });
    } else {
      // No writer thread (not started, or stopped): the caller writes, synchronously.
      for (std::size_t f = 0; f < file_count_; ++f) {
        drain(*files_[f]);
        sync(*files_[f]);
      }
    }
  }
  return total_write_errors() != errors_before ? first_error("flush") : Status();
}

Status AsyncLogWriter::first_error(const char* operation) const noexcept {
  for (std::size_t f = 0; f < file_count_; ++f) {
    const LogFileCounters counters = files_[f]->counters();
    if (counters.write_errors > 0) {
      return Status::error(StatusCode::kIoError, "%s: %s", operation, counters.last_error);
    }
  }
  return Status();
}

Status AsyncLogWriter::stop() noexcept {
  accepting_.store(false);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_requested_ = true;
    wake_.notify_one();
  }
  if (thread_.joinable()) {
    thread_.join();
  } else {
    // Never started: write what was appended, then close (same as the thread's last pass).
    for (std::size_t f = 0; f < file_count_; ++f) {
      drain(*files_[f]);
      sync(*files_[f]);
      close_file(*files_[f]);
    }
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  flushed_.notify_all();
  return first_error("stop");
}

void AsyncLogWriter::run() noexcept {
  const auto interval = std::chrono::milliseconds(options_.wake_interval_ms);
  for (;;) {
    bool stopping = false;
    std::uint64_t flush_ticket = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, interval,
                     [&] { return stop_requested_ || flush_requested_ != flush_done_; });
      stopping = stop_requested_;
      flush_ticket = flush_requested_;
    }
    wakes_.fetch_add(1, std::memory_order_relaxed);
    for (std::size_t f = 0; f < file_count_; ++f) {
      drain(*files_[f]);
    }
    const bool flushing = flush_ticket != flush_done_;  // flush_done_ is only written here
    if (flushing || stopping) {
      for (std::size_t f = 0; f < file_count_; ++f) {
        sync(*files_[f]);
      }
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        flush_done_ = flush_ticket;
      }
      flushed_.notify_all();
    }
    if (stopping) {
      // accepting_ is false: nothing more can arrive after this last pass.
      for (std::size_t f = 0; f < file_count_; ++f) {
        drain(*files_[f]);
        sync(*files_[f]);
        close_file(*files_[f]);
      }
      return;
    }
  }
}

void AsyncLogWriter::drain(LogFile& file) noexcept {
  std::uint64_t tail = file.tail_.load(std::memory_order_relaxed);
  const std::uint64_t head = file.head_.load(std::memory_order_acquire);
  std::uint64_t batch_records = 0;
  bool rotation_failed = false;  // one failing rotation per pass, not one per record
  write_buffered_ = 0;
  while (tail != head) {
    std::uint32_t length = 0;
    file.copy_out(tail, &length, kLengthPrefixBytes);
    // Rotate before the record would carry the file past max_file_bytes.
    if (!rotation_failed && (file.needs_new_file_ ||
                             file.file_bytes_ + write_buffered_ + length > file.max_file_bytes_)) {
      write_out(file, write_buffered_, batch_records);
      batch_records = 0;
      const Status rotated = rotate(file, true);
      if (!rotated.ok()) {
        file.set_error(rotated);
        rotation_failed = true;
      }
    }
    if (write_buffered_ + length > options_.write_buffer_bytes) {
      write_out(file, write_buffered_, batch_records);
      batch_records = 0;
    }
    file.copy_out(tail + kLengthPrefixBytes, write_buffer_.get() + write_buffered_, length);
    write_buffered_ += length;
    ++batch_records;
    tail += kLengthPrefixBytes + length;
    file.tail_.store(tail, std::memory_order_release);  // the ring space is free again
  }
  write_out(file, write_buffered_, batch_records);
}

void AsyncLogWriter::write_out(LogFile& file, std::size_t bytes, std::uint64_t records) noexcept {
  write_buffered_ = 0;
  if (bytes == 0) {
    file.records_written_.fetch_add(records, std::memory_order_relaxed);  // empty records
    return;
  }
  if (file.descriptor_ < 0) {
    const Status opened = open_new(file);
    if (!opened.ok()) {
      file.set_error(opened);
      file.records_lost_.fetch_add(records, std::memory_order_relaxed);
      return;
    }
  }
  std::size_t written = 0;
  if (!write_all(file.descriptor_, write_buffer_.get(), bytes, &written)) {
    file.set_error(Status::error(StatusCode::kIoError,
                                 "%s: write failed after %zu of %zu bytes (%llu records lost): %s",
                                 file.path_, written, bytes,
                                 static_cast<unsigned long long>(records), std::strerror(errno)));
    file.records_lost_.fetch_add(records, std::memory_order_relaxed);
    file.needs_new_file_ = true;  // the file may end in a partial line
  } else {
    file.records_written_.fetch_add(records, std::memory_order_relaxed);
  }
  file.file_bytes_ += written;
  file.bytes_written_.fetch_add(written, std::memory_order_relaxed);
}

Status AsyncLogWriter::open_new(LogFile& file) noexcept {
  file.descriptor_ = ::open(file.path_, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (file.descriptor_ < 0) {
    return Status::error(StatusCode::kIoError, "%s: cannot create the log file: %s", file.path_,
                         std::strerror(errno));
  }
  file.file_bytes_ = 0;
  file.needs_new_file_ = false;
  std::size_t written = 0;
  const bool ok =
      write_all(file.descriptor_, reinterpret_cast<const std::uint8_t*>(file.header_.get()),
                file.header_bytes_, &written);
  file.file_bytes_ = written;
  file.bytes_written_.fetch_add(written, std::memory_order_relaxed);
  if (!ok) {
    file.needs_new_file_ = true;
    return Status::error(StatusCode::kIoError, "%s: writing the header failed: %s", file.path_,
                         std::strerror(errno));
  }
  return Status();
}

Status AsyncLogWriter::rotate(LogFile& file, bool count_rotation) noexcept {
  if (file.descriptor_ >= 0) {
    sync(file);
    close_file(file);
  }
  char from[kMaxPathLength];
  char to[kMaxPathLength];
  const std::uint32_t kept = file.kept_files_;
  // The oldest goes, "<path>.i" becomes "<path>.i+1", "<path>" becomes "<path>.1".
  numbered_path(file.path_, kept - 1, from);
  if (::unlink(from) != 0 && errno != ENOENT) {
    return Status::error(StatusCode::kIoError, "%s: cannot delete the oldest log %s: %s",
                         file.path_, from, std::strerror(errno));
  }
  for (std::uint32_t index = kept - 1; index >= 1; --index) {
    numbered_path(file.path_, index - 1, from);
    numbered_path(file.path_, index, to);
    if (std::rename(from, to) != 0 && errno != ENOENT) {
      return Status::error(StatusCode::kIoError, "%s: cannot rename %s to %s: %s", file.path_, from,
                           to, std::strerror(errno));
    }
  }
  if (count_rotation) {
    file.rotations_.fetch_add(1, std::memory_order_relaxed);
  }
  return open_new(file);
}

void AsyncLogWriter::sync(LogFile& file) noexcept {
  if (file.descriptor_ >= 0 && ::fsync(file.descriptor_) != 0 && errno != EINVAL) {
    file.set_error(Status::error(StatusCode::kIoError, "%s: fsync failed: %s", file.path_,
                                 std::strerror(errno)));
  }
}

void AsyncLogWriter::close_file(LogFile& file) noexcept {
  if (file.descriptor_ >= 0) {
    if (::close(file.descriptor_) != 0) {
      file.set_error(Status::error(StatusCode::kIoError, "%s: close failed: %s", file.path_,
                                   std::strerror(errno)));
    }
    file.descriptor_ = -1;
  }
}

}  // namespace lcv::port
