#!/usr/bin/env bash
# Serves the site at http://127.0.0.1:8000 and grades the exercises' submissions (extra
# arguments go to `python -m server`: --graders N). The graders render in Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --browser
exec .venv/bin/python -m server "$@"
