#!/usr/bin/env bash
# Installs every Debian package hierface needs to build, test and run.
# Idempotent and non-interactive: safe to run on a fresh machine and again later.
set -euo pipefail

packages=(
  # build tools
  g++ meson ninja-build pkg-config
  # core library
  libeigen3-dev libopencv-dev libsndfile1-dev libdlib-dev libdlib-data libhdf5-dev hdf5-tools
  libblas-dev liblapack-dev nlohmann-json3-dev
  # F and binomial distributions of the McGurk statistics (header-only Boost.Math)
  libboost-math-dev
  # the command line's argument parser (header-only CLI11)
  libcli11-dev
  # PNG figures and synthetic frames (lib/png), instead of OpenCV imgcodecs's GDAL-laden stack
  libpng-dev
  # GStreamer and the plugins pipelines use (mpegpsdemux is in -bad, x264enc in -ugly)
  libglib2.0-dev libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev
  gstreamer1.0-tools gstreamer1.0-plugins-base gstreamer1.0-plugins-good
  gstreamer1.0-plugins-bad gstreamer1.0-plugins-ugly gstreamer1.0-libav
  # tests: GoogleTest, reference MFCCs, speech for the synthetic speaker, h5py round trip
  libgtest-dev libgmock-dev sphinxbase-utils espeak-ng python3-h5py python3-numpy valgrind
  # HTML reports' figures (reports/*.py run by /usr/bin/python3)
  python3-matplotlib
  # browser test of the McGurk web runner (tests/web: playwright-core from npm drives chromium)
  nodejs chromium
  # benchmarks: whole-process timings (bench/startup.sh)
  hyperfine
  # many re-dubs at once (pipelines/batch-redub.sh)
  parallel
)
# npm: Debian's nodejs leaves it to its own package; NodeSource's nodejs has it built in.
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
