// The paper's Fig. T over several lcv_eval runs: read back from the fig_t.csv files the runs
// wrote (evaluation_files()), so that the figure can compare settings. docs/results.md shows them
// (toolchains/run_results.sh makes them with `lcv_eval --combine-fig-t` and `--combine-fig-tb`).
//
// - Fig. T(a): the success ratio (a verified pair matched at the run's TH and a true loop) of
//   TS-guided draws per bin of the guiding hypothesis' trajectory error
//   (EvaluationVerification::hypothesis_error_m), one line per guided run, against the success
//   ratio of a run of setting 1 (uniform sampling only: the paper's "UNIFORM") as a horizontal
//   line.
// - Fig. T(b): the success ratio of every draw of each run, one point per run.
//
// Contract
// - read_figure_t_csv() allocates the rows; errors (kIoError, kParseError) name the file, the line
//   and the field. The plots allocate their series. Not on any per-frame path.
#pragma once

#include <string>
#include <vector>

#include "lcv/core/status.hpp"
#include "lcv/evaluation/svg_plot.hpp"

namespace lcv {

/// One line of fig_t.csv: a bin of hypothesis error.
struct FigureTRow {
  double error_min_m = 0.0;
  double error_max_m = -1.0;  ///< -1: the open last bin
  double ts_draws = 0.0;
  double ts_success_ratio = 0.0;
  double uniform_success_ratio = 0.0;  ///< the run's uniform and fallback draws (every line)
  double all_success_ratio = 0.0;      ///< every draw of the run (every line)
};

/// A run's fig_t.csv under a display name.
struct NamedFigureT {
  std::string name;
  std::vector<FigureTRow> rows;
};

/// Reads a fig_t.csv (header line, then one row per bin; at least one row).
[[nodiscard]] Status read_figure_t_csv(const std::string& path, std::vector<FigureTRow>* rows);

/// Fig. T(a). Bins with fewer than `minimum_ts_draws` TS draws are left out of a run's line (their
/// ratio is noise); the open last bin is drawn at 1.5 times its lower bound.
[[nodiscard]] SvgPlot figure_t_plot(const NamedFigureT& uniform_baseline,
                                    const std::vector<NamedFigureT>& guided,
                                    double minimum_ts_draws);

/// Fig. T(b): run r (0-based) at x = r + 1, labelled by the x-axis title `runs_label`.
[[nodiscard]] SvgPlot figure_tb_plot(const std::vector<NamedFigureT>& runs,
                                     const std::string& runs_label);

}  // namespace lcv
