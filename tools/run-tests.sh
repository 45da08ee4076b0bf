#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs every test (CTest).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
cd "$HERE/.."
"$HERE/build.sh"
cd build
ctest --output-on-failure -j "$(nproc)" "$@"
