#!/usr/bin/env bash
# The main job: set up .venv if needed, then run the closed-loop demo.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup-venv.sh"
cd "$ROOT"
exec bumper-mdp demo "$@"
