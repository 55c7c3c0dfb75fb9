#!/usr/bin/env bash
# zd beside mink (docs/redundancy.md): a venv of its own with mink, daqp and
# zd from this checkout, then mink_compare.py with the arguments given
# (--seconds N, --json).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="${MINK_VENV:-$(mktemp -d)/venv}"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check mink daqp "$here/.."
"$venv/bin/python" "$here/mink_compare.py" "$@"
