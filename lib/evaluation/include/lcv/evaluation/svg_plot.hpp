// SvgPlot: line and point plots written as SVG by the project itself (no plotting dependency), for
// the precision-recall curves, trajectories and the paper's figures. Offline tool: allocates.
// render() returns the SVG text; the callers write it (atomically: lcv_eval, the demo).
#pragma once

#include <string>
#include <vector>

#include "lcv/core/status.hpp"

namespace lcv {

class SvgPlot {
 public:
  SvgPlot(std::string title, std::string x_label, std::string y_label);

  /// A polyline series.
  void add_line(std::string name, std::vector<double> x, std::vector<double> y, std::string colour,
                double width = 1.5);
  /// A series of dots.
  void add_points(std::string name, std::vector<double> x, std::vector<double> y,
                  std::string colour, double radius = 2.0);
  /// Line segments (x0, y0) -> (x1, y1), e.g. loop closures on a trajectory.
  void add_segments(std::string name, std::vector<double> x0, std::vector<double> y0,
                    std::vector<double> x1, std::vector<double> y1, std::string colour);
  /// Fixed axis ranges (otherwise fitted to the data); equal_aspect for maps.
  void set_range(double x_min, double x_max, double y_min, double y_max);
  void set_equal_aspect(bool equal) { equal_aspect_ = equal; }

  [[nodiscard]] std::string render(int width = 720, int height = 540) const;

 private:
  enum class Kind { kLine, kPoints, kSegments };
  struct Series {
    std::string name;
    Kind kind = Kind::kLine;
    std::vector<double> x, y, x1, y1;
    std::string colour;
    double size = 1.5;
  };
  std::string title_, x_label_, y_label_;
  std::vector<Series> series_;
  bool fixed_range_ = false;
  bool equal_aspect_ = false;
  double x_min_ = 0, x_max_ = 1, y_min_ = 0, y_max_ = 1;
};

}  // namespace lcv
