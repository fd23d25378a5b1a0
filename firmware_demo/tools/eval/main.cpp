// lcv_eval: runs the guided sampler on the constraint-level simulator and evaluates it as the paper
// does (section IV; MISSION.md "Evaluation protocol").
//
//   lcv_eval [--trajectory KITTI_POSES.txt] [--config FILE.yaml] [--frames N]
//            [--pairs-per-frame K] [--setting SETTING] [--seed N]
//            [--report FILE.json] [--out DIR] [--step-times FILE.csv] [--quiet]
//
// Without --trajectory the built-in campus route of --frames frames is driven. Without --setting
// (or with --setting default) the shipped default (guided_sampling.setting's default,
// kDefaultSettingName) runs. The simulated verifier holds the last frame_store.capacity frames
// (the demo's 4000) and the sampler gets the same horizon. Prints a summary table; --report
// writes the JSON report (fields: docs/results.md); --out writes the curves as CSV and SVG plots.
// SETTING is a name of the strategy table (lcv/guided_sampling/strategy.hpp; --list-settings).
//
// The run and every writer live in lib/evaluation (lcv/evaluation/evaluation_run.hpp); this tool
// parses the command line, gives the run its clock and allocation counter, and commits each output
// atomically (port/durable_file.hpp). A failed write names the file and exits 1.
#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "lcv/core/config.hpp"
#include "lcv/core/parse_number.hpp"
#include "lcv/evaluation/evaluation_run.hpp"
#include "lcv/evaluation/paper_figures.hpp"
#include "lcv/evaluation/svg_plot.hpp"
#include "lcv/guided_sampling/strategy.hpp"
#include "lcv/port/allocation_counter.hpp"
#include "lcv/port/clock.hpp"
#include "lcv/port/durable_file.hpp"

namespace {

struct Arguments {
  std::string trajectory;
  std::string config;
  std::string report;
  std::string out;
  std::string step_times;    // --step-times FILE.csv: frame,step_us per frame
  std::string digest;        // --digest FILE: the decision digest (docs/determinism.md)
  std::string digest_lines;  // --digest-lines FILE: every canonical line of the digest
  std::string golden;        // --golden FILE: compare the digest with it, exit 3 if different
  long frames = -1;
  long pairs_per_frame = -1;
  std::string setting;
  long long seed = -1;
  long map_solves = 20;              // main-map solves spread over the run (the last one after it)
  std::string combine_mode;          // --combine-pr, --combine-fig-t or --combine-fig-tb
  std::vector<std::string> combine;  // OUT.svg NAME=CSV ...
  bool quiet = false;
  bool cpu_time = false;  // --cpu-time: time the steps in thread CPU time (no preemption)
  // --no-sampler-horizon: the simulated frame store keeps its horizon but the sampler is not told
  // (the rule before issue 14: such draws spend a K slot and come back unavailable).
  bool no_sampler_horizon = false;
  // --audit-fallbacks: classify every TS fallback (an exact scan per fallback: slow).
  bool audit_fallbacks = false;
};

void usage() {
  std::fprintf(
      stderr,
      "usage: lcv_eval [--trajectory KITTI_POSES.txt] [--config FILE.yaml] [--frames N]\n"
      "                [--pairs-per-frame K] [--setting SETTING]\n"
      "                [--seed N] [--report FILE.json] [--out DIR] [--map-solves N]\n"
      "                [--step-times FILE.csv] [--cpu-time] [--no-sampler-horizon]\n"
      "                [--audit-fallbacks]\n"
      "                [--digest FILE] [--digest-lines FILE] [--golden FILE]\n"
      "                [--quiet]\n"
      "       lcv_eval --combine-pr OUT.svg NAME=pr_curve.csv ...   (one plot of many curves)\n"
      "       lcv_eval --combine-fig-t OUT.svg UNIFORM=fig_t.csv NAME=fig_t.csv ...\n"
      "                (Fig. T(a): TS runs against a setting-1 run; "
      "lcv/evaluation/paper_figures.hpp)\n"
      "       lcv_eval --combine-fig-tb OUT.svg NAME=fig_t.csv ...   (Fig. T(b): one point a run)\n"
      "       lcv_eval --list-settings   (every strategy's name, one a line)\n"
      "  SETTING: %s (lcv/guided_sampling/strategy.hpp)\n",
      lcv::strategy_names_text());
}

bool parse_arguments(int argc, char** argv, Arguments* arguments) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "lcv_eval: %s needs a value\n", flag.c_str());
        return nullptr;
      }
      return argv[++i];
    };
    // Range-checked (lcv/core/parse_number.hpp): no overflow, no trailing text.
    auto number = [&](long long* out, long long maximum) {
      const char* text = value();
      if (text == nullptr) {
        return false;
      }
      std::int64_t parsed = 0;
      const lcv::Status status = lcv::parse_integer(text, 0, maximum, flag.c_str(), &parsed);
      if (!status.ok()) {
        std::fprintf(stderr, "lcv_eval: %s\n", status.message());
        return false;
      }
      *out = parsed;
      return true;
    };
    long long n = 0;
    if (flag == "--trajectory" || flag == "--config" || flag == "--report" || flag == "--out" ||
        flag == "--setting" || flag == "--step-times" || flag == "--digest" ||
        flag == "--digest-lines" || flag == "--golden") {
      const char* text = value();
      if (text == nullptr) {
        return false;
      }
      (flag == "--trajectory"     ? arguments->trajectory
       : flag == "--config"       ? arguments->config
       : flag == "--report"       ? arguments->report
       : flag == "--out"          ? arguments->out
       : flag == "--setting"      ? arguments->setting
       : flag == "--digest"       ? arguments->digest
       : flag == "--digest-lines" ? arguments->digest_lines
       : flag == "--golden"       ? arguments->golden
                                  : arguments->step_times) = text;
    } else if (flag == "--combine-pr" || flag == "--combine-fig-t" || flag == "--combine-fig-tb") {
      arguments->combine_mode = flag;
      for (++i; i < argc; ++i) {
        arguments->combine.emplace_back(argv[i]);
      }
      const std::size_t needed = flag == "--combine-fig-t" ? 3 : 2;
      if (arguments->combine.size() < needed) {
        std::fprintf(stderr, "lcv_eval: %s needs OUT.svg and at least %zu NAME=CSV\n", flag.c_str(),
                     needed - 1);
        return false;
      }
    } else if (flag == "--map-solves") {
      if (!number(&n, 1000000)) {
        return false;
      }
      arguments->map_solves = static_cast<long>(n);
    } else if (flag == "--frames" || flag == "--pairs-per-frame" || flag == "--seed") {
      // Frame indices are 32-bit; K is at most 1000 (guided_sampling.pairs_per_frame's range).
      const long long maximum = flag == "--frames"            ? 4294967295LL
                                : flag == "--pairs-per-frame" ? 1000LL
                                                              : 9223372036854775807LL;
      if (!number(&n, maximum)) {
        return false;
      }
      if (flag == "--frames") {
        arguments->frames = static_cast<long>(n);
      } else if (flag == "--pairs-per-frame") {
        arguments->pairs_per_frame = static_cast<long>(n);
      } else {
        arguments->seed = n;
      }
    } else if (flag == "--cpu-time") {
      arguments->cpu_time = true;
    } else if (flag == "--no-sampler-horizon") {
      arguments->no_sampler_horizon = true;
    } else if (flag == "--audit-fallbacks") {
      arguments->audit_fallbacks = true;
    } else if (flag == "--quiet") {
      arguments->quiet = true;
    } else if (flag == "--list-settings") {
      for (const lcv::StrategyRow& row : lcv::kStrategies) {
        std::printf("%s\n", row.name);
      }
      std::exit(0);
    } else if (flag == "--help" || flag == "-h") {
      usage();
      std::exit(0);
    } else {
      std::fprintf(stderr, "lcv_eval: unknown argument '%s'\n", flag.c_str());
      usage();
      return false;
    }
  }
  return true;
}

// CLOCK_THREAD_CPUTIME_ID: the time this thread ran, so that a frame during which the OS ran
// another process does not count that time (the machine is shared).
class ThreadCpuClock final : public lcv::port::Clock {
 public:
  [[nodiscard]] std::uint64_t now_us() const noexcept override {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<std::uint64_t>(now.tv_sec) * 1000000U +
           static_cast<std::uint64_t>(now.tv_nsec) / 1000U;
  }
};

// Prints a failed status ("lcv_eval: <message>", which names the file and carries strerror).
bool report_status(const lcv::Status& status) {
  if (!status.ok()) {
    std::fprintf(stderr, "lcv_eval: %s\n", status.message());
  }
  return status.ok();
}

bool make_directory(const std::string& path) {
  if (mkdir(path.c_str(), 0755) == 0 || errno == EEXIST) {
    return true;
  }
  std::fprintf(stderr, "lcv_eval: cannot create the folder %s: %s\n", path.c_str(),
               std::strerror(errno));
  return false;
}

// Writes `plot` to `path` atomically (a failure keeps the old plot).
int write_plot(const lcv::SvgPlot& plot, const std::string& path, int width, int height) {
  lcv::port::OutputFile file(path);
  if (file.get() != nullptr) {
    const std::string svg = plot.render(width, height);
    std::fwrite(svg.data(), 1, svg.size(), file.get());
  }
  const lcv::Status written = file.commit();
  if (!written.ok()) {
    std::fprintf(stderr, "lcv_eval: %s\n", written.message());
    return 1;
  }
  return 0;
}

// --combine-fig-t / --combine-fig-tb: items[0] the plot, then NAME=fig_t.csv (for Fig. T(a) the
// first one is the uniform baseline).
int combine_figure_t(const std::string& mode, const std::vector<std::string>& items) {
  std::vector<lcv::NamedFigureT> runs;
  for (std::size_t i = 1; i < items.size(); ++i) {
    const std::size_t equals = items[i].find('=');
    if (equals == std::string::npos) {
      std::fprintf(stderr, "lcv_eval: %s: '%s' is not NAME=CSV\n", mode.c_str(), items[i].c_str());
      return 2;
    }
    lcv::NamedFigureT run;
    run.name = items[i].substr(0, equals);
    if (!report_status(lcv::read_figure_t_csv(items[i].substr(equals + 1), &run.rows))) {
      return 1;
    }
    runs.push_back(std::move(run));
  }
  if (mode == "--combine-fig-tb") {
    return write_plot(lcv::figure_tb_plot(runs, "setting"), items[0], 720, 540);
  }
  const lcv::NamedFigureT baseline = runs.front();
  runs.erase(runs.begin());
  return write_plot(lcv::figure_t_plot(baseline, runs, 20), items[0], 720, 540);
}

// --combine-pr: reads pr_curve.csv files (threshold,precision,recall,...) into one plot.
int combine_precision_recall(const std::vector<std::string>& items) {
  static const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf",
                                         "#000000", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896"};
  lcv::SvgPlot plot("precision-recall (TH swept)", "recall", "precision");
  for (std::size_t i = 1; i < items.size(); ++i) {
    const std::size_t equals = items[i].find('=');
    if (equals == std::string::npos) {
      std::fprintf(stderr, "lcv_eval: --combine-pr: '%s' is not NAME=CSV\n", items[i].c_str());
      return 2;
    }
    const std::string name = items[i].substr(0, equals);
    const std::string path = items[i].substr(equals + 1);
    std::FILE* file = std::fopen(path.c_str(), "r");
    if (file == nullptr) {
      std::fprintf(stderr, "lcv_eval: cannot read %s: %s\n", path.c_str(), std::strerror(errno));
      return 1;
    }
    std::vector<double> recall, precision;
    char line[256];
    int line_number = 0;
    while (std::fgets(line, sizeof(line), file) != nullptr) {
      ++line_number;
      unsigned threshold = 0;
      double p = 0.0, r = 0.0;
      if (line_number == 1) {
        continue;  // header
      }
      if (std::sscanf(line, "%u,%lf,%lf", &threshold, &p, &r) != 3) {
        std::fprintf(stderr, "lcv_eval: %s: line %d: expected threshold,precision,recall\n",
                     path.c_str(), line_number);
        std::fclose(file);
        return 1;
      }
      recall.push_back(r);
      precision.push_back(p);
    }
    std::fclose(file);
    plot.add_line(name, recall, precision, kColours[(i - 1) % 15], 1.6);
  }
  plot.set_range(0, 1, 0, 1.02);
  return write_plot(plot, items[0], 900, 600);
}

// Compares the digest text with a golden file, ignoring the golden's '#' comment lines; prints the
// first differing line. The golden files live in tests/golden/ (docs/determinism.md).
bool matches_golden(const std::string& text, const std::string& golden_path) {
  std::ifstream golden(golden_path);
  if (!golden) {
    std::fprintf(stderr, "lcv_eval: cannot read %s: %s\n", golden_path.c_str(),
                 std::strerror(errno));
    return false;
  }
  std::vector<std::string> expected;
  for (std::string line; std::getline(golden, line);) {
    if (!line.empty() && line[0] != '#') {
      expected.push_back(line);
    }
  }
  std::vector<std::string> produced;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    produced.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  for (std::size_t i = 0; i < std::max(expected.size(), produced.size()); ++i) {
    const std::string want = i < expected.size() ? expected[i] : "(end of file)";
    const std::string got = i < produced.size() ? produced[i] : "(end of digest)";
    if (want != got) {
      std::fprintf(stderr,
                   "lcv_eval: digest differs from %s at line %zu: expected '%s', got '%s'\n",
                   golden_path.c_str(), i + 1, want.c_str(), got.c_str());
      return false;
    }
  }
  std::fprintf(stderr, "lcv_eval: digest matches %s (%zu lines)\n", golden_path.c_str(),
               produced.size());
  return true;
}

// Writes `path` atomically (port/durable_file.hpp) with one of the report's writers, then adds it
// to `manifest` (if any); false, after printing the failure (the file and what failed), if not.
using ReportWriter = lcv::Status (*)(const lcv::EvaluationReport&, std::FILE*, const char*);
bool write_file(const std::string& path, ReportWriter write, const lcv::EvaluationReport& report,
                lcv::port::OutputManifest* manifest = nullptr) {
  lcv::port::OutputFile output(path);
  if (!report_status(output.open_status()) ||
      !report_status(write(report, output.get(), path.c_str())) ||
      !report_status(output.commit())) {
    return false;
  }
  if (manifest != nullptr) {
    manifest->add(output);
  }
  return true;
}

// Where the outputs go must be writable before the run, not after it.
bool outputs_writable(const Arguments& arguments) {
  for (const std::string* path : {&arguments.report, &arguments.step_times}) {
    const std::size_t slash = path->find_last_of('/');
    if (!path->empty() &&
        !report_status(lcv::port::check_directory_writable(
            slash == std::string::npos ? "." : path->substr(0, slash + 1).c_str()))) {
      return false;
    }
  }
  return arguments.out.empty() ||
         report_status(lcv::port::check_directory_writable(arguments.out.c_str()));
}

// The command line over the configuration file's values.
void apply_arguments(const Arguments& arguments, lcv::EvaluationOptions* options) {
  if (!arguments.setting.empty()) {
    options->sampler.setting = arguments.setting;
  }
  if (arguments.pairs_per_frame > 0) {
    options->sampler.values.pairs_per_frame = static_cast<std::size_t>(arguments.pairs_per_frame);
  }
  if (arguments.seed >= 0) {
    options->set_seed(static_cast<std::uint64_t>(arguments.seed));
  }
  options->map_solves = static_cast<std::size_t>(arguments.map_solves);
  options->sampler_horizon = !arguments.no_sampler_horizon;
  options->audit_fallbacks = arguments.audit_fallbacks;
}

// The digest text to --digest, compared with --golden: 0, 1 (a write failed) or 3 (differs).
int check_digest(const Arguments& arguments, const lcv::EvaluationReport& report) {
  if (arguments.digest.empty() && arguments.golden.empty()) {
    return 0;
  }
  const std::string text = lcv::evaluation_digest_text(report);
  if (!arguments.digest.empty()) {
    // Atomically (temporary file, fsync, rename): a failed write keeps the old digest.
    lcv::port::OutputFile file(arguments.digest);
    if (file.get() != nullptr) {
      std::fputs(text.c_str(), file.get());
    }
    const lcv::Status written = file.commit();
    if (!written.ok()) {
      std::fprintf(stderr, "lcv_eval: %s\n", written.message());
      return 1;
    }
  }
  return arguments.golden.empty() || matches_golden(text, arguments.golden) ? 0 : 3;
}

// --out: every curve file atomically (memory, temporary file, fsync, rename), then manifest.json.
bool write_curves(const std::string& directory, const lcv::EvaluationReport& report) {
  if (!make_directory(directory)) {
    return false;
  }
  lcv::port::OutputManifest manifest(directory);
  if (!report_status(manifest.begin())) {
    return false;
  }
  for (const lcv::EvaluationFile& file : lcv::evaluation_files()) {
    if (!write_file(directory + "/" + file.name, file.write, report, &manifest)) {
      return false;
    }
  }
  return report_status(manifest.commit());
}

std::uint64_t allocations_now(void* /*context*/) {
  const lcv::port::AllocationCounts counts = lcv::port::allocation_counts_now();
  return counts.allocations + counts.reallocations;
}

void print_digest_line(void* file, const char* line) {
  std::fprintf(static_cast<std::FILE*>(file), "%s\n", line);
}

}  // namespace

int main(int argc, char** argv) {
  Arguments arguments;
  if (!parse_arguments(argc, argv, &arguments)) {
    return 2;
  }
  if (!arguments.combine.empty()) {
    return arguments.combine_mode == "--combine-pr"
               ? combine_precision_recall(arguments.combine)
               : combine_figure_t(arguments.combine_mode, arguments.combine);
  }
  if (!outputs_writable(arguments)) {
    return 1;
  }
  // Configuration: defaults, the file, then the command line.
  lcv::ConfigSchema schema;
  lcv::EvaluationOptions options;
  lcv::declare_evaluation_config(&schema, &options);
  lcv::apply_config_defaults(schema);
  if (!arguments.config.empty() &&
      !report_status(lcv::load_config_file(arguments.config, schema))) {
    return 1;
  }
  apply_arguments(arguments, &options);
  const lcv::Result<lcv::Route> route =
      lcv::evaluation_route(options, arguments.trajectory,
                            arguments.frames > 0 ? static_cast<std::size_t>(arguments.frames) : 0);
  if (!report_status(route.status())) {
    return 1;
  }

  // The tool's side of the run: the clock, the allocation counter, progress and warnings.
  lcv::port::MonotonicClock wall_clock;
  ThreadCpuClock cpu_clock;
  const lcv::port::Clock& clock =
      arguments.cpu_time ? static_cast<const lcv::port::Clock&>(cpu_clock) : wall_clock;
  lcv::EvaluationHooks hooks;
  hooks.clock = clock.view();
  if (lcv::port::allocation_counting_active()) {  // else reported as not counted (-1, null)
    hooks.allocations.count = allocations_now;
  }
  if (!arguments.quiet) {
    hooks.progress = [](const lcv::EvaluationProgress& p) {
      std::fprintf(stderr, "lcv_eval: frame %u / %u (%.0f%%), %llu verified, %zu hypotheses\n",
                   p.frames_done, p.frames, 100.0 * p.frames_done / p.frames,
                   static_cast<unsigned long long>(p.verifications), p.hypotheses);
    };
  }
  hooks.warning = [](const char* message) { std::fprintf(stderr, "lcv_eval: %s\n", message); };
  // --digest-lines: into memory during the run, then atomically (temporary file, fsync, rename).
  std::unique_ptr<lcv::port::OutputFile> digest_lines;
  if (!arguments.digest_lines.empty()) {
    digest_lines = std::make_unique<lcv::port::OutputFile>(arguments.digest_lines);
    if (digest_lines->get() == nullptr) {
      std::fprintf(stderr, "lcv_eval: %s\n", digest_lines->open_status().message());
      return 1;
    }
    hooks.digest_sink = print_digest_line;
    hooks.digest_context = digest_lines->get();
  }

  const lcv::Result<lcv::EvaluationReport> report = lcv::run_evaluation(*route, options, hooks);
  if (digest_lines != nullptr) {
    const lcv::Status written = digest_lines->commit();
    if (!written.ok()) {
      std::fprintf(stderr, "lcv_eval: %s\n", written.message());
      return 1;
    }
  }
  if (!report_status(report.status()) ||
      !report_status(lcv::write_evaluation_summary(*report, stdout, "the standard output"))) {
    return 1;
  }
  if (!arguments.report.empty() &&
      !write_file(arguments.report, lcv::write_evaluation_json, *report)) {
    return 1;
  }
  if (const int digest = check_digest(arguments, *report); digest != 0) {
    return digest;
  }
  if (!arguments.step_times.empty() &&
      !write_file(arguments.step_times, lcv::write_step_times_csv, *report)) {
    return 1;
  }
  if (!arguments.out.empty() && !write_curves(arguments.out, *report)) {
    return 1;
  }
  return 0;
}
