#!/usr/bin/env bash
# The test suite: set up .venv if needed, then run pytest (unit, lint, DDS integration).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup-venv.sh"
cd "$ROOT"
exec python -m pytest test --durations=15 "$@"
