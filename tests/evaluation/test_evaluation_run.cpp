// The evaluation run of lcv_eval as a library (evaluation_run.hpp) and the strategy table
// (strategy.hpp) it takes its --setting from: every row is accepted by the configuration and
// runs, an unknown name is refused, and every writer fails loudly.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "lcv/core/config.hpp"
#include "lcv/evaluation/evaluation_run.hpp"
#include "lcv/evaluation/metrics.hpp"
#include "lcv/guided_sampling/strategy.hpp"

namespace {

// A short campus route (100 frames of 2 m on a 2 x 2 grid of 40 m blocks: it closes loops within
// the first 100 m) with small capacities, so that one run takes a few milliseconds.
constexpr const char* kSmallRun =
    "route:\n"
    "  frames: 100\n"
    "  metres_per_frame: 2.0\n"
    "  block_metres: 40.0\n"
    "  blocks_x: 2\n"
    "  blocks_y: 2\n"
    "guided_sampling:\n"
    "  candidates_per_frame: 12\n"
    "  constraint_capacity: 10000\n"
    "  verified_history: 10000\n"
    "  frame_capacity: 500\n"
    "  hypotheses: 32\n";

// The options of kSmallRun with `setting` (a YAML line appended), or the loader's status.
lcv::Status small_run_options(const std::string& setting, lcv::EvaluationOptions* options) {
  lcv::ConfigSchema schema;
  lcv::declare_evaluation_config(&schema, options);
  std::string text = kSmallRun;
  if (!setting.empty()) {
    text += "  setting: \"" + setting + "\"\n";
  }
  return lcv::load_config_text(text, "small_run.yaml", schema);
}

lcv::Result<lcv::EvaluationReport> small_run(const lcv::EvaluationOptions& options,
                                             const lcv::EvaluationHooks& hooks = {}) {
  lcv::Result<lcv::Route> route = lcv::evaluation_route(options, "");
  if (!route.ok()) {
    return route.status();
  }
  return lcv::run_evaluation(*route, options, hooks);
}

}  // namespace

TEST(StrategyTable, EveryRowIsAcceptedByTheConfigurationAndRuns) {
  std::uint64_t previous_verifications = 0;
  for (const lcv::StrategyRow& row : lcv::kStrategies) {
    SCOPED_TRACE(row.name);
    lcv::EvaluationOptions options;
    const lcv::Status loaded = small_run_options(row.name, &options);
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    EXPECT_EQ(options.sampler.setting, row.name);
    options.map_solves = 1;
    const lcv::Result<lcv::EvaluationReport> report = small_run(options);
    ASSERT_TRUE(report.ok()) << report.status().message();
    EXPECT_EQ(report->setting, row.name);
    EXPECT_EQ(report->setting_label, row.label);
    EXPECT_EQ(report->frames, 100U);
    EXPECT_GT(report->statistics.verifications, 0U);
    EXPECT_EQ(report->verifications.size(), report->statistics.verifications);
    // The rule weights are the row's: no TS draw without P_TS, no NS draw without P_NS.
    if (row.probabilities.trajectory == 0.0) {
      EXPECT_EQ(report->statistics.trajectory_draws, 0U);
    }
    if (row.probabilities.neighbour == 0.0) {
      EXPECT_EQ(report->statistics.neighbour_draws, 0U);
    }
    if (row.scheme == lcv::SamplingScheme::kExhaustive) {
      EXPECT_GT(report->statistics.verifications, previous_verifications);
    }
    previous_verifications = report->statistics.verifications;
    if (row.alias != nullptr) {
      EXPECT_EQ(lcv::find_strategy(row.alias), &row);
    }
  }
}

TEST(StrategyTable, NamesAndLabelsAreUnique) {
  const std::vector<std::string> names = lcv::strategy_names();
  for (std::size_t a = 0; a < names.size(); ++a) {
    for (std::size_t b = a + 1; b < names.size(); ++b) {
      EXPECT_NE(names[a], names[b]);
    }
  }
  for (std::size_t a = 0; a < lcv::kStrategyCount; ++a) {
    EXPECT_EQ(lcv::find_strategy(lcv::kStrategies[a].name), &lcv::kStrategies[a]);
    EXPECT_STREQ(lcv::setting_name(lcv::strategy_setting(lcv::kStrategies[a])),
                 lcv::kStrategies[a].label);
  }
  EXPECT_STREQ(lcv::strategy_names_text(), "1..13, 'newest', 'exhaustive' or 'default'");
}

TEST(StrategyTable, AnUnknownNameIsRefusedWithTheAcceptedNames) {
  lcv::EvaluationOptions options;
  const lcv::Status loaded = small_run_options("fastest", &options);
  ASSERT_FALSE(loaded.ok());
  const std::string message = loaded.message();
  EXPECT_NE(message.find("guided_sampling.setting"), std::string::npos) << message;
  EXPECT_NE(message.find("'fastest'"), std::string::npos) << message;
  // The evaluation entry point refuses it too (a name set past the configuration file, as
  // lcv_eval's --setting does).
  lcv::EvaluationOptions direct;
  ASSERT_TRUE(small_run_options("", &direct).ok());
  direct.sampler.setting = "fastest";
  const lcv::Result<lcv::EvaluationReport> report = small_run(direct);
  ASSERT_FALSE(report.ok());
  const std::string refused = report.status().message();
  EXPECT_NE(refused.find("'fastest': expected 1..13, 'newest', 'exhaustive' or 'default'"),
            std::string::npos)
      << refused;
}

TEST(EvaluationRun, DefaultRunsTheShippedDefaultAndHooksAreCalled) {
  lcv::EvaluationOptions options;
  ASSERT_TRUE(small_run_options("default", &options).ok());
  options.map_solves = 2;
  std::size_t progress_calls = 0;
  std::uint64_t fake_allocations = 0;
  lcv::EvaluationHooks hooks;
  hooks.progress = [&progress_calls](const lcv::EvaluationProgress& progress) {
    ++progress_calls;
    EXPECT_EQ(progress.frames, 100U);
  };
  // A counter that reads one more allocation at each call: two reads per step().
  hooks.allocations.count = [](void* context) { return ++*static_cast<std::uint64_t*>(context); };
  hooks.allocations.context = &fake_allocations;
  std::uint64_t digest_lines = 0;
  hooks.digest_sink = [](void* context, const char*) { ++*static_cast<std::uint64_t*>(context); };
  hooks.digest_context = &digest_lines;
  const lcv::Result<lcv::EvaluationReport> report = small_run(options, hooks);
  ASSERT_TRUE(report.ok()) << report.status().message();
  EXPECT_TRUE(report->default_setting);
  EXPECT_EQ(report->setting, lcv::kDefaultSettingName);
  EXPECT_EQ(progress_calls, 20U);
  EXPECT_EQ(report->allocations_after_init, 100);
  EXPECT_EQ(digest_lines, report->decision_lines);
  // Without a clock every time is 0.
  for (const std::uint64_t us : report->step_us) {
    EXPECT_EQ(us, 0U);
  }
  // ATE is lcv::trajectory_rms_error of the positions, unaligned.
  std::vector<Eigen::Vector2d> truth, odometry;
  for (std::size_t f = 0; f < report->truth.size(); ++f) {
    truth.push_back(report->truth[f].translation());
    odometry.push_back(report->odometry[f].translation());
  }
  EXPECT_EQ(report->ate_odometry_m, lcv::trajectory_rms_error(truth, odometry, false));
  EXPECT_GT(report->ate_odometry_m, 0.0);
  // Deterministic: the same options give the same digest text.
  const lcv::Result<lcv::EvaluationReport> again = small_run(options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(lcv::evaluation_digest_text(*again), lcv::evaluation_digest_text(*report));
  EXPECT_EQ(again->allocations_after_init, -1);  // not counted without the hook
}

TEST(EvaluationRun, WritersProduceTheReportAndFailLoudly) {
  lcv::EvaluationOptions options;
  ASSERT_TRUE(small_run_options("8", &options).ok());  // not the default (7)
  options.map_solves = 1;
  const lcv::Result<lcv::EvaluationReport> report = small_run(options);
  ASSERT_TRUE(report.ok()) << report.status().message();
  // The JSON report, through a temporary file.
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  ASSERT_TRUE(lcv::write_evaluation_json(*report, file, "report.json").ok());
  std::rewind(file);
  std::string json;
  for (int c = std::fgetc(file); c != EOF; c = std::fgetc(file)) {
    json += static_cast<char>(c);
  }
  std::fclose(file);
  EXPECT_EQ(json.rfind("{\n  \"route\": \"campus\",\n  \"frames\": 100,\n", 0), 0U) << json;
  EXPECT_NE(json.find("\n  \"setting\": \"8\",\n  \"default\": false,\n"), std::string::npos);
  EXPECT_NE(json.find("\"pr_curve\": [{\"threshold\": 8, "), std::string::npos);
  EXPECT_EQ(json.substr(json.size() - 4), "]\n}\n");
  // Every writer on a full device: the status names the file and says the write failed.
  std::vector<std::pair<std::string, lcv::Status>> failures;
  for (const lcv::EvaluationFile& output : lcv::evaluation_files()) {
    std::FILE* full = std::fopen("/dev/full", "w");
    ASSERT_NE(full, nullptr);
    const std::string path = std::string("curves/") + output.name;
    failures.emplace_back(path, output.write(*report, full, path.c_str()));
    std::fclose(full);
  }
  EXPECT_EQ(failures.size(), 10U);
  for (const auto& failure : failures) {
    ASSERT_FALSE(failure.second.ok()) << failure.first;
    const std::string message = failure.second.message();
    EXPECT_EQ(message.rfind(failure.first + ": writing failed: ", 0), 0U) << message;
  }
  std::FILE* full = std::fopen("/dev/full", "w");
  ASSERT_NE(full, nullptr);
  EXPECT_FALSE(lcv::write_step_times_csv(*report, full, "steps.csv").ok());
  EXPECT_FALSE(lcv::write_evaluation_json(*report, full, "report.json").ok());
  std::fclose(full);
  // A stream that never opened.
  const lcv::Status not_open = lcv::evaluation_files()[0].write(*report, nullptr, "pr.csv");
  EXPECT_NE(std::string(not_open.message()).find("pr.csv"), std::string::npos);
}
