#!/usr/bin/env bash
# Runs the whole test suite (extra arguments go to pytest, e.g. --update-expected).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --browser --postgres
exec .venv/bin/python -m pytest "$@"
