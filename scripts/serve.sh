#!/usr/bin/env bash
# Serves the site at http://127.0.0.1:8000 (extra arguments go to `python -m server`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python -m server "$@"
