#!/usr/bin/env bash
# Runs the whole test suite (extra arguments go to pytest, e.g. --update-expected).
# --fast first leaves out the tests marked slow (tests/conftest.py's MARKERS): a developer's loop.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --browser --postgres
# The lint first: ruff over the Python (pyproject.toml: [tool.ruff]), eslint over the
# site's JavaScript (eslint.config.mjs).
.venv/bin/ruff check server tools tests
node_modules/.bin/eslint web/js
selection=()
if [[ "${1:-}" == "--fast" ]]; then
    shift
    selection=(-m "not slow")
fi
exec .venv/bin/python -m pytest "${selection[@]}" "$@"
