# Sourced by the evaluation scripts: PY, Debian's python3 with what the shared scorers import
# (numpy, scipy, PIL), installed when missing. (python3 on PATH may be another one.)
PY=/usr/bin/python3
if ! $PY -c "import numpy, scipy, PIL" 2>/dev/null; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get install -y -q --no-install-recommends python3-numpy python3-scipy python3-pil
fi
