#include "lcv/evaluation/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <utility>

namespace lcv {

namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

// A "nice" tick step for a span: 1, 2 or 5 times a power of ten, about 5 ticks.
double tick_step(double span) {
  const double raw = span / 5.0;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / power;
  return (fraction < 1.5 ? 1.0 : fraction < 3.5 ? 2.0 : fraction < 7.5 ? 5.0 : 10.0) * power;
}

}  // namespace

SvgPlot::SvgPlot(std::string title, std::string x_label, std::string y_label)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)) {}

void SvgPlot::add_line(std::string name, std::vector<double> x, std::vector<double> y,
                       std::string colour, double width) {
  series_.push_back(
      {std::move(name), Kind::kLine, std::move(x), std::move(y), {}, {}, std::move(colour), width});
}

void SvgPlot::add_points(std::string name, std::vector<double> x, std::vector<double> y,
                         std::string colour, double radius) {
  series_.push_back({std::move(name),
                     Kind::kPoints,
                     std::move(x),
                     std::move(y),
                     {},
                     {},
                     std::move(colour),
                     radius});
}

void SvgPlot::add_segments(std::string name, std::vector<double> x0, std::vector<double> y0,
                           std::vector<double> x1, std::vector<double> y1, std::string colour) {
  series_.push_back({std::move(name), Kind::kSegments, std::move(x0), std::move(y0), std::move(x1),
                     std::move(y1), std::move(colour), 0.8});
}

void SvgPlot::set_range(double x_min, double x_max, double y_min, double y_max) {
  fixed_range_ = true;
  x_min_ = x_min;
  x_max_ = x_max;
  y_min_ = y_min;
  y_max_ = y_max;
}

std::string SvgPlot::render(int width, int height) const {
  double x_min = x_min_, x_max = x_max_, y_min = y_min_, y_max = y_max_;
  if (!fixed_range_) {
    x_min = y_min = std::numeric_limits<double>::infinity();
    x_max = y_max = -std::numeric_limits<double>::infinity();
    for (const Series& s : series_) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        x_min = std::min(x_min, s.x[i]);
        x_max = std::max(x_max, s.x[i]);
        y_min = std::min(y_min, s.y[i]);
        y_max = std::max(y_max, s.y[i]);
      }
      for (std::size_t i = 0; i < s.x1.size(); ++i) {
        x_min = std::min(x_min, s.x1[i]);
        x_max = std::max(x_max, s.x1[i]);
        y_min = std::min(y_min, s.y1[i]);
        y_max = std::max(y_max, s.y1[i]);
      }
    }
    if (!std::isfinite(x_min)) {
      x_min = y_min = 0.0;
      x_max = y_max = 1.0;
    }
    if (x_max - x_min < 1e-9) {
      x_max = x_min + 1.0;
    }
    if (y_max - y_min < 1e-9) {
      y_max = y_min + 1.0;
    }
  }
  // The legend sits right of the plot: as wide as its longest name (about 7 px a character at
  // font size 12), so that no name is clipped.
  std::size_t longest = 0;
  for (const Series& s : series_) {
    longest = std::max(longest, s.name.size());
  }
  const double left = 70, top = 40, bottom = 55;
  const double right = std::max(170.0, 44.0 + 7.0 * static_cast<double>(longest));
  double plot_width = width - left - right;
  double plot_height = height - top - bottom;
  double x_scale = plot_width / (x_max - x_min);
  double y_scale = plot_height / (y_max - y_min);
  if (equal_aspect_) {
    const double scale = std::min(x_scale, y_scale);
    x_scale = y_scale = scale;
    plot_width = (x_max - x_min) * scale;
    plot_height = (y_max - y_min) * scale;
  }
  auto px = [&](double x) { return left + (x - x_min) * x_scale; };
  auto py = [&](double y) { return top + plot_height - (y - y_min) * y_scale; };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
      << escape(title_) << "</text>\n"
      << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << plot_width << "\" height=\""
      << plot_height << "\" fill=\"none\" stroke=\"black\"/>\n";
  const double x_step = tick_step(x_max - x_min);
  for (double t = std::ceil(x_min / x_step) * x_step; t <= x_max + 1e-9; t += x_step) {
    svg << "<line x1=\"" << px(t) << "\" y1=\"" << top + plot_height << "\" x2=\"" << px(t)
        << "\" y2=\"" << top + plot_height + 5 << "\" stroke=\"black\"/><text x=\"" << px(t)
        << "\" y=\"" << top + plot_height + 18 << "\" text-anchor=\"middle\">" << number(t)
        << "</text>\n";
  }
  const double y_step = tick_step(y_max - y_min);
  for (double t = std::ceil(y_min / y_step) * y_step; t <= y_max + 1e-9; t += y_step) {
    svg << "<line x1=\"" << left - 5 << "\" y1=\"" << py(t) << "\" x2=\"" << left << "\" y2=\""
        << py(t) << "\" stroke=\"black\"/><text x=\"" << left - 8 << "\" y=\"" << py(t) + 4
        << "\" text-anchor=\"end\">" << number(t) << "</text>\n";
  }
  svg << "<text x=\"" << left + plot_width / 2 << "\" y=\"" << height - 12
      << "\" text-anchor=\"middle\">" << escape(x_label_) << "</text>\n"
      << "<text x=\"16\" y=\"" << top + plot_height / 2 << "\" text-anchor=\"middle\" "
      << "transform=\"rotate(-90 16 " << top + plot_height / 2 << ")\">" << escape(y_label_)
      << "</text>\n";
  int legend = 0;
  for (const Series& s : series_) {
    if (s.kind == Kind::kLine && !s.x.empty()) {
      svg << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\"" << s.size
          << "\" points=\"";
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        svg << px(s.x[i]) << "," << py(s.y[i]) << " ";
      }
      svg << "\"/>\n";
    } else if (s.kind == Kind::kPoints) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        svg << "<circle cx=\"" << px(s.x[i]) << "\" cy=\"" << py(s.y[i]) << "\" r=\"" << s.size
            << "\" fill=\"" << s.colour << "\"/>\n";
      }
    } else if (s.kind == Kind::kSegments) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        svg << "<line x1=\"" << px(s.x[i]) << "\" y1=\"" << py(s.y[i]) << "\" x2=\"" << px(s.x1[i])
            << "\" y2=\"" << py(s.y1[i]) << "\" stroke=\"" << s.colour << "\" stroke-width=\""
            << s.size << "\" opacity=\"0.6\"/>\n";
      }
    }
    if (!s.name.empty()) {
      const double ly = top + 10 + 18 * legend++;
      svg << "<rect x=\"" << left + plot_width + 12 << "\" y=\"" << ly - 8
          << "\" width=\"14\" height=\"10\" fill=\"" << s.colour << "\"/><text x=\""
          << left + plot_width + 32 << "\" y=\"" << ly + 1 << "\">" << escape(s.name)
          << "</text>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace lcv
