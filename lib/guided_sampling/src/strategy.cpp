#include "lcv/guided_sampling/strategy.hpp"

#include <cstring>

namespace lcv {

namespace {

// The accepted names in words, built once from the table: consecutive paper settings as a range
// ("1..13"), the other names quoted, then "or 'default'".
struct NamesText {
  char text[256] = {};
};

NamesText build_names_text() noexcept {
  NamesText names;
  std::size_t used = 0;
  const auto append = [&names, &used](const char* text) {
    const std::size_t length = std::strlen(text);
    const std::size_t room = sizeof(names.text) - 1 - used;
    const std::size_t copied = length < room ? length : room;
    std::memcpy(names.text + used, text, copied);
    used += copied;
    names.text[used] = '\0';
  };
  for (std::size_t r = 0; r < kStrategyCount; ++r) {
    const StrategyRow& row = kStrategies[r];
    append(r == 0 ? "" : ", ");
    std::size_t last = r;
    while (row.number > 0 && last + 1 < kStrategyCount &&
           kStrategies[last + 1].number == kStrategies[last].number + 1) {
      ++last;
    }
    if (last > r + 1) {  // three or more consecutive paper settings: "1..13"
      append(row.name);
      append("..");
      append(kStrategies[last].name);
      r = last;
    } else {
      append(row.number > 0 ? "" : "'");
      append(row.name);
      append(row.number > 0 ? "" : "'");
    }
  }
  append(" or '");
  append(kDefaultSettingAlias);
  append("'");
  return names;
}

const StrategyRow& row_of_scheme(SamplingScheme scheme) noexcept {
  for (const StrategyRow& row : kStrategies) {
    if (row.scheme == scheme) {
      return row;
    }
  }
  return kStrategies[0];  // unreachable: every baseline scheme has its row
}

}  // namespace

const StrategyRow* find_strategy(const char* name) noexcept {
  if (name == nullptr) {
    return nullptr;
  }
  for (const StrategyRow& row : kStrategies) {
    if (std::strcmp(name, row.name) == 0 ||
        (row.alias != nullptr && std::strcmp(name, row.alias) == 0)) {
      return &row;
    }
  }
  return nullptr;
}

SamplingSetting strategy_setting(const StrategyRow& row) noexcept {
  SamplingSetting setting;
  setting.scheme = row.scheme;
  setting.number = row.number;
  setting.probabilities = row.probabilities;
  return setting;
}

std::vector<std::string> strategy_names() {
  std::vector<std::string> names;
  for (const StrategyRow& row : kStrategies) {
    names.emplace_back(row.name);
    if (row.alias != nullptr) {
      names.emplace_back(row.alias);
    }
  }
  names.emplace_back(kDefaultSettingAlias);
  return names;
}

const char* strategy_names_text() noexcept {
  static const NamesText kText = build_names_text();
  return kText.text;
}

Result<SamplingSetting> paper_setting(int number) noexcept {
  for (const StrategyRow& row : kStrategies) {
    if (row.scheme == SamplingScheme::kGuided && row.number == number) {
      return strategy_setting(row);
    }
  }
  return Status::error(StatusCode::kOutOfRange, "sampling setting %d: the paper has 1 to 13",
                       number);
}

SamplingSetting newest_first_setting() noexcept {
  return strategy_setting(row_of_scheme(SamplingScheme::kNewestFirst));
}

SamplingSetting exhaustive_setting() noexcept {
  return strategy_setting(row_of_scheme(SamplingScheme::kExhaustive));
}

Result<SamplingSetting> parse_setting(const char* text) noexcept {
  if (text == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "sampling setting: missing value");
  }
  const StrategyRow* row =
      find_strategy(std::strcmp(text, kDefaultSettingAlias) == 0 ? kDefaultSettingName : text);
  if (row == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "sampling setting '%s': expected %s", text,
                         strategy_names_text());
  }
  return strategy_setting(*row);
}

const char* setting_name(const SamplingSetting& setting) noexcept {
  if (setting.scheme != SamplingScheme::kGuided) {
    return row_of_scheme(setting.scheme).label;
  }
  for (const StrategyRow& row : kStrategies) {
    if (row.scheme == SamplingScheme::kGuided && setting.number > 0 &&
        row.number == setting.number) {
      return row.label;
    }
  }
  return "custom guided setting";
}

}  // namespace lcv
