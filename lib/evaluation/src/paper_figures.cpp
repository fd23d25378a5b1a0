#include "lcv/evaluation/paper_figures.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace lcv {
namespace {

constexpr const char* kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd",
                                    "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#000000"};
constexpr std::size_t kColourCount = sizeof(kColours) / sizeof(kColours[0]);

// The x of bin `row` in Fig. T(a): its centre, the open bin at 1.5 times its lower bound.
double bin_position(const FigureTRow& row) {
  return row.error_max_m < 0.0 ? 1.5 * row.error_min_m : 0.5 * (row.error_min_m + row.error_max_m);
}

}  // namespace

Status read_figure_t_csv(const std::string& path, std::vector<FigureTRow>* rows) {
  rows->clear();
  std::ifstream file(path);
  if (!file) {
    return Status::error(StatusCode::kIoError, "%s: cannot read: %s", path.c_str(),
                         std::strerror(errno));
  }
  static const char* const kFields[] = {
      "hypothesis_error_min_m", "hypothesis_error_max_m", "ts_draws",
      "ts_success_ratio",       "uniform_success_ratio",  "all_success_ratio"};
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    if (line_number == 1) {
      if (line.rfind("hypothesis_error_min_m,", 0) != 0) {
        return Status::error(StatusCode::kParseError,
                             "%s:1: not a fig_t.csv header (expected hypothesis_error_min_m,...)",
                             path.c_str());
      }
      continue;
    }
    if (line.empty()) {
      continue;
    }
    double values[6] = {};
    std::istringstream fields(line);
    std::string field;
    for (std::size_t f = 0; f < 6; ++f) {
      char* end = nullptr;
      const bool read = std::getline(fields, field, ',') && !field.empty();
      if (read) {
        values[f] = std::strtod(field.c_str(), &end);
      }
      if (!read || end != field.c_str() + field.size()) {
        return Status::error(StatusCode::kParseError, "%s:%zu: field %s: expected a number",
                             path.c_str(), line_number, kFields[f]);
      }
    }
    rows->push_back(FigureTRow{values[0], values[1], values[2], values[3], values[4], values[5]});
  }
  if (rows->empty()) {
    return Status::error(StatusCode::kParseError, "%s: no bins after the header", path.c_str());
  }
  return Status();
}

SvgPlot figure_t_plot(const NamedFigureT& uniform_baseline, const std::vector<NamedFigureT>& guided,
                      double minimum_ts_draws) {
  SvgPlot plot("Fig. T(a): success ratio of TS-guided draws against uniform sampling",
               "hypothesis trajectory error (m)", "success ratio");
  double x_min = 0.0, x_max = 1.0;  // of the guided lines: the baseline spans the same
  bool any = false;
  double highest = 0.0;  // of everything drawn: the y range
  for (std::size_t g = 0; g < guided.size(); ++g) {
    std::vector<double> x, y;
    for (const FigureTRow& row : guided[g].rows) {
      if (row.ts_draws >= minimum_ts_draws && row.ts_draws > 0) {
        x.push_back(bin_position(row));
        y.push_back(row.ts_success_ratio);
        highest = std::max(highest, row.ts_success_ratio);
      }
    }
    if (x.empty()) {
      continue;
    }
    x_min = any ? std::min(x_min, x.front()) : x.front();
    x_max = any ? std::max(x_max, x.back()) : x.back();
    any = true;
    plot.add_line(guided[g].name, x, y, kColours[g % kColourCount], 2.0);
  }
  if (!uniform_baseline.rows.empty()) {
    const double ratio = uniform_baseline.rows.front().all_success_ratio;
    plot.add_line(uniform_baseline.name, {x_min, x_max}, {ratio, ratio}, "#7f7f7f", 1.5);
    highest = std::max(highest, ratio);
  }
  plot.set_range(0, x_max, 0, highest > 0 ? std::min(1.0, 1.1 * highest) : 1.0);
  return plot;
}

SvgPlot figure_tb_plot(const std::vector<NamedFigureT>& runs, const std::string& runs_label) {
  SvgPlot plot("Fig. T(b): success ratio of every draw, per setting", runs_label, "success ratio");
  std::vector<double> x, y;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (!runs[r].rows.empty()) {
      x.push_back(static_cast<double>(r + 1));
      y.push_back(runs[r].rows.front().all_success_ratio);
    }
  }
  plot.add_points("success ratio", x, y, "#1f77b4", 4.0);
  const double highest = y.empty() ? 1.0 : *std::max_element(y.begin(), y.end());
  plot.set_range(0, static_cast<double>(runs.size() + 1), 0, highest > 0 ? 1.15 * highest : 1.0);
  return plot;
}

}  // namespace lcv
