#!/usr/bin/env bash
# A Python for the pytest suites with the optional extras of the client's
# [numpy] extra: a venv over Debian's python3 (so python3-pytest, -numpy and
# -selenium from install-deps.sh stay visible) plus the PyPI OpenEXR module,
# which Debian 12 does not package. Prints the interpreter's path; exits
# non-zero (and the EXR checks skip, saying why) when PyPI cannot be reached.
#   usage: scripts/python-venv.sh [DIR]   (default build/pyvenv)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build/pyvenv}"
if [ ! -x "$dir/bin/python" ]; then
  /usr/bin/python3 -m venv --system-site-packages "$dir" >&2
fi
if ! "$dir/bin/python" -c "import OpenEXR" 2>/dev/null; then
  "$dir/bin/python" -m pip install --disable-pip-version-check --quiet "OpenEXR>=3.2" >&2
fi
"$dir/bin/python" -c "import OpenEXR, numpy, pytest" >&2
echo "$(cd "$dir" && pwd)/bin/python"
