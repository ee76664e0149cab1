#!/usr/bin/env bash
# Installs every Debian 12 package MASA needs (non-interactive, idempotent), then configures
# and builds into build/. Safe to run again: it installs only what is missing.
#   scripts/setup.sh          the development profile (default): everything, tests, training
#   scripts/setup.sh --run    for users who only run masa: no libtorch (masa-train), no Chromium,
#                             Fast DDS, test or benchmark packages, and no tests or benchmarks built
#   MASA_WERROR=ON   treat warnings as errors (CI)
#   MASA_BUILD_DIR   build folder (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."

profile=dev
for arg in "$@"; do
  case "$arg" in
    --run) profile=run ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "setup: unknown option '$arg' (use --run or nothing)" >&2; exit 2 ;;
  esac
done

packages=(
  # toolchain
  cmake ninja-build g++ pkg-config git ccache
  # libraries (docs/design.md §8)
  libfftw3-dev libeigen3-dev libsndfile1-dev libsoxr-dev libyaml-cpp-dev libspdlog-dev
  libcli11-dev nlohmann-json3-dev libssl-dev libsvm-dev libwebrtc-audio-processing-dev
  libjack-jackd2-dev jackd2 cyclonedds-dev cyclonedds-tools
  tmux  # masa coord --tmux: one pane per agent
  # reports (SVG → PNG figures) and the dashboard (HTTP server)
  librsvg2-bin fonts-dejavu-core libcpp-httplib-dev
  # speech corpus (real recorded prompts; ru is for evaluation only) and its decoder
  ffmpeg asterisk-core-sounds-en-g722 asterisk-core-sounds-es-g722 asterisk-core-sounds-fr-g722
  asterisk-core-sounds-it-g722 asterisk-core-sounds-ru-g722
  libzip-dev  # nn: torch zip checkpoints (masa convert-demucs)
)
# Development only: training, tests, benchmarks.
dev_packages=(
  libfastrtps-dev fastddsgen  # the DDS interoperability tests (Fast DDS beside Cyclone DDS)
  libpng-dev chromium         # PNG decoding in the report tests; headless browser for the dashboard's
  libgtest-dev libgmock-dev libbenchmark-dev
  klettres-data ktuberling-data  # training talkers: spoken letters, syllables, words, one per language folder
  libtorch-dev libopenblas0-pthread  # masa-train, libtorch parity (OpenBLAS: 2-8x faster libtorch)
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer with ASan and UBSan
)
cmake_flags=()
if [ "$profile" = dev ]; then
  packages+=("${dev_packages[@]}")
else
  cmake_flags+=(-DMASA_BUILD_TESTS=OFF -DMASA_BUILD_BENCHMARKS=OFF -DMASA_BUILD_TRAINING=OFF)
fi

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
if [ ! -f dashboard/web/node_modules/uplot/dist/uPlot.iife.min.js ] ||
   [ dashboard/web/package-lock.json -nt dashboard/web/node_modules/.package-lock.json ]; then
  npm ci --prefix dashboard/web --no-audit --no-fund --loglevel=error
fi

build_dir="${MASA_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMASA_WERROR="${MASA_WERROR:-OFF}" ${cmake_flags[@]+"${cmake_flags[@]}"} >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
echo "setup: built $build_dir/apps/masa/masa"
