// Prints the synthetic-landscape protocol report (docs/results/doaoptimizer.md).
//   doaopt_protocol [--quick] [--out FILE]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>

#include "doaopt_protocol.hpp"

int main(int argc, char** argv) {
  bool quick = false;
  const char* out = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out = argv[++i];
    } else if (std::strcmp(argv[i], "--trace") == 0 && i + 3 < argc) {
      // --trace ERROR SEED stoi|sdr: one run's θ_corr and quality, one line per publication.
      masa::doaopt::test::ClosedLoopConfig c;
      c.est_error_deg = std::atof(argv[i + 1]);
      c.seed = static_cast<uint64_t>(std::atoll(argv[i + 2]));
      if (std::strcmp(argv[i + 3], "sdr") == 0) {
        c.type = masa::doaopt::QualityType::Sdr;
        c.landscape = masa::doaopt::test::sdr_landscape();
      }
      const auto r = masa::doaopt::test::run_closed_loop(c);
      for (size_t k = 0; k < r.theta_corr.size(); ++k) {
        const auto& s = r.states[k];
        std::printf("%7.2f s theta %7.2f Qc %7.4f Qbest %7.4f%s best %7.2f g %9.3g m %9.3g v %9.3g nocorr %2d calc %d bored %d%s %s sig_est %5.2f sig_hist %5.2f w %4.2f\n",
                    r.publish_t[k], r.theta_corr[k], s.q_c, s.q_best, s.q_best_set ? " " : "*", s.theta_best.value_or(999.0), s.gradient,
                    s.m, s.v, s.i_nocorr, s.i_calc, s.i_bored, s.bored ? "B" : " ", s.alg1_active ? "A1" : "--", s.sigma_est,
                    s.sigma_hist, s.w_est);
      }
      std::printf("rms_last_3_4 %.2f good %d resets %ld excitements %ld windows %llu\n", r.rms_last_3_4, r.good ? 1 : 0, r.resets,
                  r.excitements, static_cast<unsigned long long>(r.counters.windows));
      return 0;
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::puts("usage: doaopt_protocol [--quick] [--out FILE]\n  the doaoptimizer's synthetic closed-loop protocol as a markdown report");
      return 0;
    } else {
      std::fprintf(stderr, "doaopt_protocol: unknown argument '%s' (try --help)\n", argv[i]);
      return 2;
    }
  }
  const std::string report = masa::doaopt::test::protocol_report(quick);
  if (out) {
    std::ofstream f(out);
    if (!f) {
      std::fprintf(stderr, "doaopt_protocol: cannot write %s\n", out);
      return 1;
    }
    f << report;
  }
  std::cout << report;
  return 0;
}
