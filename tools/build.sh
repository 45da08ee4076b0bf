#!/usr/bin/env bash
# Configures and builds facerig (Release) into build/. Extra arguments go to cmake.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
cd "$HERE/.."
"$HERE/setup.sh"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
ninja -C build
