#include "lcv/core/yaml.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace lcv {

const YamlNode* YamlNode::find(const std::string& key) const noexcept {
  if (kind_ != Kind::kMap) {
    return nullptr;
  }
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) {
      return &children_[i];
    }
  }
  return nullptr;
}

std::string YamlNode::describe() const {
  switch (kind_) {
    case Kind::kNull:
      return "an empty value";
    case Kind::kString:
      return "the string '" + text_ + "'";
    case Kind::kInteger:
      return "the integer " + std::to_string(integer_);
    case Kind::kReal: {
      char buffer[64];
      std::snprintf(buffer, sizeof(buffer), "the real %.17g", real_);
      return buffer;
    }
    case Kind::kSequence:
      return "a sequence of " + std::to_string(children_.size()) + " elements";
    case Kind::kMap:
      return "a map";
  }
  return "an unknown value";
}

namespace {

// The largest magnitude at which every integer is exact in a double (2^53).
constexpr std::uint64_t kMaxExactInteger = std::uint64_t{1} << 53;
// Longest excerpt of the input quoted in a message.
constexpr std::size_t kMaxExcerpt = 40;

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_hex_digit(char c) {
  return is_digit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
bool is_blank(char c) {
  return c == ' ' || c == '\t';
}
bool is_flow_indicator(char c) {
  return c == ',' || c == '[' || c == ']' || c == '{' || c == '}';
}

// [+-]? digits: an integer literal.
bool is_integer_literal(const std::string& s) {
  std::size_t k = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (k >= s.size()) {
    return false;
  }
  for (; k < s.size(); ++k) {
    if (!is_digit(s[k])) {
      return false;
    }
  }
  return true;
}

// [+-]? (digits [. digits*] | . digits) ([eE] [+-]? digits)?, with a '.' or an exponent.
bool is_real_literal(const std::string& s) {
  std::size_t k = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  std::size_t mantissa_digits = 0;
  bool point = false;
  while (k < s.size() && is_digit(s[k])) {
    ++k;
    ++mantissa_digits;
  }
  if (k < s.size() && s[k] == '.') {
    point = true;
    ++k;
    while (k < s.size() && is_digit(s[k])) {
      ++k;
      ++mantissa_digits;
    }
  }
  if (mantissa_digits == 0) {
    return false;
  }
  bool exponent = false;
  if (k < s.size() && (s[k] == 'e' || s[k] == 'E')) {
    ++k;
    if (k < s.size() && (s[k] == '+' || s[k] == '-')) {
      ++k;
    }
    std::size_t exponent_digits = 0;
    while (k < s.size() && is_digit(s[k])) {
      ++k;
      ++exponent_digits;
    }
    if (exponent_digits == 0) {
      return false;
    }
    exponent = true;
  }
  return k == s.size() && (point || exponent);
}

}  // namespace

// The parser: a cursor over the text. Block structure follows the columns of the lines; flow
// collections are parsed by recursive descent and may span lines. Every function returns a Status
// and leaves the cursor after what it read.
class YamlParser {
 public:
  YamlParser(const std::string& text, const std::string& name, const YamlLimits& limits)
      : text_(text), name_(name), limits_(limits) {}

  Status parse(YamlNode* root) {
    LCV_RETURN_IF_ERROR(scan_lines());
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) {
      pos_ = 3;  // a UTF-8 byte order mark: the first line starts after it
      line_starts_[0] = 3;
    }
    // Directives, then an optional "---".
    LCV_RETURN_IF_ERROR(skip_to_content());
    while (!at_end() && current_column() == 0 && text_[pos_] == '%') {
      if (text_.compare(pos_, 5, "%YAML") != 0) {
        return error_at(pos_, "malformed YAML: only a %YAML directive is accepted");
      }
      next_line();
      LCV_RETURN_IF_ERROR(skip_to_content());
    }
    if (at_marker("---")) {
      pos_ += 3;
      LCV_RETURN_IF_ERROR(finish_line("after '---'"));
      LCV_RETURN_IF_ERROR(skip_to_content());
    }
    if (!at_end() && !at_marker("...")) {
      if (at_marker("---")) {
        return error_at(pos_, "malformed YAML: an empty document before a second '---'");
      }
      LCV_RETURN_IF_ERROR(parse_block_node(current_column(), 0, std::string(), root));
      LCV_RETURN_IF_ERROR(skip_to_content());
    }
    if (at_marker("...")) {
      pos_ += 3;
      LCV_RETURN_IF_ERROR(finish_line("after '...'"));
      LCV_RETURN_IF_ERROR(skip_to_content());
      if (!at_end()) {
        return error_at(pos_, "malformed YAML: text after the document end '...'");
      }
    }
    if (at_marker("---")) {
      return error_at(pos_, "malformed YAML: a second document ('---'): one document per file");
    }
    if (!at_end()) {
      return error_at(pos_,
                      "malformed YAML: text after the document's root node (a second root node, "
                      "or a line indented left of the root's first line)");
    }
    return Status();
  }

 private:
  // ---- positions, lines, messages ----

  Status scan_lines() {
    if (text_.size() > limits_.max_bytes) {
      return Status::error(StatusCode::kOutOfRange, "%s: %zu bytes, more than the limit of %zu",
                           name_.c_str(), text_.size(), limits_.max_bytes);
    }
    line_starts_.push_back(0);
    for (std::size_t k = 0; k < text_.size(); ++k) {
      const char c = text_[k];
      if (c == '\0') {
        return error_at(k,
                        "a NUL byte: not a text file (OpenCV's reader ignored everything after "
                        "it)");
      }
      if (c == '\r' && (k + 1 >= text_.size() || text_[k + 1] != '\n')) {
        return error_at(k, "malformed YAML: a carriage return without a line feed");
      }
      if (c == '\n') {
        line_starts_.push_back(k + 1);
      }
    }
    return Status();
  }

  std::size_t line_of(std::size_t pos) const {
    const auto next = std::upper_bound(line_starts_.begin(), line_starts_.end(), pos);
    return static_cast<std::size_t>(next - line_starts_.begin());
  }
  std::size_t column_of(std::size_t pos) const { return pos - line_starts_[line_of(pos) - 1]; }
  std::size_t current_column() const { return column_of(pos_); }

  std::string excerpt(std::size_t begin) const {
    std::size_t end = begin;
    while (end < text_.size() && text_[end] != '\n' && text_[end] != '\r' &&
           end - begin < kMaxExcerpt) {
      ++end;
    }
    return text_.substr(begin, end - begin);
  }

  Status error_at(std::size_t pos, const char* what) const {
    return Status::error(StatusCode::kParseError, "%s: line %zu: %s", name_.c_str(), line_of(pos),
                         what);
  }
  Status error_found(std::size_t pos, const char* what) const {
    return Status::error(StatusCode::kParseError, "%s: line %zu: malformed YAML: %s (at '%s')",
                         name_.c_str(), line_of(pos), what, excerpt(pos).c_str());
  }
  Status depth_error(std::size_t pos) const {
    return Status::error(StatusCode::kParseError,
                         "%s: line %zu: malformed YAML: collections nested more than %zu levels",
                         name_.c_str(), line_of(pos), limits_.max_depth);
  }

  // ---- characters ----

  bool at_end() const { return pos_ >= text_.size(); }
  char peek(std::size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }
  bool at_line_end_char(std::size_t pos) const {
    return pos >= text_.size() || text_[pos] == '\n' || text_[pos] == '\r';
  }
  // A blank, a line end or the end of the text at pos.
  bool blank_or_end(std::size_t pos) const { return at_line_end_char(pos) || is_blank(text_[pos]); }
  // A comment starts at pos: '#' at a line start or after a blank.
  bool comment_at(std::size_t pos) const {
    return pos < text_.size() && text_[pos] == '#' &&
           (column_of(pos) == 0 || is_blank(text_[pos - 1]));
  }
  void skip_blanks() {
    while (!at_end() && is_blank(text_[pos_])) {
      ++pos_;
    }
  }
  // After blanks: the line ends here (or a comment starts).
  bool rest_is_blank() {
    skip_blanks();
    return at_line_end_char(pos_) || comment_at(pos_);
  }
  void next_line() {
    while (!at_end() && text_[pos_] != '\n') {
      ++pos_;
    }
    if (!at_end()) {
      ++pos_;
    }
  }
  Status finish_line(const char* context) {
    if (!rest_is_blank()) {
      return error_found(pos_, context);
    }
    next_line();
    return Status();
  }
  // A document marker ("---" or "...") at column 0, followed by a blank or the line end.
  bool at_marker(const char* marker) const {
    return !at_end() && current_column() == 0 && text_.compare(pos_, 3, marker) == 0 &&
           blank_or_end(pos_ + 3);
  }
  // Moves to the first non-blank character of the next line with content (this line included
  // when the cursor is at its start or before its content); blank and comment lines are skipped.
  Status skip_to_content() {
    while (!at_end()) {
      // A tab is fine on a blank or comment line; in an indentation it is an error. One pass
      // over the blanks (a line of a million tabs is looked at once).
      const bool indenting = current_column() == 0;
      std::size_t first_tab = text_.size();
      while (!at_end() && is_blank(text_[pos_])) {
        if (text_[pos_] == '\t' && first_tab == text_.size()) {
          first_tab = pos_;
        }
        ++pos_;
      }
      const bool content = !at_line_end_char(pos_) && text_[pos_] != '#';
      if (indenting && content && first_tab != text_.size()) {
        return error_at(first_tab, "malformed YAML: a tab in the indentation (use spaces)");
      }
      if (at_line_end_char(pos_) || comment_at(pos_)) {
        next_line();
        continue;
      }
      return Status();
    }
    return Status();
  }
  // The column of the content line at the cursor, or -1 at the end or at a document marker.
  long long content_column() const {
    if (at_end() || at_marker("---") || at_marker("...")) {
      return -1;
    }
    return static_cast<long long>(current_column());
  }
  bool at_sequence_entry() const { return peek() == '-' && blank_or_end(pos_ + 1); }

  // ---- scalars ----

  // A plain scalar's text to `node`, typed (see the header).
  Status make_plain(std::size_t begin, std::string text, YamlNode* node) const {
    node->line_ = line_of(begin);
    if (text == "~" || text == "null" || text == "Null" || text == "NULL") {
      node->kind_ = YamlNode::Kind::kNull;
      return Status();
    }
    const std::size_t sign = (!text.empty() && (text[0] == '+' || text[0] == '-')) ? 1 : 0;
    if (text.size() > sign + 2 && text[sign] == '0' &&
        (text[sign + 1] == 'x' || text[sign + 1] == 'X')) {
      bool hex = true;
      for (std::size_t k = sign + 2; k < text.size(); ++k) {
        hex = hex && is_hex_digit(text[k]);
      }
      if (hex) {
        return Status::error(StatusCode::kParseError,
                             "%s: line %zu: '%s': hexadecimal integers are not accepted; write "
                             "the value in decimal",
                             name_.c_str(), node->line_, text.substr(0, kMaxExcerpt).c_str());
      }
    }
    if (is_integer_literal(text)) {
      if (text.size() > sign + 1 && text[sign] == '0') {
        return Status::error(StatusCode::kParseError,
                             "%s: line %zu: '%s': a leading zero (an octal literal to YAML 1.1) "
                             "is not accepted; write the value without it",
                             name_.c_str(), node->line_, text.substr(0, kMaxExcerpt).c_str());
      }
      std::uint64_t magnitude = 0;
      for (std::size_t k = sign; k < text.size(); ++k) {
        magnitude = magnitude * 10U + static_cast<std::uint64_t>(text[k] - '0');
        if (magnitude > kMaxExactInteger) {
          return Status::error(StatusCode::kParseError,
                               "%s: line %zu: '%s': integer literal out of range (beyond "
                               "+-2^53 = 9007199254740992)",
                               name_.c_str(), node->line_, text.substr(0, kMaxExcerpt).c_str());
        }
      }
      node->kind_ = YamlNode::Kind::kInteger;
      node->integer_ = text[0] == '-' ? -static_cast<std::int64_t>(magnitude)
                                      : static_cast<std::int64_t>(magnitude);
      node->real_ = static_cast<double>(node->integer_);
    } else if (is_real_literal(text)) {
      node->kind_ = YamlNode::Kind::kReal;
      node->real_ = std::strtod(text.c_str(), nullptr);
    } else {
      node->kind_ = YamlNode::Kind::kString;
    }
    node->text_ = std::move(text);
    return Status();
  }

  // A quoted scalar at the cursor (on one line) to `out`.
  Status read_quoted(std::string* out) {
    const std::size_t open = pos_;
    const char quote = text_[pos_++];
    out->clear();
    while (true) {
      if (at_line_end_char(pos_)) {
        return error_at(open,
                        "malformed YAML: a quoted scalar must end on its line (the closing "
                        "quote is missing)");
      }
      const char c = text_[pos_++];
      if (quote == '\'') {
        if (c == '\'') {
          if (peek() == '\'') {
            out->push_back('\'');
            ++pos_;
            continue;
          }
          return Status();
        }
        out->push_back(c);
        continue;
      }
      if (c == '"') {
        return Status();
      }
      if (c != '\\') {
        out->push_back(c);
        continue;
      }
      const char e = peek();
      const char* const from = "\\\"/0bfnrt";
      const char* const to = "\\\"/\0\b\f\n\r\t";
      const char* at = e == '\0' ? nullptr : std::strchr(from, e);
      if (at == nullptr) {
        return error_found(pos_ - 1, "an escape other than \\\\ \\\" \\/ \\0 \\b \\f \\n \\r \\t");
      }
      out->push_back(to[at - from]);
      ++pos_;
    }
  }

  // A quoted scalar at the cursor to `node` (always a string).
  Status read_quoted_scalar(YamlNode* node) {
    node->line_ = line_of(pos_);
    LCV_RETURN_IF_ERROR(read_quoted(&node->text_));
    node->kind_ = YamlNode::Kind::kString;
    return Status();
  }

  // A scalar that is the whole rest of a block line (plain or quoted) to `node`; the cursor stays
  // at the line end or the comment.
  Status read_block_scalar(YamlNode* node) {
    const std::size_t begin = pos_;
    if (peek() == '"' || peek() == '\'') {
      return read_quoted_scalar(node);
    }
    std::size_t end = pos_;
    while (!at_line_end_char(end) && !comment_at(end)) {
      if (text_[end] == ':' && blank_or_end(end + 1)) {
        return error_found(begin, "a mapping cannot start on this line ('key: value' here)");
      }
      ++end;
    }
    std::size_t last = end;
    while (last > begin && is_blank(text_[last - 1])) {
      --last;
    }
    pos_ = end;
    return make_plain(begin, text_.substr(begin, last - begin), node);
  }

  // Refuses what the subset leaves out, at the start of a value.
  Status check_value_start() const {
    const char c = peek();
    if (c == '&' || c == '*') {
      return error_found(pos_, "anchors and aliases (& *) are not supported");
    }
    if (c == '|' || c == '>') {
      return error_found(pos_, "block scalars (| >) are not supported: write the text quoted");
    }
    if (c == '?' && blank_or_end(pos_ + 1)) {
      return error_found(pos_, "complex keys (?) are not supported");
    }
    if (c == '%' || c == '@' || c == '`' || c == ',' || c == ']' || c == '}') {
      return error_found(pos_, "a value cannot start with this character");
    }
    return Status();
  }
  void skip_tag() {
    if (peek() == '!') {
      while (!blank_or_end(pos_)) {
        ++pos_;
      }
      skip_blanks();
    }
  }

  // ---- block collections ----

  // Whether the rest of the line at the cursor is a 'key: value' (or 'key:') entry.
  bool at_map_entry() const {
    std::size_t k = pos_;
    if (k < text_.size() && (text_[k] == '"' || text_[k] == '\'')) {
      const char quote = text_[k++];
      while (!at_line_end_char(k)) {
        if (text_[k] == quote) {
          if (quote == '\'' && k + 1 < text_.size() && text_[k + 1] == '\'') {
            k += 2;
            continue;
          }
          break;
        }
        k += (quote == '"' && text_[k] == '\\' && !at_line_end_char(k + 1)) ? std::size_t{2}
                                                                            : std::size_t{1};
      }
      if (at_line_end_char(k)) {
        return false;
      }
      ++k;
      while (k < text_.size() && is_blank(text_[k])) {
        ++k;
      }
      return k < text_.size() && text_[k] == ':' && blank_or_end(k + 1);
    }
    if (k < text_.size() && (text_[k] == '[' || text_[k] == '{')) {
      return false;
    }
    for (; !at_line_end_char(k) && !comment_at(k); ++k) {
      if (text_[k] == ':' && blank_or_end(k + 1)) {
        return true;
      }
    }
    return false;
  }

  // A block node whose first character is at the cursor, in column `column`.
  Status parse_block_node(std::size_t column, std::size_t depth, const std::string& path,
                          YamlNode* node) {
    if (depth > limits_.max_depth) {
      return depth_error(pos_);
    }
    if (at_sequence_entry()) {
      return parse_block_sequence(column, depth, path, node);
    }
    if (at_map_entry()) {
      return parse_block_map(column, depth, path, node);
    }
    LCV_RETURN_IF_ERROR(parse_inline_value(depth, path, node));
    return finish_line("after the value");
  }

  // A value on the rest of a line that is not a block collection: flow, quoted or plain.
  Status parse_inline_value(std::size_t depth, const std::string& path, YamlNode* node) {
    LCV_RETURN_IF_ERROR(check_value_start());
    if (peek() == '[' || peek() == '{') {
      return parse_flow(depth, path, node);
    }
    return read_block_scalar(node);
  }

  // The value after a map's ':' or a sequence's '-' (the cursor right after it). `column`: the
  // column of the key or the dash.
  Status parse_entry_value(std::size_t column, bool in_map, std::size_t depth,
                           const std::string& path, YamlNode* value) {
    const std::size_t indicator = pos_ == 0 ? 0 : pos_ - 1;
    skip_blanks();
    skip_tag();
    if (rest_is_blank()) {
      value->line_ = line_of(indicator);
      next_line();
      LCV_RETURN_IF_ERROR(skip_to_content());
      const long long next = content_column();
      if (next > static_cast<long long>(column)) {
        return parse_block_node(static_cast<std::size_t>(next), depth + 1, path, value);
      }
      if (in_map && next == static_cast<long long>(column) && at_sequence_entry()) {
        if (depth + 1 > limits_.max_depth) {
          return depth_error(pos_);
        }
        return parse_block_sequence(column, depth + 1, path, value);
      }
      return Status();  // null
    }
    if (!in_map) {
      // Compact forms: "- key: value", "- - value".
      return parse_block_node(current_column(), depth + 1, path, value);
    }
    if (at_sequence_entry()) {
      return error_found(pos_, "a block sequence cannot start on the key's line");
    }
    LCV_RETURN_IF_ERROR(parse_inline_value(depth + 1, path, value));
    return finish_line("after the value");
  }

  Status parse_block_map(std::size_t column, std::size_t depth, const std::string& path,
                         YamlNode* node) {
    node->kind_ = YamlNode::Kind::kMap;
    node->line_ = line_of(pos_);
    while (true) {
      const std::size_t key_begin = pos_;
      std::string key;
      if (peek() == '"' || peek() == '\'') {
        LCV_RETURN_IF_ERROR(read_quoted(&key));
        skip_blanks();
      } else {
        if (peek() == '[' || peek() == '{' || peek() == '#' || peek() == '!' || peek() == ':') {
          return error_found(pos_, "a key must be a plain or quoted scalar");
        }
        LCV_RETURN_IF_ERROR(check_value_start());
        std::size_t end = pos_;
        while (!at_line_end_char(end) && !comment_at(end) &&
               !(text_[end] == ':' && blank_or_end(end + 1))) {
          ++end;
        }
        std::size_t last = end;
        while (last > pos_ && is_blank(text_[last - 1])) {
          --last;
        }
        key = text_.substr(pos_, last - pos_);
        pos_ = end;
      }
      if (peek() != ':' || !blank_or_end(pos_ + 1)) {
        return error_found(key_begin, "expected 'key: value'");
      }
      ++pos_;  // ':'
      const std::string child_path = path.empty() ? key : path + "." + key;
      node->keys_.push_back(std::move(key));
      node->children_.emplace_back();
      LCV_RETURN_IF_ERROR(
          parse_entry_value(column, true, depth, child_path, &node->children_.back()));
      if (node->children_.back().line_ == 0) {
        node->children_.back().line_ = line_of(key_begin);
      }
      LCV_RETURN_IF_ERROR(skip_to_content());
      const long long next = content_column();
      if (next < static_cast<long long>(column)) {
        break;
      }
      if (next > static_cast<long long>(column)) {
        return error_found(pos_, "unexpected indentation (deeper than the keys of its map)");
      }
      if (at_sequence_entry()) {
        return error_found(pos_, "a sequence entry where a key of the map was expected");
      }
    }
    return check_duplicates(*node, path);
  }

  Status parse_block_sequence(std::size_t column, std::size_t depth, const std::string& path,
                              YamlNode* node) {
    node->kind_ = YamlNode::Kind::kSequence;
    node->line_ = line_of(pos_);
    while (true) {
      ++pos_;  // '-'
      node->children_.emplace_back();
      LCV_RETURN_IF_ERROR(parse_entry_value(column, false, depth, path, &node->children_.back()));
      LCV_RETURN_IF_ERROR(skip_to_content());
      const long long next = content_column();
      if (next < static_cast<long long>(column) ||
          (next == static_cast<long long>(column) && !at_sequence_entry())) {
        break;  // a map key at the same column belongs to the map holding this sequence
      }
      if (next > static_cast<long long>(column)) {
        return error_found(pos_, "unexpected indentation (deeper than the entries of its list)");
      }
    }
    return Status();
  }

  Status check_duplicates(const YamlNode& node, const std::string& path) const {
    const std::size_t n = node.keys_.size();
    if (n < 2) {
      return Status();
    }
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) {
      order[i] = i;
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return node.keys_[a] < node.keys_[b]; });
    for (std::size_t i = 1; i < n; ++i) {
      const std::size_t first = order[i - 1];
      const std::size_t second = order[i];
      if (node.keys_[first] == node.keys_[second]) {
        const std::string key = path.empty() ? node.keys_[first] : path + "." + node.keys_[first];
        return Status::error(StatusCode::kParseError,
                             "%s: line %zu: key '%s': the key appears twice in the same map "
                             "(first on line %zu; which one is meant?)",
                             name_.c_str(), node.children_[second].line_, key.c_str(),
                             node.children_[first].line_);
      }
    }
    return Status();
  }

  // ---- flow collections ----

  // Skips blanks, line ends and comments inside a flow collection opened at `open`.
  Status skip_flow_space(std::size_t open, char close) {
    while (true) {
      if (at_end()) {
        char what[96];
        std::snprintf(what, sizeof(what), "malformed YAML: '%c' opened here is not closed by '%c'",
                      close == ']' ? '[' : '{', close);
        return error_at(open, what);
      }
      const char c = text_[pos_];
      if (is_blank(c) || c == '\n' || c == '\r') {
        ++pos_;
      } else if (comment_at(pos_)) {
        next_line();
      } else {
        return Status();
      }
    }
  }

  // A plain scalar inside a flow collection: ends at , [ ] { }, at ': ' (or ':' before a flow
  // indicator), at a comment or at the line end.
  Status read_flow_plain(YamlNode* node) {
    const std::size_t begin = pos_;
    std::size_t end = pos_;
    while (!at_line_end_char(end) && !comment_at(end) && !is_flow_indicator(text_[end]) &&
           !(text_[end] == ':' && (blank_or_end(end + 1) || is_flow_indicator(text_[end + 1])))) {
      ++end;
    }
    std::size_t last = end;
    while (last > begin && is_blank(text_[last - 1])) {
      --last;
    }
    if (last == begin) {
      return error_found(begin, "an empty element in a flow collection");
    }
    pos_ = end;
    return make_plain(begin, text_.substr(begin, last - begin), node);
  }

  Status parse_flow_node(std::size_t depth, const std::string& path, YamlNode* node) {
    if (peek() == ',') {
      return error_found(pos_, "an empty element in a flow collection");
    }
    LCV_RETURN_IF_ERROR(check_value_start());
    skip_tag();
    if (peek() == '[' || peek() == '{') {
      return parse_flow(depth, path, node);
    }
    if (peek() == '"' || peek() == '\'') {
      return read_quoted_scalar(node);
    }
    return read_flow_plain(node);
  }

  Status parse_flow(std::size_t depth, const std::string& path, YamlNode* node) {
    if (depth > limits_.max_depth) {
      return depth_error(pos_);
    }
    const std::size_t open = pos_;
    const bool is_map = text_[pos_] == '{';
    const char close = is_map ? '}' : ']';
    node->kind_ = is_map ? YamlNode::Kind::kMap : YamlNode::Kind::kSequence;
    node->line_ = line_of(open);
    ++pos_;
    LCV_RETURN_IF_ERROR(skip_flow_space(open, close));
    while (peek() != close) {
      node->children_.emplace_back();
      YamlNode* value = &node->children_.back();
      if (is_map) {
        const std::size_t key_begin = pos_;
        YamlNode key;
        if (peek() == '[' || peek() == '{') {
          return error_found(pos_, "a key must be a plain or quoted scalar");
        }
        LCV_RETURN_IF_ERROR(parse_flow_node(depth + 1, path, &key));
        LCV_RETURN_IF_ERROR(skip_flow_space(open, close));
        if (peek() != ':') {
          return error_found(key_begin, "expected 'key: value' in a flow map");
        }
        ++pos_;
        node->keys_.push_back(key.text_);
        LCV_RETURN_IF_ERROR(skip_flow_space(open, close));
        value->line_ = line_of(key_begin);
        if (peek() != ',' && peek() != close) {
          const std::string child_path = path.empty() ? key.text_ : path + "." + key.text_;
          LCV_RETURN_IF_ERROR(parse_flow_node(depth + 1, child_path, value));
        }
      } else {
        LCV_RETURN_IF_ERROR(parse_flow_node(depth + 1, path, value));
      }
      LCV_RETURN_IF_ERROR(skip_flow_space(open, close));
      if (peek() == ',') {
        ++pos_;
        LCV_RETURN_IF_ERROR(skip_flow_space(open, close));
      } else if (peek() != close) {
        return error_found(pos_, is_map ? "expected ',' or '}'" : "expected ',' or ']'");
      }
    }
    ++pos_;  // the closing bracket
    return is_map ? check_duplicates(*node, path) : Status();
  }

  const std::string& text_;
  const std::string& name_;
  const YamlLimits limits_;
  std::vector<std::size_t> line_starts_;
  std::size_t pos_ = 0;
};

Status parse_yaml(const std::string& text, const std::string& name, YamlNode* root,
                  const YamlLimits& limits) {
  *root = YamlNode();
  Status status;
  try {
    YamlParser parser(text, name, limits);
    YamlNode result;
    status = parser.parse(&result);
    if (status.ok()) {
      *root = std::move(result);
    }
  } catch (const std::bad_alloc&) {
    status = Status::error(StatusCode::kCapacityExceeded, "%s: out of memory while parsing",
                           name.c_str());
  } catch (...) {
    status = Status::error(StatusCode::kInternal, "%s: unexpected exception while parsing",
                           name.c_str());
  }
  return status;
}

Status read_text_file(const std::string& path, std::size_t max_bytes, std::string* text) {
  const int descriptor = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (descriptor < 0) {
    return Status::error(errno == ENOENT ? StatusCode::kNotFound : StatusCode::kIoError,
                         "%s: cannot open: %s", path.c_str(), std::strerror(errno));
  }
  struct stat info {};
  if (::fstat(descriptor, &info) != 0) {
    const int error = errno;
    ::close(descriptor);
    return Status::error(StatusCode::kIoError, "%s: cannot stat: %s", path.c_str(),
                         std::strerror(error));
  }
  if (!S_ISREG(info.st_mode)) {
    ::close(descriptor);
    return Status::error(StatusCode::kInvalidArgument, "%s: is %s, not a regular file",
                         path.c_str(), S_ISDIR(info.st_mode) ? "a directory" : "a special file");
  }
  if (static_cast<std::uint64_t>(info.st_size) > max_bytes) {
    ::close(descriptor);
    return Status::error(StatusCode::kOutOfRange, "%s: %lld bytes, more than the limit of %zu",
                         path.c_str(), static_cast<long long>(info.st_size), max_bytes);
  }
  try {
    text->assign(static_cast<std::size_t>(info.st_size), '\0');
  } catch (...) {
    ::close(descriptor);
    return Status::error(StatusCode::kCapacityExceeded, "%s: cannot allocate %lld bytes",
                         path.c_str(), static_cast<long long>(info.st_size));
  }
  std::size_t done = 0;
  while (done < text->size()) {
    const ssize_t got = ::read(descriptor, &(*text)[done], text->size() - done);
    if (got < 0 && errno == EINTR) {
      continue;
    }
    if (got < 0) {
      const int error = errno;
      ::close(descriptor);
      return Status::error(StatusCode::kIoError, "%s: read error: %s", path.c_str(),
                           std::strerror(error));
    }
    if (got == 0) {
      break;  // the file shrank while being read
    }
    done += static_cast<std::size_t>(got);
  }
  text->resize(done);
  ::close(descriptor);
  return Status();
}

Status parse_yaml_file(const std::string& path, YamlNode* root, const YamlLimits& limits) {
  *root = YamlNode();
  std::string text;
  LCV_RETURN_IF_ERROR(read_text_file(path, limits.max_bytes, &text));
  return parse_yaml(text, path, root, limits);
}

}  // namespace lcv
