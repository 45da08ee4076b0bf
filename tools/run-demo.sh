#!/usr/bin/env bash
# The demo command: installs what is missing, builds, runs `facerig demo` on built-in data.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh
build/facerig demo -o demo-out "$@"
