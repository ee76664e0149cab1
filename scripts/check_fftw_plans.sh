#!/usr/bin/env bash
# FFTW plans are made in one place, libs/dsp's RealFft (under the one planner lock, FFTW's
# planner not being thread-safe): fails, listing them, if any other source file under ROOT calls
# fftw(f)_plan_* or fftw(f)_destroy_plan.
#   scripts/check_fftw_plans.sh ROOT
set -euo pipefail
root="${1:?usage: check_fftw_plans.sh ROOT}"
cd "$root"
hits=$(find libs runtime agents apps training tests benchmarks fuzz -type f \
         \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' -o -name '*.inc' \) \
         -not -path 'libs/dsp/*' 2>/dev/null | sort | xargs -r grep -HnE 'fftwf?_(plan_|destroy_plan)' || true)
if [ -n "$hits" ]; then
  echo "FFTW plans outside libs/dsp (use masa::dsp::RealFft or RealFftDouble):"
  echo "$hits"
  exit 1
fi
echo "FFTW plans: only in libs/dsp"
