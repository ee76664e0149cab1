#include "masa/localization/energy_gate.hpp"

#include <algorithm>
#include <cmath>

namespace masa::localization {

bool EnergyGate::update(double band_power, double block_seconds) {
  const double db = 10.0 * std::log10(std::max(band_power, 1e-30));
  last_db_ = db;
  if (seen_ < params_.warmup_blocks || seen_ == 0) {
    floor_db_ = seen_ == 0 ? db : std::min(floor_db_, db);
    ++seen_;
    return false;
  }
  ++seen_;
  const bool open = db > floor_db_ + params_.margin_db && db > params_.min_level_db;
  if (db < floor_db_) {
    floor_db_ = db;
  } else {
    floor_db_ = std::min(db, floor_db_ + params_.floor_rise_db_per_s * block_seconds);
  }
  return open;
}

}  // namespace masa::localization
