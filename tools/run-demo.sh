#!/usr/bin/env bash
# The demo command: installs what is missing, builds, runs `facerig demo` on built-in data.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
cd "$HERE/.."
"$HERE/build.sh"
build/facerig demo -o demo-out "$@"
