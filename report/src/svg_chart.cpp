#include "masa/report/svg_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace masa::report {

std::string series_color(int i) {
  static const char* palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                  "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};
  return palette[static_cast<size_t>(i) % 10];
}

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// A "nice" tick step for a range: 1, 2 or 5 times a power of ten.
double nice_step(double range, int target_ticks) {
  if (!(range > 0)) return 1.0;
  const double raw = range / target_ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

std::string num(double v) {
  char b[32];
  if (std::abs(v) >= 1000 || v == std::floor(v)) {
    std::snprintf(b, sizeof b, "%g", v);
  } else {
    std::snprintf(b, sizeof b, "%.3g", v);
  }
  return b;
}

}  // namespace

std::string chart_to_svg(const Chart& c) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : c.series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (c.x_min) x0 = *c.x_min;
  if (c.x_max) x1 = *c.x_max;
  if (c.y_min) y0 = *c.y_min;
  if (c.y_max) y1 = *c.y_max;
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  const double ml = 60, mr = 150, mt = 30, mb = 45;
  const double pw = c.width - ml - mr, ph = c.height - mt - mb;
  auto px = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return mt + (1.0 - (y - y0) / (y1 - y0)) * ph; };

  std::ostringstream o;
  o.precision(6);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << c.width << "\" height=\"" << c.height << "\" viewBox=\"0 0 "
    << c.width << " " << c.height << "\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << ml << "\" y=\"18\" font-size=\"14\" font-weight=\"bold\">" << esc(c.title) << "</text>\n";
  // Grid and ticks.
  const double xs = nice_step(x1 - x0, 10), ys = c.y_step ? *c.y_step : nice_step(y1 - y0, 6);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-9; t += xs) {
    o << "<line x1=\"" << px(t) << "\" y1=\"" << mt << "\" x2=\"" << px(t) << "\" y2=\"" << mt + ph << "\" stroke=\"#e5e5e5\"/>";
    o << "<text x=\"" << px(t) << "\" y=\"" << mt + ph + 16 << "\" text-anchor=\"middle\">" << num(t) << "</text>\n";
  }
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-9; t += ys) {
    o << "<line x1=\"" << ml << "\" y1=\"" << py(t) << "\" x2=\"" << ml + pw << "\" y2=\"" << py(t) << "\" stroke=\"#e5e5e5\"/>";
    o << "<text x=\"" << ml - 6 << "\" y=\"" << py(t) + 4 << "\" text-anchor=\"end\">" << num(t) << "</text>\n";
  }
  o << "<rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << pw << "\" height=\"" << ph << "\" fill=\"none\" stroke=\"#333\"/>\n";
  o << "<text x=\"" << ml + pw / 2 << "\" y=\"" << c.height - 8 << "\" text-anchor=\"middle\">" << esc(c.x_label) << "</text>\n";
  o << "<text transform=\"translate(14," << mt + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << esc(c.y_label) << "</text>\n";
  o << "<clipPath id=\"plot\"><rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << pw << "\" height=\"" << ph << "\"/></clipPath>\n";
  o << "<g clip-path=\"url(#plot)\">\n";
  for (const auto& s : c.series) {
    const size_t n = std::min(s.x.size(), s.y.size());
    if (s.style == ChartSeries::Style::Points) {
      o << "<g fill=\"" << s.color << "\" fill-opacity=\"0.6\">";
      for (size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i])) continue;
        const double r = i < s.size.size() ? s.size[i] : 2.0;
        o << "<circle cx=\"" << px(s.x[i]) << "\" cy=\"" << py(s.y[i]) << "\" r=\"" << r << "\"/>";
      }
      o << "</g>\n";
      continue;
    }
    o << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"1.5\"" << (s.dashed ? " stroke-dasharray=\"6 4\"" : "")
      << " points=\"";
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.y[i])) continue;
      if (s.style == ChartSeries::Style::Steps && i > 0) o << px(s.x[i]) << "," << py(s.y[i - 1]) << " ";
      o << px(s.x[i]) << "," << py(s.y[i]) << " ";
    }
    o << "\"/>\n";
  }
  o << "</g>\n";
  // A fixed range that cuts data says so (a chart never hides points silently).
  size_t outside = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : c.series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || (s.y[i] >= y0 && s.y[i] <= y1)) continue;
      ++outside;
      lo = std::min(lo, s.y[i]);
      hi = std::max(hi, s.y[i]);
    }
  }
  if (outside > 0) {
    o << "<text x=\"" << ml + 6 << "\" y=\"" << mt + 14 << "\" fill=\"#b00\">" << outside
      << " points outside the y range not shown (" << num(lo) << " to " << num(hi) << ")</text>\n";
  }
  // Legend.
  double ly = mt + 10;
  for (const auto& s : c.series) {
    if (s.name.empty()) continue;
    o << "<rect x=\"" << ml + pw + 12 << "\" y=\"" << ly - 8 << "\" width=\"14\" height=\"8\" fill=\"" << s.color << "\"/>";
    o << "<text x=\"" << ml + pw + 32 << "\" y=\"" << ly << "\">" << esc(s.name) << "</text>\n";
    ly += 16;
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace masa::report
