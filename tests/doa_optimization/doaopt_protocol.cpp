#include "doaopt_protocol.hpp"

#include <cstdio>
#include <sstream>

namespace masa::doaopt::test {

double ProtocolRow::average_good() const {
  double s = 0;
  for (int g : good) s += g;
  return s / static_cast<double>(good.size());
}

ProtocolRow run_protocol(const ClosedLoopConfig& base, uint64_t seed_base) {
  ProtocolRow row;
  for (size_t e = 0; e < kProtocolErrors.size(); ++e) {
    double rms_sum = 0.0;
    for (int run = 0; run < kRunsPerError; ++run) {
      ClosedLoopConfig c = base;
      c.est_error_deg = (run % 2 == 0 ? 1.0 : -1.0) * kProtocolErrors[e];
      c.seed = seed_base + 100 * e + static_cast<uint64_t>(run);
      const auto r = run_closed_loop(c);
      row.good[e] += r.good ? 1 : 0;
      rms_sum += r.rms_last_3_4;
    }
    row.mean_rms[e] = rms_sum / kRunsPerError;
  }
  return row;
}

namespace {

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

const char* name(QualityType t) { return t == QualityType::Sdr ? "SDR" : "STOI"; }

ClosedLoopConfig base_for(QualityType t) {
  ClosedLoopConfig c;
  c.type = t;
  c.landscape = t == QualityType::Sdr ? sdr_landscape() : stoi_landscape();
  return c;
}

void row_line(std::ostringstream& o, const std::string& label, const ProtocolRow& r) {
  o << "| " << label;
  for (int g : r.good) o << " | " << g;
  o << " | " << fmt("%.2f", r.average_good()) << " |";
  for (double m : r.mean_rms) o << " " << fmt("%.1f", m);
  o << " |\n";
}

void table_head(std::ostringstream& o, const std::string& first) {
  o << "| " << first << " | 1° | 5° | 10° | 15° | 20° | 25° | avg good | mean RMS error per error (°) |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
}

}  // namespace

std::string protocol_report(bool quick) {
  std::ostringstream o;
  const QualityType types[2] = {QualityType::Sdr, QualityType::Stoi};
  // Scenario A: soundloc keeps reporting θ* + error (merge on, the full mechanism).
  // Scenario B: soundloc's θ_est (with the error) only starts the optimizer.
  auto scenario = [&](QualityType t, bool stream) {
    ClosedLoopConfig c = base_for(t);
    c.est_stream = stream;
    return c;
  };
  o << "Good runs out of " << kRunsPerError << " per initial θ_est error; θ* = 0° unless stated; 120 s per run.\n\n";
  for (int sc = 0; sc < 2; ++sc) {
    o << (sc == 0 ? "### A. soundloc biased by the error throughout (t_h 1.5 s, η 0.3, merge on, opt_correction on)\n\n"
                  : "### B. θ_est error only at the start (t_h 1.5 s, η 0.3, merge on, opt_correction on)\n\n");
    table_head(o, "quality");
    for (QualityType t : types) row_line(o, name(t), run_protocol(scenario(t, sc == 0)));
    o << "| paper, new mechanism, SDR | 6 | 10 | 9 | 5 | 4 | 0 | 5.67 | 4.96 3.77 4.02 5.99 7.03 12.82 |\n\n";
  }
  if (quick) return o.str();

  o << "### (t_h, η) sweep: average good runs over the six errors\n\n";
  o << "| t_h, η | A, SDR | A, STOI | B, SDR | B, STOI |\n|---|---|---|---|---|\n";
  double best[4] = {-1, -1, -1, -1};
  ProtocolRow best_row[4];
  std::string best_label[4];
  for (double th : {1.0, 1.5, 2.0}) {
    for (double eta : {0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6}) {
      const std::string label = fmt("%.1f", th) + " s, " + fmt("%.2f", eta);
      o << "| " << label;
      for (int col = 0; col < 4; ++col) {
        ClosedLoopConfig c = scenario(types[col % 2], col < 2);
        c.t_h = th;
        c.eta = eta;
        const ProtocolRow r = run_protocol(c);
        o << " | " << fmt("%.2f", r.average_good());
        if (r.average_good() > best[col]) {
          best[col] = r.average_good();
          best_row[col] = r;
          best_label[col] = label;
        }
      }
      o << " |\n";
    }
  }
  o << "\nBest (t_h, η) per column, with its good runs per error:\n\n";
  table_head(o, "column: best t_h, η");
  const char* cols[4] = {"A, SDR", "A, STOI", "B, SDR", "B, STOI"};
  for (int col = 0; col < 4; ++col) row_line(o, std::string(cols[col]) + ": " + best_label[col], best_row[col]);

  o << "\n### Variants at the default parameters\n\n";
  table_head(o, "variant");
  for (QualityType t : types) {
    const std::string n = name(t);
    for (int sc = 0; sc < 2; ++sc) {
      const std::string tag = n + (sc == 0 ? ", A" : ", B");
      {
        ClosedLoopConfig c = scenario(t, sc == 0);
        c.truth = [](double) { return 30.0; };
        row_line(o, tag + ", θ* = 30°", run_protocol(c));
      }
      {
        ClosedLoopConfig c = scenario(t, sc == 0);
        c.keep_best_quality_on_reset = true;
        row_line(o, tag + ", Q_best kept across resets (listing read literally)", run_protocol(c));
      }
      {
        ClosedLoopConfig c = scenario(t, sc == 0);
        c.best_is_measured_theta = true;
        row_line(o, tag + ", θ_best = the measured θ_corr (θ_p)", run_protocol(c));
      }
      {
        ClosedLoopConfig c = scenario(t, sc == 0);
        c.reset_windows = 8;
        row_line(o, tag + ", i_ncm 8 (reference code)", run_protocol(c));
      }
    }
    {
      ClosedLoopConfig c = scenario(t, true);
      c.merge = false;
      row_line(o, n + ", A, merge off", run_protocol(c));
    }
    {
      ClosedLoopConfig c = scenario(t, true);
      c.merge = false;
      c.opt_correction = false;
      row_line(o, n + ", merge and reset off (the original mechanism)", run_protocol(c));
    }
  }
  return o.str();
}

}  // namespace masa::doaopt::test
