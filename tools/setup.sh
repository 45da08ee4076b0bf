#!/usr/bin/env bash
# Installs every Debian package facerig needs to build, test and fuzz, where missing.
# Safe to run again: it only calls apt-get when something is absent.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"

PACKAGES=(
  # build tools
  cmake ninja-build g++ pkg-config git
  # libraries (README.md says what each one does for us)
  libeigen3-dev libembree-dev libnanoflann-dev libtinygltf-dev libtinyobjloader-dev libstb-dev libpng-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libtbb-dev
  # rendering: offscreen OpenGL through EGL (Mesa's software renderer), labels, video
  libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri fonts-dejavu-core ffmpeg
  # speech: text to speech with phoneme events; recorded voices (WAV, FLAC, Ogg at any rate)
  libespeak-ng-dev espeak-ng-data libsndfile1-dev libsamplerate0-dev
  # the studio: a local HTTP server, and a real browser for its end-to-end tests
  libcpp-httplib-dev chromium
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # fuzzing (libFuzzer and the sanitizers)
  clang libclang-rt-14-dev
  # a real glTF consumer for the rig tests (headless Blender 3.4)
  blender
)
# Node.js runs the Khronos glTF validator in the tests; many images ship it already.
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "facerig setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "facerig setup: all ${#PACKAGES[@]} packages present"
fi

# The glTF validator, three.js (the studio's page serves it) and playwright-core (drives
# Debian's chromium in the studio's tests; it never downloads a browser), into tools/js/node_modules.
cd "$HERE/js"
if [ ! -d node_modules/gltf-validator ] || [ ! -d node_modules/three ] || [ ! -d node_modules/playwright-core ]; then
  echo "facerig setup: npm install (gltf-validator, three, playwright-core)"
  npm install --no-audit --no-fund --loglevel=error
fi
