// JsonWriter: a small streaming JSON writer for reports (report.json of the demo, lcv_eval's
// report), so that every string is escaped and every number is valid JSON.
//
// Contract
// - Strings are escaped by lcv/core/text_format.hpp's append_json_string (RFC 8259: '"', '\\'
//   and control characters escaped, invalid UTF-8 replaced by \ufffd), the one rule of every
//   writer; string() allocates a temporary (end-of-run code, never per frame).
// - A non-finite real (inf, -inf, nan) is written as null and counted in non_finite_count(): a
//   consumer then sees "no value", never invalid JSON ("inf", "-nan" printed raw).
// - Commas and nesting are handled by the writer: begin_object / begin_array, then members
//   (key + value) or elements, then end_*. The top-level object's members go one per line
//   (indented two spaces); nested objects and arrays stay on one line.
// - Writes to a C stream the caller owns; write errors are left to the caller's ferror/close.
//   Allocation-free (a fixed nesting stack of kMaxDepth levels; deeper nesting is ignored in the
//   comma logic and counted in depth_overflows()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace lcv {

/// `text` as a JSON string literal, quotes included.
[[nodiscard]] std::string json_quoted(const std::string& text);

class JsonWriter {
 public:
  static constexpr std::size_t kMaxDepth = 16;

  explicit JsonWriter(std::FILE* out) noexcept : out_(out) {}

  void begin_object() noexcept { open('{'); }
  void end_object() noexcept { close('}'); }
  void begin_array() noexcept { open('['); }
  void end_array() noexcept { close(']'); }

  /// The key of the next member (inside an object).
  void key(const char* name) noexcept;

  void string(const char* text) noexcept;
  void string(const std::string& text) noexcept { string(text.c_str()); }
  /// A real with `decimals` digits after the point (%.Nf), or null when not finite.
  void real(double value, int decimals = 6) noexcept;
  void integer(std::int64_t value) noexcept;
  void unsigned_integer(std::uint64_t value) noexcept;
  void boolean(bool value) noexcept;
  void null() noexcept;
  /// A value already in JSON (a number, true, false, null, an object...): written as given.
  void raw(const char* json) noexcept;

  /// Members: key(name) and its value in one call (the reports' common case).
  void member_string(const char* name, const std::string& text) noexcept {
    key(name);
    string(text);
  }
  void member_real(const char* name, double value, int decimals = 6) noexcept {
    key(name);
    real(value, decimals);
  }
  void member_unsigned(const char* name, std::uint64_t value) noexcept {
    key(name);
    unsigned_integer(value);
  }
  /// A count that may not have been measured: negative is null ("not counted"), never a 0 that
  /// would read as none (e.g. allocations_after_init when the allocator could not count).
  void member_count_or_null(const char* name, std::int64_t count) noexcept {
    key(name);
    if (count < 0) {
      null();
    } else {
      integer(count);
    }
  }

  /// Finishes the document with a newline.
  void finish() noexcept { std::fputc('\n', out_); }

  /// Reals written as null because they were not finite.
  [[nodiscard]] std::size_t non_finite_count() const noexcept { return non_finite_; }
  [[nodiscard]] std::size_t depth_overflows() const noexcept { return depth_overflows_; }

 private:
  void open(char bracket) noexcept;
  void close(char bracket) noexcept;
  void before_value() noexcept;
  void write_escaped(const char* text) noexcept;

  std::FILE* out_;
  bool has_members_[kMaxDepth] = {};
  std::size_t depth_ = 0;
  bool after_key_ = false;
  std::size_t non_finite_ = 0;
  std::size_t depth_overflows_ = 0;
};

}  // namespace lcv
