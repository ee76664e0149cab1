#include "masa/offline/batch_run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "masa/runtime/set_config.hpp"
#include "masa/subprocess/subprocess.hpp"

namespace masa::offline {

namespace fs = std::filesystem;

namespace {

bool is_audio_name(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".wav" || ext == ".flac";
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// The last line of a failed child's output (the error it printed), for the summary.
std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  const auto nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

}  // namespace

std::vector<fs::path> batch_inputs(const BatchRequest& r) {
  if (r.input_list.empty() == r.input_dir.empty())
    throw rt::ConfigError("masa run: give exactly one of --input, --input-list and --input-dir");
  std::vector<fs::path> inputs;
  std::error_code ec;
  if (!r.input_list.empty()) {
    std::ifstream in(r.input_list);
    if (!in) throw rt::ConfigError(r.input_list.string() + ": cannot read the input list");
    const fs::path base = r.input_list.parent_path();
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      const std::string t = trim(line);
      if (t.empty() || t.front() == '#') continue;
      const fs::path p = fs::path(t).is_absolute() ? fs::path(t) : base / t;
      if (!fs::is_regular_file(p, ec))
        throw rt::ConfigError(r.input_list.string() + ":" + std::to_string(line_no) + ": " + p.string() + ": no such file");
      inputs.push_back(p);
    }
  } else {
    if (!fs::is_directory(r.input_dir, ec)) throw rt::ConfigError(r.input_dir.string() + ": not a directory");
    for (const auto& e : fs::directory_iterator(r.input_dir))
      if (e.is_regular_file() && is_audio_name(e.path())) inputs.push_back(e.path());
    std::sort(inputs.begin(), inputs.end());
  }
  if (inputs.empty())
    throw rt::ConfigError((r.input_list.empty() ? r.input_dir : r.input_list).string() + ": no recordings to run");
  std::map<std::string, fs::path> by_stem;
  for (const auto& p : inputs) {
    const auto [it, fresh] = by_stem.emplace(p.stem().string(), p);
    if (!fresh)
      throw rt::ConfigError(it->second.string() + " and " + p.string() + " would share the result directory " +
                            (r.out / p.stem()).string() + "; rename one");
  }
  return inputs;
}

nlohmann::json run_batch(const BatchRequest& r, const std::function<void(const std::string&)>& progress) {
  if (r.jobs < 1) throw rt::ConfigError("-j: at least 1 job");
  const auto inputs = batch_inputs(r);
  std::error_code ec;
  fs::create_directories(r.out, ec);
  if (ec) throw rt::ConfigError(r.out.string() + ": cannot create (" + ec.message() + ")");
  const fs::path program = r.program.empty() ? fs::read_symlink("/proc/self/exe") : r.program;

  std::vector<nlohmann::json> rows(inputs.size());
  std::atomic<size_t> next{0};
  std::mutex report;
  size_t done = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < inputs.size();) {
      const fs::path dest = r.out / inputs[i].stem();
      nlohmann::json row = {{"input", inputs[i].string()}, {"out", dest.string()}};
      if (r.skip_existing && fs::exists(dest / "manifest.json", ec)) {
        row["status"] = "skipped";
      } else {
        std::vector<std::string> argv = {program.string(), "run", r.set, "--input", inputs[i].string(), "--out",
                                         dest.string(), "--json"};
        for (const auto& o : r.overrides) argv.insert(argv.end(), {"--set", o});
        if (r.overwrite) argv.push_back("--overwrite");
        const auto t0 = std::chrono::steady_clock::now();
        const auto res = subprocess::run(argv);
        row["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (res.ok()) {
          try {
            const auto m = nlohmann::json::parse(res.out);
            row["status"] = "ok";
            row["seconds"] = m["input"]["seconds"];
            row["real_time_factor"] = m["real_time_factor"];
            if (m.contains("peak_rss_mb")) row["peak_rss_mb"] = m["peak_rss_mb"];
          } catch (const std::exception& e) {
            row["status"] = "failed";
            row["error"] = std::string("unreadable manifest on stdout: ") + e.what();
          }
        } else {
          row["status"] = "failed";
          std::string why = res.describe();
          if (!res.err.empty()) why.append(": ").append(last_line(res.err));
          row["error"] = why;
        }
      }
      std::lock_guard lock(report);
      ++done;
      if (progress) {
        // Built piecewise: GCC 12 gives a false -Wrestrict on a chained string concatenation.
        std::string line = "[";
        line.append(std::to_string(done)).append("/").append(std::to_string(inputs.size())).append("] ");
        line.append(inputs[i].filename().string()).append(": ").append(row["status"].get<std::string>());
        if (row.contains("error")) line.append(" (").append(row["error"].get<std::string>()).append(")");
        progress(line);
      }
      rows[i] = std::move(row);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(r.jobs, static_cast<int>(inputs.size())); ++j) pool.emplace_back(work);
  for (auto& t : pool) t.join();

  nlohmann::json summary = {{"set", r.set}, {"jobs", r.jobs}, {"recordings", rows}};
  int failed = 0, ok = 0, skipped = 0;
  double audio = 0;
  for (const auto& row : rows) {
    const auto& s = row["status"];
    failed += s == "failed";
    skipped += s == "skipped";
    if (s == "ok") {
      ++ok;
      audio += row["seconds"].get<double>();
    }
  }
  summary["ok"] = ok;
  summary["failed"] = failed;
  summary["skipped"] = skipped;
  summary["audio_seconds"] = audio;
  summary["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::ofstream(r.out / "summary.json") << summary.dump(2) << "\n";
  std::ofstream md(r.out / "summary.md");
  md << "| recording | status | audio (s) | wall (s) | real-time factor | peak RSS (MB) | result / error |\n|---|---|---|---|---|---|---|\n";
  char buf[256];
  for (const auto& row : rows) {
    const auto num = [&](const char* k, const char* fmt) {
      if (!row.contains(k)) return std::string("–");
      std::snprintf(buf, sizeof buf, fmt, row[k].get<double>());
      return std::string(buf);
    };
    md << "| " << fs::path(row["input"].get<std::string>()).filename().string() << " | " << row["status"].get<std::string>()
       << " | " << num("seconds", "%.1f") << " | " << num("wall_s", "%.2f") << " | " << num("real_time_factor", "%.4f")
       << " | " << num("peak_rss_mb", "%.1f") << " | "
       << (row.contains("error") ? row["error"].get<std::string>() : row["out"].get<std::string>()) << " |\n";
  }
  return summary;
}

}  // namespace masa::offline
