#pragma once
// The energy gate: analyse a block only when its band energy stands out from the noise.
//
// How it behaves (it replaces the reference's 10-frame running mean, whose quirks are listed in
// docs/decisions.md B7):
//  * The input is the band power of the block (masked 0.5–8 kHz, all channels), in dB.
//  * A noise floor follows that power: it drops to any block quieter than the floor at once,
//    and otherwise rises by at most `floor_rise_db_per_s`. So it settles on the quiet blocks
//    between sounds; under a sound that never pauses it creeps up slowly, and a sound lasting
//    far longer than margin / rise (default 3 dB / 0.5 dB/s = 6 s without any pause) is
//    eventually treated as background.
//  * A block passes when it is `margin_db` above the floor and above `min_level_db` (absolute;
//    keeps digital silence and near-silence out).
//  * The first `warmup_blocks` blocks only seed the floor (their minimum) and never pass.
// There is no hang-over: each block is judged on its own.
namespace masa::localization {

struct EnergyGateParams {
  double margin_db = 3.0;
  double floor_rise_db_per_s = 0.5;
  double min_level_db = -90.0;  // dB re full-scale mean square
  int warmup_blocks = 5;
};

class EnergyGate {
 public:
  void configure(const EnergyGateParams& p) {
    params_ = p;
    reset();
  }
  void reset() {
    floor_db_ = 0.0;
    seen_ = 0;
  }
  // One block: its band power (mean square) and its duration. True when it should be analysed.
  bool update(double band_power, double block_seconds);
  double floor_db() const { return floor_db_; }
  double last_db() const { return last_db_; }

 private:
  EnergyGateParams params_;
  double floor_db_ = 0.0;
  double last_db_ = -300.0;
  int seen_ = 0;
};

}  // namespace masa::localization
