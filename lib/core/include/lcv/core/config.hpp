// Configuration loading: typed fields with defaults and ranges, read from one YAML file with lcv's
// own YAML reader (lcv/core/yaml.hpp).
//
// Usage: a component declares its fields on a ConfigSchema at init, pointing at its own members,
// then one call loads the file:
//   ConfigSchema schema;
//   schema.add_integer("guided_sampling.pairs_per_frame", &options.pairs_per_frame, 5, 1, 1000,
//                      "K: verifications per frame");
//   LCV_RETURN_IF_ERROR(load_config_file("robot.yaml", schema));
//
// Contract
// - Keys are dotted paths into nested YAML maps ("a.b.c" is key c of map b of map a).
// - Every field first gets its default; a value in the file replaces it after its type and range
//   are checked. A file may leave out any field.
// - Errors name the file and the key and say what is wrong and what is expected, e.g.
//     "robot.yaml: key 'guided_sampling.pairs_per_frame': 0 is below the minimum 1".
//   The first error stops the load: targets may then be partly written; the caller must not use
//   them.
// - A key in the file that no field declares is an error by default (a misspelt parameter must not
//   be silently ignored); with allow_unknown_keys it is listed in ConfigReport::unknown_keys.
// - Malformed YAML is a kParseError naming the file and the line (lcv/core/yaml.hpp: a regular
//   file of at most 1 MiB, no NUL byte, nesting at most 64 levels, integers read exactly in 64
//   bits, hex and leading-zero literals rejected, beyond 2^53 rejected, a key that appears twice
//   in one map an error). No exception escapes (every one becomes a Status).
// - Loading allocates (strings, the parsed tree): call it in init, never per frame.
// - YAML booleans: true/false, yes/no, on/off (any case) or the integers 1/0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lcv/core/status.hpp"

namespace lcv {

/// What a load found besides errors.
struct ConfigReport {
  /// Keys in the file that no field declares (only filled with allow_unknown_keys).
  std::vector<std::string> unknown_keys;
  /// Declared keys the file set (the rest kept their defaults).
  std::vector<std::string> keys_set;
};

struct ConfigLoadOptions {
  /// When false (the default) an unknown key is an error; when true it is reported only.
  bool allow_unknown_keys = false;
};

class ConfigSchema {
 public:
  /// An integer field of any integer type T with an inclusive range [minimum, maximum].
  template <typename T>
  void add_integer(std::string key, T* target, T default_value, T minimum, T maximum,
                   std::string description) {
    add_integer_field(std::move(key), static_cast<std::int64_t>(default_value),
                      static_cast<std::int64_t>(minimum), static_cast<std::int64_t>(maximum),
                      std::move(description),
                      [target](std::int64_t value) { *target = static_cast<T>(value); });
  }
  /// A real field with an inclusive range [minimum, maximum].
  void add_real(std::string key, double* target, double default_value, double minimum,
                double maximum, std::string description);
  void add_real(std::string key, float* target, float default_value, float minimum, float maximum,
                std::string description);
  void add_bool(std::string key, bool* target, bool default_value, std::string description);
  /// A string field; `allowed` (if not empty) lists the only accepted values.
  void add_string(std::string key, std::string* target, std::string default_value,
                  std::string description, std::vector<std::string> allowed = {});
  /// A sequence of exactly `count` reals, e.g. a 3x3 matrix as 9 row-major values.
  void add_real_array(std::string key, double* target, std::size_t count,
                      std::vector<double> default_values, std::string description);

  /// One line per field: key, type, default, range, description. For docs and --help.
  [[nodiscard]] std::string describe() const;

  struct Field;
  [[nodiscard]] const std::vector<Field>& fields() const noexcept { return fields_; }

 private:
  void add_integer_field(std::string key, std::int64_t default_value, std::int64_t minimum,
                         std::int64_t maximum, std::string description,
                         std::function<void(std::int64_t)> assign);

  std::vector<Field> fields_;
};

enum class ConfigFieldType { kInteger, kReal, kBool, kString, kRealArray };

struct ConfigSchema::Field {
  std::string key;
  ConfigFieldType type = ConfigFieldType::kInteger;
  std::string description;
  std::int64_t integer_default = 0, integer_min = 0, integer_max = 0;
  double real_default = 0.0, real_min = 0.0, real_max = 0.0;
  bool bool_default = false;
  std::string string_default;
  std::vector<std::string> allowed_strings;
  std::vector<double> array_default;
  std::size_t array_count = 0;
  std::function<void(std::int64_t)> assign_integer;
  std::function<void(double)> assign_real;
  std::function<void(bool)> assign_bool;
  std::function<void(const std::string&)> assign_string;
  std::function<void(const std::vector<double>&)> assign_array;
};

/// Applies every field's default to its target.
void apply_config_defaults(const ConfigSchema& schema);

/// Loads `path` into the fields of `schema` (defaults first). See the contract above.
Status load_config_file(const std::string& path, const ConfigSchema& schema,
                        ConfigReport* report = nullptr, ConfigLoadOptions options = {});

/// Same as load_config_file for YAML text in memory; `name` stands for the file name in messages.
Status load_config_text(const std::string& yaml_text, const std::string& name,
                        const ConfigSchema& schema, ConfigReport* report = nullptr,
                        ConfigLoadOptions options = {});

}  // namespace lcv
