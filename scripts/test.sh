#!/usr/bin/env bash
# The test suite: set up .venv if needed, then run pytest (unit, lint, DDS integration).
# --fast: the DDS-free lane only (no node processes, no ROS traffic), under 90 s.
# Two workers (pytest-xdist), tests shared out and stolen when one runs dry: most DDS
# tests wait on the middleware and on simulated time, not on a core. Each worker has
# a ROS domain of its own (conftest.py). Pass -n 0 to run in one process.
# A test that hangs is failed by name and the run goes on (pytest.ini's timeouts).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup-venv.sh"
cd "$ROOT"
args=()
for a in "$@"; do
  if [ "$a" = "--fast" ]; then args+=(-m "not ros"); else args+=("$a"); fi
done
if [[ " ${args[*]} " != *" not ros "* ]]; then
  # the message packages the relay and TF tests need, built once (cached) while idle
  python test/interfaces_build.py
fi
exec python -m pytest test -n 2 --dist worksteal --durations=15 "${args[@]}"
