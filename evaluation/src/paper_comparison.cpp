#include "masa/evaluation/paper_comparison.hpp"

#include <array>
#include <cmath>
#include <sstream>

namespace masa::evaluation {

namespace {

constexpr std::array<PaperRow, 3> kGlobalResults{{
    {"Linear", 90.1557, 0.7173, 1.1617, -0.1961},
    {"FrequencySelection", 5.4038, 0.8726, 1.3325, 12.5726},
    {"DOACorrection", 2.0378, 0.8774, 1.5122, 16.7946},
}};

const SetScore* find(const std::vector<SetScore>& rows, std::string_view set) {
  for (const auto& r : rows)
    if (r.set == set) return &r;
  return nullptr;
}

double doa_of(const SetScore& r) { return r.doa ? r.doa->mean_abs_deg : std::nan(""); }

}  // namespace

std::span<const PaperRow> paper_global_results() { return kGlobalResults; }

const PaperRow* paper_row(std::string_view set) {
  for (const auto& p : kGlobalResults)
    if (p.set == set) return &p;
  return nullptr;
}

OrderingCheck check_paper_ordering(const std::vector<SetScore>& rows) {
  OrderingCheck c;
  const SetScore* lin = find(rows, "Linear");
  const SetScore* fs = find(rows, "FrequencySelection");
  const SetScore* dc = find(rows, "DOACorrection");
  if (!lin || !fs || !dc) return c;
  c.evaluated = true;
  c.holds = true;
  // NaN (no /theta) compares false, so a set without a DOA estimate fails the check.
  auto line = [&](const std::string& what, bool ok, double a, double b, double d, int digits) {
    c.holds = c.holds && ok;
    c.lines.push_back(std::string(ok ? "holds" : "FAILS") + ": " + what + " (DOACorrection " + format_value(a, digits) +
                      ", FrequencySelection " + format_value(b, digits) + ", Linear " + format_value(d, digits) + ")");
  };
  const double ea = doa_of(*dc), eb = doa_of(*fs), ec = doa_of(*lin);
  line("avg DOA error DOACorrection < FrequencySelection < Linear", ea < eb && eb < ec, ea, eb, ec, 2);
  line("STOI DOACorrection > FrequencySelection > Linear", dc->speech.stoi > fs->speech.stoi && fs->speech.stoi > lin->speech.stoi,
       dc->speech.stoi, fs->speech.stoi, lin->speech.stoi, 3);
  line("SDR DOACorrection > FrequencySelection > Linear", dc->speech.sdr_db > fs->speech.sdr_db && fs->speech.sdr_db > lin->speech.sdr_db,
       dc->speech.sdr_db, fs->speech.sdr_db, lin->speech.sdr_db, 2);
  const bool small = ea <= 3.0;
  c.holds = c.holds && small;
  c.lines.push_back(std::string(small ? "holds" : "FAILS") + ": DOACorrection avg DOA error <= 3° (" + format_value(ea, 2) + "°)");
  return c;
}

std::string comparison_markdown(const std::vector<SetScore>& rows) {
  std::ostringstream o;
  o << "| set | avg DOA error (°) | paper | STOI | paper | PESQ | paper | SDR (dB) | paper | ESTOI | SI-SDR (dB) |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const PaperRow* p = paper_row(r.set);
    auto paper = [&](double PaperRow::*field, int digits) { return p ? format_value(p->*field, digits) : std::string("—"); };
    o << "| " << r.set << " | " << (r.doa ? format_value(r.doa->mean_abs_deg, 2) : "n/a") << " | "
      << paper(&PaperRow::doa_error_deg, 2) << " | " << format_value(r.speech.stoi, 3) << " | " << paper(&PaperRow::stoi, 3)
      << " | " << (r.speech.pesq.available ? format_value(r.speech.pesq.mos_lqo, 2) : "n/a") << " | "
      << paper(&PaperRow::pesq, 2) << " | " << format_value(r.speech.sdr_db, 2) << " | " << paper(&PaperRow::sdr_db, 2)
      << " | " << format_value(r.speech.estoi, 3) << " | " << format_value(r.speech.si_sdr_db, 2) << " |\n";
  }
  return o.str();
}

}  // namespace masa::evaluation
