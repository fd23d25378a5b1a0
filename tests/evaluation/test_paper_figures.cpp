// The paper's Fig. P(c)/(d) per rule and Fig. T (evaluation_run.hpp, paper_figures.hpp): the
// per-rule windows add up to the totals and follow each setting's rules, the hypothesis'
// trajectory error separates true loops from wrong ones, and fig_t.csv reads back what was
// written, refusing a malformed line by file, line and field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "lcv/core/config.hpp"
#include "lcv/evaluation/evaluation_run.hpp"
#include "lcv/evaluation/paper_figures.hpp"

namespace {

// A 200-frame campus drive of 2 m frames that revisits its 2 x 2 grid of 40 m blocks many times.
lcv::Result<lcv::EvaluationReport> run_setting(const std::string& setting) {
  lcv::EvaluationOptions options;
  lcv::ConfigSchema schema;
  lcv::declare_evaluation_config(&schema, &options);
  const std::string text =
      "route:\n  frames: 200\n  metres_per_frame: 2.0\n  block_metres: 40.0\n  blocks_x: 2\n"
      "  blocks_y: 2\nguided_sampling:\n  candidates_per_frame: 12\n  constraint_capacity: 20000\n"
      "  verified_history: 20000\n  frame_capacity: 500\n  hypotheses: 32\n  setting: \"" +
      setting + "\"\n";
  const lcv::Status loaded = lcv::load_config_text(text, "campus.yaml", schema);
  if (!loaded.ok()) {
    return loaded;
  }
  lcv::Result<lcv::Route> route = lcv::evaluation_route(options, "");
  if (!route.ok()) {
    return route.status();
  }
  return lcv::run_evaluation(*route, options);
}

// One run per setting for the whole test program (each takes 0.1-0.4 s on the host, 30x that
// under qemu).
const lcv::Result<lcv::EvaluationReport>& campus_run(const std::string& setting) {
  static std::map<std::string, lcv::Result<lcv::EvaluationReport>> runs;
  auto found = runs.find(setting);
  if (found == runs.end()) {
    found = runs.emplace(setting, run_setting(setting)).first;
  }
  return found->second;
}

double sum(const std::vector<double>& values) {
  double total = 0;
  for (double v : values) {
    total += v;
  }
  return total;
}

}  // namespace

TEST(PaperFigures, PerRuleWindowsAddUpToTheTotalsAndFollowTheSettingsRules) {
  for (const char* setting : {"13", "3", "1"}) {
    SCOPED_TRACE(setting);
    const lcv::Result<lcv::EvaluationReport>& report = campus_run(setting);
    ASSERT_TRUE(report.ok()) << report.status().message();
    const std::size_t windows = report->window_verified.size();
    ASSERT_GT(windows, 1U);
    for (std::size_t w = 0; w < windows; ++w) {
      double verified = 0, matched = 0, correct = 0;
      for (std::size_t r = 0; r < lcv::kWindowRules; ++r) {
        verified += report->rule_window_verified[r][w];
        matched += report->rule_window_matched[r][w];
        correct += report->rule_window_correct[r][w];
        EXPECT_LE(report->rule_window_correct[r][w], report->rule_window_matched[r][w]);
        EXPECT_LE(report->rule_window_matched[r][w], report->rule_window_verified[r][w]);
      }
      EXPECT_EQ(verified, report->window_verified[w]) << w;
      EXPECT_EQ(matched, report->window_matched[w]) << w;
      EXPECT_EQ(correct, report->window_correct[w]) << w;
    }
    // Each rule's total is the sampler's count of the verifications it chose.
    const std::uint64_t* by_rule = report->statistics.draws_by_rule;
    const auto rule = [&](lcv::DrawRule r) { return by_rule[static_cast<int>(r)]; };
    EXPECT_EQ(sum(report->rule_window_verified[0]),
              rule(lcv::DrawRule::kUniform) + rule(lcv::DrawRule::kFallbackUniform));
    EXPECT_EQ(sum(report->rule_window_verified[1]), rule(lcv::DrawRule::kNeighbour));
    EXPECT_EQ(sum(report->rule_window_verified[2]), rule(lcv::DrawRule::kTrajectory));
    const std::string name = setting;
    if (name == "13") {  // uniform : NS : TS = .5 : .25 : .25 -- every rule chose pairs
      EXPECT_GT(sum(report->rule_window_verified[1]), 0);
      EXPECT_GT(sum(report->rule_window_verified[2]), 0);
    } else if (name == "3") {  // TS alone (its fallbacks count as uniform)
      EXPECT_EQ(sum(report->rule_window_verified[1]), 0);
      EXPECT_GT(sum(report->rule_window_verified[2]), 0);
    } else {  // uniform alone
      EXPECT_EQ(sum(report->rule_window_verified[0]), report->all_draws);
    }
    EXPECT_EQ(report->all_draws, static_cast<double>(report->verifications.size()));
    EXPECT_EQ(report->all_success, sum(report->window_correct));
  }
}

TEST(PaperFigures, HypothesisErrorSeparatesTrueLoopsFromWrongOnes) {
  const lcv::Result<lcv::EvaluationReport>& report = campus_run("7");
  ASSERT_TRUE(report.ok()) << report.status().message();
  double true_sum = 0, wrong_sum = 0, true_count = 0, wrong_count = 0, ts = 0;
  for (const lcv::EvaluationVerification& v : report->verifications) {
    if (v.rule == lcv::DrawRule::kTrajectory) {
      ++ts;
      ASSERT_GE(v.hypothesis_error_m, 0.0);  // every TS draw has its guiding hypothesis
    }
    if (v.hypothesis_error_m < 0) {
      continue;
    }
    (v.hypothesis_true_loop ? true_sum : wrong_sum) += v.hypothesis_error_m;
    (v.hypothesis_true_loop ? true_count : wrong_count) += 1;
  }
  ASSERT_GT(true_count, 0);
  ASSERT_GT(wrong_count, 0);
  std::printf("hypothesis trajectory error: true loops %.2f m (%.0f draws), wrong %.2f m (%.0f)\n",
              true_sum / true_count, true_count, wrong_sum / wrong_count, wrong_count);
  // A true loop's corrected cycle keeps only the odometry error of its few hundred metres; a wrong
  // loop moves its query end to another place (the grid's revisits are >= 10 m apart).
  EXPECT_LT(true_sum / true_count, 5.0);
  EXPECT_GT(wrong_sum / wrong_count, 2.0 * true_sum / true_count);
  double binned = 0;
  for (double draws : report->figure_t_draws) {
    binned += draws;
  }
  EXPECT_EQ(binned, ts);
}

TEST(PaperFigures, FigureTCsvReadsBackAndAMalformedLineIsNamed) {
  const lcv::Result<lcv::EvaluationReport>& report = campus_run("7");
  ASSERT_TRUE(report.ok()) << report.status().message();
  const std::string path = ::testing::TempDir() + "lcv_fig_t.csv";
  const lcv::EvaluationFile* writer = nullptr;
  for (const lcv::EvaluationFile& file : lcv::evaluation_files()) {
    writer = std::string(file.name) == "fig_t.csv" ? &file : writer;
  }
  ASSERT_NE(writer, nullptr);
  std::FILE* out = std::fopen(path.c_str(), "w");
  ASSERT_NE(out, nullptr);
  ASSERT_TRUE(writer->write(*report, out, path.c_str()).ok());
  std::fclose(out);
  std::vector<lcv::FigureTRow> rows;
  ASSERT_TRUE(lcv::read_figure_t_csv(path, &rows).ok());
  ASSERT_EQ(rows.size(), lcv::kFigureTBins);
  for (std::size_t b = 0; b < rows.size(); ++b) {
    EXPECT_EQ(rows[b].ts_draws, report->figure_t_draws[b]);
    EXPECT_DOUBLE_EQ(rows[b].error_min_m, report->figure_t_bounds[b]);
  }
  EXPECT_EQ(rows.back().error_max_m, -1.0);
  EXPECT_NEAR(rows[0].all_success_ratio, report->all_success / report->all_draws, 1e-6);

  // Fig. T(a) from it: one legend entry per run with enough TS draws, and the baseline.
  const lcv::SvgPlot plot = lcv::figure_t_plot({"uniform baseline", rows}, {{"guided", rows}}, 1);
  const std::string svg = plot.render();
  EXPECT_NE(svg.find(">guided</text>"), std::string::npos);
  EXPECT_NE(svg.find(">uniform baseline</text>"), std::string::npos);

  // A field that is not a number: file, line and field named.
  {
    std::ofstream bad(path);
    bad << "hypothesis_error_min_m,hypothesis_error_max_m,ts_draws,ts_success_ratio,"
           "uniform_success_ratio,all_success_ratio\n0,5,10,0.5,0.1,0.2\n5,10,many,0.5,0.1,0.2\n";
  }
  const lcv::Status malformed = lcv::read_figure_t_csv(path, &rows);
  ASSERT_FALSE(malformed.ok());
  EXPECT_EQ(std::string(malformed.message()), path + ":3: field ts_draws: expected a number");
  {
    std::ofstream bad(path);
    bad << "threshold,precision\n";
  }
  EXPECT_FALSE(lcv::read_figure_t_csv(path, &rows).ok());
  EXPECT_FALSE(lcv::read_figure_t_csv(path + ".missing", &rows).ok());
  std::remove(path.c_str());
}
