#pragma once
// Small SVG charts for run reports: lines, steps and points over time, with axes and a
// legend. Self-contained text, so a report is one HTML file that opens anywhere.
#include <optional>
#include <string>
#include <vector>

namespace masa::report {

struct ChartSeries {
  enum class Style { Line, Steps, Points } style = Style::Line;
  std::string name;
  std::string color;  // CSS colour
  std::vector<double> x, y;
  std::vector<double> size;  // Points: radius per point (empty = 2)
  bool dashed = false;
};

struct Chart {
  std::string title, x_label, y_label;
  std::optional<double> y_min, y_max, x_min, x_max;
  std::optional<double> y_step;  // tick spacing (default: 1, 2 or 5 × 10^n)
  std::vector<ChartSeries> series;
  int width = 900, height = 320;
};

std::string chart_to_svg(const Chart& chart);

// A distinguishable colour for series number i.
std::string series_color(int i);

}  // namespace masa::report
