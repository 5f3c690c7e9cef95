#!/usr/bin/env bash
# Benchmarks every demo against one plain pass; writes bench/results.json and bench/results.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --browser
exec .venv/bin/python -m tools.bench "$@"
