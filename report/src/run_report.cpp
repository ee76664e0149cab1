#include "masa/report/run_report.hpp"

#include <cmath>
#include <functional>
#include <stdexcept>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "masa/metrics/doa_error.hpp"
#include "masa/report/svg_chart.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/scene_truth/scene_truth.hpp"
#include "masa/subprocess/subprocess.hpp"

namespace masa::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Calls use(message) for every line of a topic log. Fields are read with at() and typed get()
// (a missing field or an index past an array's end throws instead of reading garbage); any such
// error becomes a ConfigError naming the file and line.
void for_each_message(const fs::path& p, const std::function<void(const json&)>& use) {
  std::ifstream in(p);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    json m;
    try {
      m = json::parse(line);
    } catch (const json::exception& e) {
      throw rt::ConfigError(p.string() + ":" + std::to_string(n) + ": not a JSON line (" + e.what() + ")");
    }
    try {
      use(m);
    } catch (const json::exception& e) {
      throw rt::ConfigError(p.string() + ":" + std::to_string(n) + ": not the message masa run writes (" + e.what() + ")");
    } catch (const std::out_of_range& e) {
      throw rt::ConfigError(p.string() + ":" + std::to_string(n) + ": " + e.what());
    }
  }
}

double number(const json& j) { return j.get<double>(); }

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '<' ? std::string("&lt;") : c == '&' ? std::string("&amp;") : std::string(1, c);
  return o;
}

// Truth azimuth as a dense line (for plotting), wrapped like the estimates.
ChartSeries truth_series(const scene::TruthSource& s, double t_end, const std::string& color) {
  ChartSeries c;
  c.style = ChartSeries::Style::Line;
  c.dashed = true;
  c.color = color;
  c.name = "truth " + s.id;
  for (double t = 0; t <= t_end; t += 0.1) {
    c.x.push_back(t);
    c.y.push_back(metrics::truth_azimuth_at(s.azimuth, t));
  }
  return c;
}

void render_png(const fs::path& svg, const fs::path& png) {
  const auto r = subprocess::run({"rsvg-convert", "-o", png.string(), svg.string()});
  if (!r.ok()) {
    throw rt::ConfigError("rsvg-convert failed on " + svg.string() + " (" + r.describe() + (r.err.empty() ? "" : ": " + r.err) +
                          "; is librsvg2-bin installed? scripts/setup.sh installs it)");
  }
}

}  // namespace

json read_run_manifest(const fs::path& run_dir) {
  const fs::path manifest_path = run_dir / "manifest.json";
  if (!fs::exists(manifest_path)) {
    throw rt::ConfigError(run_dir.string() + ": not a run directory (no manifest.json; make one with `masa run`)");
  }
  std::ifstream in(manifest_path);
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw rt::ConfigError(manifest_path.string() + ": not valid JSON (" + e.what() + ")");
  }
}

std::optional<fs::path> scene_of_run(const json& manifest, const std::optional<fs::path>& given) {
  if (given) return given;
  if (!manifest.contains("input") || !manifest["input"].contains("path")) return std::nullopt;
  const fs::path guess = fs::path(manifest["input"]["path"].get<std::string>()).parent_path();
  if (fs::exists(guess / "truth.json")) return guess;
  return std::nullopt;
}

ReportResult write_report(const ReportRequest& req) {
  json manifest = read_run_manifest(req.run_dir);
  const double duration = manifest["input"].value("seconds", 0.0);
  const std::optional<fs::path> scene = scene_of_run(manifest, req.scene_dir);
  std::vector<scene::TruthSource> truth;
  std::vector<std::string> notices;
  if (scene) {
    // A truth file of another layout must not cost the whole report: it is drawn without truth.
    try {
      truth = scene::read_truth(*scene / "truth.json").sources;
    } catch (const scene::TruthError& e) {
      notices.push_back(std::string("truth not used: ") + e.what());
    }
  }
  const scene::TruthSource* target = nullptr;
  for (const auto& s : truth)
    if (s.role == "target") target = &s;
  if (target && target->azimuth.empty()) {
    notices.push_back("truth not used for the target: " + (*scene / "truth.json").string() + " gives its source '" +
                      target->id + "' no azimuth knots");
    target = nullptr;
  }

  const fs::path topics = req.run_dir / "topics";
  std::vector<std::pair<std::string, Chart>> charts;

  // 1. Sources over time: tracks with ids when soundloc published them, else raw θ_est.
  {
    Chart c;
    c.title = "Sources over time (soundloc)";
    c.x_label = "time (s)";
    c.y_label = "azimuth (°)";
    c.y_min = -180;
    c.y_max = 180;
    c.y_step = 45;
    c.x_min = 0;
    c.x_max = duration;
    std::map<int, ChartSeries> tracks;
    if (fs::exists(topics / "masa_tracks.jsonl")) {
      for_each_message(topics / "masa_tracks.jsonl", [&](const json& m) {
        const double t = number(m.at("t"));
        for (const auto& tr : m.at("msg").at("tracks")) {
          auto& s = tracks[tr.at("id").get<int>()];
          s.style = ChartSeries::Style::Points;
          s.x.push_back(t);
          s.y.push_back(number(tr.at("azimuth")));
          s.size.push_back(1.0 + std::min(4.0, number(tr.at("confidence")) / 4.0));
        }
      });
      int i = 0;
      for (auto& [id, s] : tracks) {
        s.name = "track " + std::to_string(id);
        s.color = series_color(i++);
        c.series.push_back(s);
      }
    } else if (fs::exists(topics / "theta_est.jsonl")) {
      ChartSeries s;
      s.style = ChartSeries::Style::Points;
      s.name = "θ_est";
      s.color = series_color(0);
      for_each_message(topics / "theta_est.jsonl", [&](const json& m) {
        const double t = number(m.at("t"));
        const json& doas = m.at("msg").at("doas");
        const json& confs = m.at("msg").at("confs");
        if (doas.size() != confs.size())
          throw std::out_of_range(std::to_string(doas.size()) + " doas but " + std::to_string(confs.size()) + " confs");
        for (size_t k = 0; k < doas.size(); ++k) {
          s.x.push_back(t);
          s.y.push_back(number(doas.at(k)));
          s.size.push_back(1.0 + std::min(4.0, number(confs.at(k)) / 4.0));
        }
      });
      c.series.push_back(s);
    }
    if (!c.series.empty()) {
      int i = 0;
      for (const auto& s : truth) {
        if (!s.azimuth.empty()) c.series.push_back(truth_series(s, duration, i++ == 0 ? "#000" : "#888"));
      }
      charts.emplace_back("sources", c);
    }
  }

  // 2. θ_corr, the direction the beamformer is steered at.
  std::vector<metrics::TimedAngle> theta;
  if (fs::exists(topics / "theta.jsonl")) {
    Chart c;
    c.title = "Steering direction θ_corr (/theta)";
    c.x_label = "time (s)";
    c.y_label = "azimuth (°)";
    c.x_min = 0;
    c.x_max = duration;
    ChartSeries s;
    s.style = ChartSeries::Style::Steps;
    s.name = "θ_corr";
    s.color = series_color(0);
    for_each_message(topics / "theta.jsonl", [&](const json& m) {
      theta.push_back({number(m.at("t")), number(m.at("msg").at("data"))});
      s.x.push_back(theta.back().t);
      s.y.push_back(theta.back().deg);
    });
    c.series.push_back(s);
    if (target) {
      c.series.push_back(truth_series(*target, duration, "#000"));
      // ±30° around the target, widened to every θ_corr value (a jump to an interferer stays on
      // the chart).
      const double ref = metrics::truth_azimuth_at(target->azimuth, duration);
      double lo = ref - 30, hi = ref + 30;
      for (double y : s.y) {
        lo = std::min(lo, y - 5);
        hi = std::max(hi, y + 5);
      }
      c.y_min = std::floor(lo / 10) * 10;
      c.y_max = std::ceil(hi / 10) * 10;
    }
    charts.emplace_back("theta", c);
  }

  // 3. Quality estimates.
  {
    Chart c;
    c.title = "Estimated speech quality (onlinesqa)";
    c.x_label = "time (s)";
    c.y_label = "Q";
    c.x_min = 0;
    c.x_max = duration;
    int i = 0;
    for (const char* q : {"STOI", "SDR"}) {
      const fs::path f = topics / (std::string(q) + ".jsonl");
      if (!fs::exists(f)) continue;
      ChartSeries s;
      s.name = q;
      s.color = series_color(i++);
      for_each_message(f, [&](const json& m) {
        s.x.push_back(number(m.at("t")));
        s.y.push_back(number(m.at("msg").at("data")));
      });
      c.series.push_back(s);
    }
    if (!c.series.empty()) charts.emplace_back("quality", c);
  }

  // 4. Input levels (level_meter).
  if (fs::exists(topics / "masa_levels.jsonl")) {
    Chart c;
    c.title = "Input levels (level_meter)";
    c.x_label = "time (s)";
    c.y_label = "RMS (dBFS)";
    c.x_min = 0;
    c.x_max = duration;
    std::vector<ChartSeries> channels;
    for_each_message(topics / "masa_levels.jsonl", [&](const json& m) {
      const double t = number(m.at("t"));
      const json& rms = m.at("msg").at("rms_db");
      for (size_t ch = 0; ch < rms.size(); ++ch) {
        if (channels.size() <= ch) {
          channels.push_back({});
          channels.back().name = "channel " + std::to_string(ch);
          channels.back().color = series_color(static_cast<int>(ch));
        }
        channels[ch].x.push_back(t);
        channels[ch].y.push_back(number(rms.at(ch)));
      }
    });
    c.series = channels;
    if (!c.series.empty()) charts.emplace_back("levels", c);
  }

  const fs::path out_dir = req.run_dir / "report";
  fs::create_directories(out_dir);
  ReportResult result;
  std::ostringstream html;
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>MASA run: " << esc(manifest["set"].value("name", "")) << "</title>"
       << "<style>body{font-family:DejaVu Sans,sans-serif;max-width:960px;margin:2em auto;color:#222}"
       << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
       << "th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}</style></head><body>\n";
  html << "<h1>Run of set " << esc(manifest["set"].value("name", "")) << "</h1>\n";
  char line[512];
  std::snprintf(line, sizeof line, "<p>Input %s: %.1f s, %d channels. Wall time %.2f s (real-time factor %.4f). masa %s (%s).</p>\n",
                esc(manifest["input"].value("path", "")).c_str(), duration, manifest["input"].value("channels", 0),
                manifest.value("wall_seconds", 0.0), manifest.value("real_time_factor", 0.0),
                manifest.value("masa_version", "").c_str(), manifest.value("git_hash", "").c_str());
  html << line;
  for (const auto& n : notices) html << "<p class=\"notice\"><b>Notice:</b> " << esc(n) << "</p>\n";
  result.notices = notices;
  for (const auto& [name, chart] : charts) {
    const std::string svg = chart_to_svg(chart);
    html << "<figure>" << svg << "</figure>\n";
    if (req.png) {
      const fs::path svg_path = out_dir / (name + ".svg");
      std::ofstream(svg_path) << svg;
      const fs::path png = out_dir / (name + ".png");
      render_png(svg_path, png);
      result.figures.push_back(png);
    }
  }
  result.charts = static_cast<int>(charts.size());
  if (target && !theta.empty()) {
    metrics::DoaErrorParams p;
    p.t1 = duration;
    p.t0 = std::max(0.0, duration - 30.0);
    const auto e = metrics::doa_error(theta, target->azimuth, p);
    std::snprintf(line, sizeof line,
                  "<h2>DOA error of θ_corr against the target, last %.0f s</h2><table><tr><th>mean</th><th>median</th>"
                  "<th>within ±5°</th><th>coverage</th></tr><tr><td>%.2f°</td><td>%.2f°</td><td>%.0f%%</td><td>%.0f%%</td></tr></table>\n",
                  p.t1 - p.t0, e.mean_abs_deg, e.median_abs_deg, 100 * e.within_share, 100 * e.coverage);
    html << line;
  }
  html << "<h2>Agents</h2><table><tr><th>agent</th><th>process() calls</th><th>mean µs</th><th>max µs</th>"
       << "<th>received</th><th>published</th><th>dropped</th></tr>\n";
  for (const auto& [name, st] : manifest["statistics"].items()) {
    std::snprintf(line, sizeof line, "<tr><td>%s</td><td>%lld</td><td>%.1f</td><td>%.1f</td><td>%lld</td><td>%lld</td><td>%lld</td></tr>\n",
                  esc(name).c_str(), static_cast<long long>(st.value("process_calls", 0)), st.value("process_mean_us", 0.0),
                  st.value("process_max_us", 0.0), static_cast<long long>(st.value("messages_received", 0)),
                  static_cast<long long>(st.value("messages_published", 0)), static_cast<long long>(st.value("messages_dropped", 0)));
    html << line;
  }
  html << "</table>\n";
  if (charts.empty()) html << "<p>This run published none of /masa/tracks, /theta_est, /theta, /STOI, /SDR, /masa/levels: no charts.</p>\n";
  html << "</body></html>\n";
  result.html = out_dir / "index.html";
  std::ofstream(result.html) << html.str();
  return result;
}

}  // namespace masa::report
