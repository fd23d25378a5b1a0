// YAML input: lcv's own reader for the YAML subset of lcv's files (the configuration, calibration
// files, a raw recording's raw_frames.yaml). It replaced OpenCV's cv::FileStorage for every file
// lcv reads: OpenCV 4.6's reader loops forever on some 20-byte inputs (fuzz findings, see
// docs/reliability.md), overflows the stack on deep nesting and truncates integers to 32 bits.
//
// The subset (everything OpenCV writes and lcv's files use):
// - block mappings `key: value`; block sequences `- value`, with the compact forms `- key: value`
//   and `- - value`; a block sequence as a map value may sit at the map's own indentation;
// - flow sequences `[a, b]` and flow mappings `{k: v}`, nested, spanning lines, a trailing comma
//   allowed;
// - plain scalars; 'single' ('' is a quote) and "double" quoted scalars (escapes \\ \" \/ \0 \b
//   \f \n \r \t), each on one line;
// - comments (`#` at a line's start or after a blank), directive lines before the document
//   (`%YAML:1.0`, `%YAML 1.2`), one `---` and an optional `...`, tags (`!!opencv-matrix`) in
//   front of a value (skipped), LF or CRLF line ends, a UTF-8 byte order mark.
// Refused with a Status naming the line (kParseError unless said): NUL bytes, a CR without LF,
// tabs in the indentation, anchors and aliases (& *), block scalars (| >), complex keys (?),
// scalars over several lines, a second document, a key twice in one map, text after the root
// node (a line indented left of the root's first line, or a second root), nesting deeper than
// max_depth, and integer literals that OpenCV misread: hexadecimal, leading-zero (octal) and
// beyond +-2^53 (kParseError, "out of range"). A text longer than max_bytes is kOutOfRange.
//
// Scalars: a plain scalar that is a decimal integer literal ([+-]digits) is an integer, exact in
// 64 bits; one that is a decimal real literal (digits with '.' and/or an exponent) is a real
// (strtod, correctly rounded); `~`, `null` (any case) and an empty value are null; everything
// else, and every quoted scalar, is a string.
//
// Cost: linear in the text (a byte is looked at a bounded number of times; duplicate keys are
// found by sorting), recursion at most max_depth deep. Allocates the tree: init-time code only.
// Never throws: an allocation failure is a kCapacityExceeded Status.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lcv/core/status.hpp"

namespace lcv {

struct YamlLimits {
  /// Largest accepted text (bytes); lcv's files are a few KB.
  std::size_t max_bytes = std::size_t{1} << 20;
  /// Deepest accepted nesting of collections below the root (the root is level 0).
  std::size_t max_depth = 64;
};

class YamlNode {
 public:
  enum class Kind : std::uint8_t { kNull, kString, kInteger, kReal, kSequence, kMap };

  [[nodiscard]] Kind kind() const noexcept { return kind_; }
  [[nodiscard]] bool is_null() const noexcept { return kind_ == Kind::kNull; }
  [[nodiscard]] bool is_string() const noexcept { return kind_ == Kind::kString; }
  [[nodiscard]] bool is_integer() const noexcept { return kind_ == Kind::kInteger; }
  /// An integer or a real.
  [[nodiscard]] bool is_number() const noexcept {
    return kind_ == Kind::kInteger || kind_ == Kind::kReal;
  }
  [[nodiscard]] bool is_sequence() const noexcept { return kind_ == Kind::kSequence; }
  [[nodiscard]] bool is_map() const noexcept { return kind_ == Kind::kMap; }
  /// The 1-based line the node starts on.
  [[nodiscard]] std::size_t line() const noexcept { return line_; }

  /// A scalar's text: a string's content (quotes removed, escapes applied), a number's literal.
  [[nodiscard]] const std::string& text() const noexcept { return text_; }
  /// An integer's value (0 for other kinds).
  [[nodiscard]] std::int64_t integer() const noexcept { return integer_; }
  /// A number's value (an integer converted exactly: |value| <= 2^53); 0 for other kinds.
  [[nodiscard]] double real() const noexcept { return real_; }

  /// Elements of a sequence, values of a map (in file order); 0 for scalars.
  [[nodiscard]] std::size_t size() const noexcept { return children_.size(); }
  [[nodiscard]] const YamlNode& child(std::size_t i) const noexcept { return children_[i]; }
  /// The key of a map's i-th value.
  [[nodiscard]] const std::string& key(std::size_t i) const noexcept { return keys_[i]; }
  /// The value of `key` in a map; nullptr when absent or when this is not a map.
  [[nodiscard]] const YamlNode* find(const std::string& key) const noexcept;

  /// For messages: "the integer 3", "the string 'x'", "a sequence of 4 elements", "a map", ...
  [[nodiscard]] std::string describe() const;

 private:
  friend class YamlParser;
  Kind kind_ = Kind::kNull;
  std::size_t line_ = 0;
  std::string text_;
  std::int64_t integer_ = 0;
  double real_ = 0.0;
  std::vector<YamlNode> children_;
  std::vector<std::string> keys_;
};

/// Reads a whole regular file of at most `max_bytes` bytes into `text` (a directory, FIFO or
/// device is kInvalidArgument; the size is checked with fstat before anything is allocated).
[[nodiscard]] Status read_text_file(const std::string& path, std::size_t max_bytes,
                                    std::string* text);

/// Parses `text` (named `name` in messages) into `root` (a null root for an empty document).
/// On error `root` is left null.
[[nodiscard]] Status parse_yaml(const std::string& text, const std::string& name, YamlNode* root,
                                const YamlLimits& limits = {});

/// read_text_file, then parse_yaml.
[[nodiscard]] Status parse_yaml_file(const std::string& path, YamlNode* root,
                                     const YamlLimits& limits = {});

}  // namespace lcv
