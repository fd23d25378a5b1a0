#include "lcv/core/config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <sstream>
#include <utility>

#include "lcv/core/yaml.hpp"

namespace lcv {

void ConfigSchema::add_integer_field(std::string key, std::int64_t default_value,
                                     std::int64_t minimum, std::int64_t maximum,
                                     std::string description,
                                     std::function<void(std::int64_t)> assign) {
  Field field;
  field.key = std::move(key);
  field.type = ConfigFieldType::kInteger;
  field.description = std::move(description);
  field.integer_default = default_value;
  field.integer_min = minimum;
  field.integer_max = maximum;
  field.assign_integer = std::move(assign);
  fields_.push_back(std::move(field));
}

void ConfigSchema::add_real(std::string key, double* target, double default_value, double minimum,
                            double maximum, std::string description) {
  Field field;
  field.key = std::move(key);
  field.type = ConfigFieldType::kReal;
  field.description = std::move(description);
  field.real_default = default_value;
  field.real_min = minimum;
  field.real_max = maximum;
  field.assign_real = [target](double value) { *target = value; };
  fields_.push_back(std::move(field));
}

void ConfigSchema::add_real(std::string key, float* target, float default_value, float minimum,
                            float maximum, std::string description) {
  add_real(std::move(key), static_cast<double*>(nullptr), default_value, minimum, maximum,
           std::move(description));
  fields_.back().assign_real = [target](double value) { *target = static_cast<float>(value); };
}

void ConfigSchema::add_bool(std::string key, bool* target, bool default_value,
                            std::string description) {
  Field field;
  field.key = std::move(key);
  field.type = ConfigFieldType::kBool;
  field.description = std::move(description);
  field.bool_default = default_value;
  field.assign_bool = [target](bool value) { *target = value; };
  fields_.push_back(std::move(field));
}

void ConfigSchema::add_string(std::string key, std::string* target, std::string default_value,
                              std::string description, std::vector<std::string> allowed) {
  Field field;
  field.key = std::move(key);
  field.type = ConfigFieldType::kString;
  field.description = std::move(description);
  field.string_default = std::move(default_value);
  field.allowed_strings = std::move(allowed);
  field.assign_string = [target](const std::string& value) { *target = value; };
  fields_.push_back(std::move(field));
}

void ConfigSchema::add_real_array(std::string key, double* target, std::size_t count,
                                  std::vector<double> default_values, std::string description) {
  Field field;
  field.key = std::move(key);
  field.type = ConfigFieldType::kRealArray;
  field.description = std::move(description);
  default_values.resize(count, 0.0);
  field.array_default = std::move(default_values);
  field.array_count = count;
  field.assign_array = [target](const std::vector<double>& values) {
    std::copy(values.begin(), values.end(), target);
  };
  fields_.push_back(std::move(field));
}

std::string ConfigSchema::describe() const {
  std::ostringstream out;
  for (const Field& field : fields_) {
    out << field.key << " (";
    switch (field.type) {
      case ConfigFieldType::kInteger:
        out << "integer, default " << field.integer_default << ", range [" << field.integer_min
            << ", " << field.integer_max << "]";
        break;
      case ConfigFieldType::kReal:
        out << "real, default " << field.real_default << ", range [" << field.real_min << ", "
            << field.real_max << "]";
        break;
      case ConfigFieldType::kBool:
        out << "bool, default " << (field.bool_default ? "true" : "false");
        break;
      case ConfigFieldType::kString:
        out << "string, default '" << field.string_default << "'";
        if (!field.allowed_strings.empty()) {
          out << ", one of";
          for (const std::string& allowed : field.allowed_strings) {
            out << " '" << allowed << "'";
          }
        }
        break;
      case ConfigFieldType::kRealArray:
        out << field.array_count << " reals";
        break;
    }
    out << "): " << field.description << "\n";
  }
  return out.str();
}

void apply_config_defaults(const ConfigSchema& schema) {
  for (const ConfigSchema::Field& field : schema.fields()) {
    switch (field.type) {
      case ConfigFieldType::kInteger:
        field.assign_integer(field.integer_default);
        break;
      case ConfigFieldType::kReal:
        field.assign_real(field.real_default);
        break;
      case ConfigFieldType::kBool:
        field.assign_bool(field.bool_default);
        break;
      case ConfigFieldType::kString:
        field.assign_string(field.string_default);
        break;
      case ConfigFieldType::kRealArray:
        field.assign_array(field.array_default);
        break;
    }
  }
}

namespace {

// The largest magnitude at which every integer is exact in a double (2^53).
constexpr double kMaxExactIntegerInDouble = 9007199254740992.0;

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

class Loader {
 public:
  Loader(std::string name, const ConfigSchema& schema, ConfigReport* report,
         ConfigLoadOptions options)
      : name_(std::move(name)), schema_(schema), report_(report), options_(options) {}

  Status load(const YamlNode& root) {
    apply_config_defaults(schema_);
    if (!root.is_map() && !root.is_null()) {
      return error(StatusCode::kParseError, "the top level must be a map of keys");
    }
    LCV_RETURN_IF_ERROR(check_keys(root, ""));
    for (const ConfigSchema::Field& field : schema_.fields()) {
      const YamlNode* node = find(root, field.key);
      if (node == nullptr || node->is_null()) {
        continue;
      }
      LCV_RETURN_IF_ERROR(read_field(field, *node));
      if (report_ != nullptr) {
        report_->keys_set.push_back(field.key);
      }
    }
    return Status();
  }

 private:
  Status error(StatusCode code, const std::string& what) const {
    return Status::error(code, "%s: %s", name_.c_str(), what.c_str());
  }
  Status key_error(StatusCode code, const std::string& key, const std::string& what) const {
    return Status::error(code, "%s: key '%s': %s", name_.c_str(), key.c_str(), what.c_str());
  }

  static const YamlNode* find(const YamlNode& root, const std::string& dotted_key) {
    const YamlNode* node = &root;
    std::size_t begin = 0;
    while (node != nullptr && begin <= dotted_key.size()) {
      const std::size_t dot = dotted_key.find('.', begin);
      const std::string part =
          dotted_key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
      node = node->find(part);
      if (dot == std::string::npos) {
        break;
      }
      begin = dot + 1;
    }
    return node;
  }

  bool is_declared(const std::string& key) const {
    return std::any_of(schema_.fields().begin(), schema_.fields().end(),
                       [&](const ConfigSchema::Field& field) { return field.key == key; });
  }
  bool is_declared_prefix(const std::string& key) const {
    const std::string prefix = key + ".";
    return std::any_of(schema_.fields().begin(), schema_.fields().end(),
                       [&](const ConfigSchema::Field& field) {
                         return field.key.compare(0, prefix.size(), prefix) == 0;
                       });
  }

  // Every key of `map` is declared (duplicates were refused by the parser).
  Status check_keys(const YamlNode& map, const std::string& prefix) {
    if (!map.is_map()) {
      return Status();
    }
    for (std::size_t i = 0; i < map.size(); ++i) {
      const std::string& key = map.key(i);
      const std::string path = prefix.empty() ? key : prefix + "." + key;
      if (is_declared(path)) {
        continue;
      }
      if (is_declared_prefix(path)) {
        const YamlNode& child = map.child(i);
        if (!child.is_map()) {
          return key_error(StatusCode::kParseError, path,
                           "expected a map of keys, found " + child.describe());
        }
        LCV_RETURN_IF_ERROR(check_keys(child, path));
        continue;
      }
      if (!options_.allow_unknown_keys) {
        return key_error(StatusCode::kInvalidArgument, path,
                         "unknown key (misspelt? no such parameter is declared)");
      }
      if (report_ != nullptr) {
        report_->unknown_keys.push_back(path);
      }
    }
    return Status();
  }

  Status read_field(const ConfigSchema::Field& field, const YamlNode& node) const {
    switch (field.type) {
      case ConfigFieldType::kInteger:
        return read_integer(field, node);
      case ConfigFieldType::kReal:
        return read_real(field, node);
      case ConfigFieldType::kBool:
        return read_bool(field, node);
      case ConfigFieldType::kString:
        return read_string(field, node);
      case ConfigFieldType::kRealArray:
        return read_array(field, node);
    }
    return key_error(StatusCode::kInternal, field.key, "unknown field type");
  }

  Status read_integer(const ConfigSchema::Field& field, const YamlNode& node) const {
    std::int64_t value = 0;
    if (node.is_integer()) {
      value = node.integer();
    } else if (node.is_number()) {
      // A whole real (1e3, 640.0) is accepted as the integer it is.
      const double real = node.real();
      if (!(std::floor(real) == real && std::fabs(real) <= kMaxExactIntegerInDouble)) {
        return key_error(StatusCode::kParseError, field.key,
                         "expected an integer, found " + node.describe());
      }
      value = static_cast<std::int64_t>(real);
    } else {
      return key_error(StatusCode::kParseError, field.key,
                       "expected an integer, found " + node.describe());
    }
    if (value < field.integer_min) {
      return key_error(
          StatusCode::kOutOfRange, field.key,
          std::to_string(value) + " is below the minimum " + std::to_string(field.integer_min));
    }
    if (value > field.integer_max) {
      return key_error(
          StatusCode::kOutOfRange, field.key,
          std::to_string(value) + " is above the maximum " + std::to_string(field.integer_max));
    }
    field.assign_integer(value);
    return Status();
  }

  Status read_real(const ConfigSchema::Field& field, const YamlNode& node) const {
    if (!node.is_number()) {
      return key_error(StatusCode::kParseError, field.key,
                       "expected a number, found " + node.describe());
    }
    const double value = node.real();
    char buffer[160];
    if (!std::isfinite(value)) {
      return key_error(StatusCode::kOutOfRange, field.key, "the value is not finite");
    }
    if (value < field.real_min) {
      std::snprintf(buffer, sizeof(buffer), "%g is below the minimum %g", value, field.real_min);
      return key_error(StatusCode::kOutOfRange, field.key, buffer);
    }
    if (value > field.real_max) {
      std::snprintf(buffer, sizeof(buffer), "%g is above the maximum %g", value, field.real_max);
      return key_error(StatusCode::kOutOfRange, field.key, buffer);
    }
    field.assign_real(value);
    return Status();
  }

  Status read_bool(const ConfigSchema::Field& field, const YamlNode& node) const {
    if (node.is_integer()) {
      const std::int64_t value = node.integer();
      if (value == 0 || value == 1) {
        field.assign_bool(value == 1);
        return Status();
      }
    } else if (node.is_string()) {
      const std::string word = lower(node.text());
      if (word == "true" || word == "yes" || word == "on") {
        field.assign_bool(true);
        return Status();
      }
      if (word == "false" || word == "no" || word == "off") {
        field.assign_bool(false);
        return Status();
      }
    }
    return key_error(StatusCode::kParseError, field.key,
                     "expected true or false, found " + node.describe());
  }

  Status read_string(const ConfigSchema::Field& field, const YamlNode& node) const {
    if (!node.is_string()) {
      return key_error(StatusCode::kParseError, field.key,
                       "expected a string, found " + node.describe());
    }
    const std::string& value = node.text();
    if (!field.allowed_strings.empty() &&
        std::find(field.allowed_strings.begin(), field.allowed_strings.end(), value) ==
            field.allowed_strings.end()) {
      std::string allowed;
      for (const std::string& option : field.allowed_strings) {
        allowed += (allowed.empty() ? "'" : ", '") + option + "'";
      }
      return key_error(StatusCode::kInvalidArgument, field.key,
                       "'" + value + "' is not one of " + allowed);
    }
    field.assign_string(value);
    return Status();
  }

  Status read_array(const ConfigSchema::Field& field, const YamlNode& node) const {
    if (!node.is_sequence() || node.size() != field.array_count) {
      return key_error(StatusCode::kParseError, field.key,
                       "expected a sequence of " + std::to_string(field.array_count) +
                           " numbers, found " + node.describe());
    }
    std::vector<double> values;
    values.reserve(field.array_count);
    for (std::size_t i = 0; i < field.array_count; ++i) {
      const YamlNode& element = node.child(i);
      if (!element.is_number() || !std::isfinite(element.real())) {
        return key_error(StatusCode::kParseError, field.key,
                         "element " + std::to_string(i) + ": expected a finite number, found " +
                             element.describe());
      }
      values.push_back(element.real());
    }
    field.assign_array(values);
    return Status();
  }

  std::string name_;
  const ConfigSchema& schema_;
  ConfigReport* report_;
  ConfigLoadOptions options_;
};

}  // namespace

Status load_config_text(const std::string& yaml_text, const std::string& name,
                        const ConfigSchema& schema, ConfigReport* report,
                        ConfigLoadOptions options) {
  YamlNode root;
  LCV_RETURN_IF_ERROR(parse_yaml(yaml_text, name, &root));
  try {
    Loader loader(name, schema, report, options);
    return loader.load(root);
  } catch (const std::bad_alloc&) {
    return Status::error(StatusCode::kCapacityExceeded, "%s: out of memory while reading the keys",
                         name.c_str());
  } catch (const std::exception& exception) {
    return Status::error(StatusCode::kInternal, "%s: %s", name.c_str(), exception.what());
  } catch (...) {
    return Status::error(StatusCode::kInternal, "%s: unknown exception while reading the keys",
                         name.c_str());
  }
}

Status load_config_file(const std::string& path, const ConfigSchema& schema, ConfigReport* report,
                        ConfigLoadOptions options) {
  std::string text;
  const Status read = read_text_file(path, YamlLimits().max_bytes, &text);
  if (!read.ok()) {
    return Status::error(read.code(), "%s (the configuration file)", read.message());
  }
  return load_config_text(text, path, schema, report, options);
}

}  // namespace lcv
