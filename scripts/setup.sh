#!/usr/bin/env bash
# Installs every Debian 12 package MASA needs (non-interactive, idempotent), then configures
# and builds into build/. Safe to run again: it installs only what is missing.
#   MASA_WERROR=ON   treat warnings as errors (CI)
#   MASA_BUILD_DIR   build folder (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  # toolchain
  cmake ninja-build g++ pkg-config git ccache
  # libraries (DESIGN §8)
  libfftw3-dev libeigen3-dev libsndfile1-dev libsoxr-dev libyaml-cpp-dev libspdlog-dev
  libcli11-dev nlohmann-json3-dev libssl-dev libsvm-dev libwebrtc-audio-processing-dev
  libjack-jackd2-dev jackd2 cyclonedds-dev cyclonedds-tools libfastrtps-dev fastddsgen
  tmux  # masa coord --tmux: one pane per agent
  # reports (SVG → PNG figures, PNG decoding in their tests) and the dashboard (HTTP server,
  # headless browser for its tests)
  librsvg2-bin fonts-dejavu-core libpng-dev libcpp-httplib-dev chromium
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # speech corpus (real recorded prompts; ru is for evaluation only) and its decoder
  ffmpeg asterisk-core-sounds-en-g722 asterisk-core-sounds-es-g722 asterisk-core-sounds-fr-g722
  asterisk-core-sounds-it-g722 asterisk-core-sounds-ru-g722
  klettres-data ktuberling-data  # spoken letters, syllables, words: one talker per language folder
  libzip-dev libtorch-dev libopenblas0-pthread  # nn: torch zip checkpoints; libtorch parity/training (OpenBLAS: 2-8x faster libtorch)
)

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The dashboard's plotting library comes from the npm registry (package-lock.json pins it);
# the build embeds it in the binary, so nothing is fetched at build or run time.
if ! command -v npm >/dev/null; then
  DEBIAN_FRONTEND=noninteractive ${SUDO:-} apt-get install -y -qq --no-install-recommends nodejs npm
fi
if [ ! -f apps/masa/web/node_modules/uplot/dist/uPlot.iife.min.js ] ||
   [ apps/masa/web/package-lock.json -nt apps/masa/web/node_modules/.package-lock.json ]; then
  npm ci --prefix apps/masa/web --no-audit --no-fund --loglevel=error
fi

build_dir="${MASA_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMASA_WERROR="${MASA_WERROR:-OFF}" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
echo "setup: built $build_dir/apps/masa/masa"
