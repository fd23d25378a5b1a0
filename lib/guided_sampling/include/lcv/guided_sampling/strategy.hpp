// Sampling strategies of K. Tanaka, "Incremental Loop Closure Verification by Guided Sampling",
// section III-B, and the paper's 13 settings (its table of PARAM 1-13), plus the two baselines.
//
// Each verification draws a constraint rule with probabilities P_TS : P_NS : (1 - P_TS - P_NS)
//   TS (trajectory sampling): an unverified constraint consistent with a hypothesis h,
//   NS (neighbour sampling): a neighbour (i +- 1, j +- 1) of a matched constraint consistent with
//   h, uniform: any unverified constraint,
// and, for TS and NS, a hypothesis rule with probabilities P_BF : P_DF : (1 - P_BF - P_DF)
//   BF (breadth first): the least-sampled hypothesis so far,
//   DF (depth first): uniformly from the upper half of the hypotheses by importance weight,
//   uniform: any hypothesis.
// Baselines: newest-first verifies K of the current frame's own top candidates (the conventional
// scheme); exhaustive verifies all N_t candidates of every frame.
//
// The strategy table (kStrategies below) is the one list of strategies: the names that the key
// guided_sampling.setting and lcv_eval's --setting accept, the labels reports print, and the rule
// probabilities the sampler draws with all derive from it. Adding a strategy is one row here
// (a new SamplingScheme also needs its draw in guided_sampler.cpp).
//
// Contract
// - The table is constexpr; every lookup is a linear scan of its rows (15), allocation-free.
// - strategy_names() allocates (a vector of the accepted names, for the configuration schema).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lcv/core/status.hpp"

namespace lcv {

enum class SamplingScheme : std::uint8_t {
  kGuided,       ///< the paper's strategies, mixed by the probabilities below
  kNewestFirst,  ///< baseline: K of the current frame's candidates, best score first
  kExhaustive,   ///< baseline: every candidate of the current frame
};

struct StrategyProbabilities {
  double breadth_first = 0.0;  ///< P_BF
  double depth_first = 0.0;    ///< P_DF
  double trajectory = 0.0;     ///< P_TS
  double neighbour = 0.0;      ///< P_NS
};

struct SamplingSetting {
  SamplingScheme scheme = SamplingScheme::kGuided;
  StrategyProbabilities probabilities;
  int number = 0;  ///< the paper's setting number 1-13; 0 for the baselines
};

/// One row of the strategy table.
struct StrategyRow {
  const char* name;   ///< what guided_sampling.setting and --setting accept: "7", "newest"
  const char* alias;  ///< another accepted name, or nullptr
  const char* label;  ///< setting_name(): "setting 7 (BF, TS)"
  SamplingScheme scheme;
  int number;                           ///< the paper's setting number 1-13; 0 for the baselines
  StrategyProbabilities probabilities;  ///< P_BF, P_DF, P_TS, P_NS
};

/// The paper's settings 1-13 (its table, columns hypothesis rule and uniform : NS : TS):
///   1-5  uniform hypotheses with uniform:NS:TS = 1:0:0, 0:1:0, 0:0:1, 0:.5:.5, .5:.25:.25;
///   6-9  BF with 0:1:0, 0:0:1, 0:.5:.5, .5:.25:.25;
///   10-13 DF with the same four;
/// then the two baselines.
// clang-format off (one row a strategy)
inline constexpr StrategyRow kStrategies[] = {
    // name         alias           label
    //   scheme                       number  P_BF, P_DF, P_TS, P_NS
    {"1", nullptr, "setting 1 (uniform)", SamplingScheme::kGuided, 1, {0, 0, 0, 0}},
    {"2", nullptr, "setting 2 (uniform hypotheses, NS)", SamplingScheme::kGuided, 2, {0, 0, 0, 1}},
    {"3", nullptr, "setting 3 (uniform hypotheses, TS)", SamplingScheme::kGuided, 3, {0, 0, 1, 0}},
    {"4",
     nullptr,
     "setting 4 (uniform hypotheses, NS+TS)",
     SamplingScheme::kGuided,
     4,
     {0, 0, .5, .5}},
    {"5",
     nullptr,
     "setting 5 (uniform hypotheses, uniform+NS+TS)",
     SamplingScheme::kGuided,
     5,
     {0, 0, .25, .25}},
    {"6", nullptr, "setting 6 (BF, NS)", SamplingScheme::kGuided, 6, {1, 0, 0, 1}},
    {"7", nullptr, "setting 7 (BF, TS)", SamplingScheme::kGuided, 7, {1, 0, 1, 0}},
    {"8", nullptr, "setting 8 (BF, NS+TS)", SamplingScheme::kGuided, 8, {1, 0, .5, .5}},
    {"9", nullptr, "setting 9 (BF, uniform+NS+TS)", SamplingScheme::kGuided, 9, {1, 0, .25, .25}},
    {"10", nullptr, "setting 10 (DF, NS)", SamplingScheme::kGuided, 10, {0, 1, 0, 1}},
    {"11", nullptr, "setting 11 (DF, TS)", SamplingScheme::kGuided, 11, {0, 1, 1, 0}},
    {"12", nullptr, "setting 12 (DF, NS+TS)", SamplingScheme::kGuided, 12, {0, 1, .5, .5}},
    {"13",
     nullptr,
     "setting 13 (DF, uniform+NS+TS)",
     SamplingScheme::kGuided,
     13,
     {0, 1, .25, .25}},
    {"newest", "newest-first", "newest-first", SamplingScheme::kNewestFirst, 0, {0, 0, 0, 0}},
    {"exhaustive", nullptr, "exhaustive", SamplingScheme::kExhaustive, 0, {0, 0, 0, 0}},
};
// clang-format on
inline constexpr std::size_t kStrategyCount = sizeof(kStrategies) / sizeof(kStrategies[0]);

/// The shipped default of `guided_sampling.setting` (the library's, lcv_eval's and the demo's):
/// setting 7, the guided setting with the best worst case of AUC over exhaustive's across the
/// routes and K = 2, 5, 10 with the simulator's realism switches on (0.75; setting 13, the default
/// before, 0.29). Newest-first's worst case is better (0.77, at K = 2 on KITTI 00). How it was
/// chosen: docs/results.md "Choosing the default" (toolchains/run_results.sh).
inline constexpr const char* kDefaultSettingName = "7";
/// The name that stands for kDefaultSettingName.
inline constexpr const char* kDefaultSettingAlias = "default";

/// The row named (or aliased) `name`; nullptr when there is none ("default" is not a row).
[[nodiscard]] const StrategyRow* find_strategy(const char* name) noexcept;
/// The setting a row stands for.
[[nodiscard]] SamplingSetting strategy_setting(const StrategyRow& row) noexcept;
/// Every accepted name: each row's name and alias, then "default" (the configuration key's
/// allowed values).
[[nodiscard]] std::vector<std::string> strategy_names();
/// The accepted names in words, from the table: "1..13, 'newest', 'exhaustive' or 'default'".
/// Never null; static storage.
[[nodiscard]] const char* strategy_names_text() noexcept;

/// The paper's setting `number` (its row of kStrategies).
[[nodiscard]] Result<SamplingSetting> paper_setting(int number) noexcept;
[[nodiscard]] SamplingSetting newest_first_setting() noexcept;
[[nodiscard]] SamplingSetting exhaustive_setting() noexcept;
/// A row's name or alias, or "default" (kDefaultSettingName); anything else is refused with
/// strategy_names_text() in the message.
[[nodiscard]] Result<SamplingSetting> parse_setting(const char* text) noexcept;
/// The label of the setting's row (by scheme, and for guided settings by number): "setting 7 (BF,
/// TS)", "newest-first", "exhaustive"; "custom guided setting" for a number of no row. Never null;
/// static storage.
[[nodiscard]] const char* setting_name(const SamplingSetting& setting) noexcept;

}  // namespace lcv
