#!/usr/bin/env bash
# Set up .venv at the repo root: ROS 2 Jazzy wheels, numpy, scipy, ..., and bumper_mdp
# itself, laid out as an ament prefix (share/ament_index, share/bumper_mdp, and the node
# executables in lib/bumper_mdp where `ros2 run` looks). Idempotent: a second run only
# reinstalls what changed. Source it (it exports the environment) or run it; the work
# runs in a subshell with errexit, so sourcing it never changes your shell's options.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
(
set -euo pipefail
PY="${PYTHON:-python3.11}"
command -v "$PY" >/dev/null 2>&1 || PY=python3

if [ ! -x "$VENV/bin/python" ]; then
  echo "setup: creating $VENV" >&2
  "$PY" -m venv "$VENV"
fi
stamp() { sha256sum "$@" 2>/dev/null | sha256sum | cut -c1-16; }

req_stamp="$(stamp "$ROOT/requirements.txt")"
if [ "$(cat "$VENV/.requirements.stamp" 2>/dev/null)" != "$req_stamp" ]; then
  echo "setup: installing requirements into $VENV" >&2
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$ROOT/requirements.txt"
  echo "$req_stamp" > "$VENV/.requirements.stamp"
fi

# colcon in a venv of its own (it wants setuptools < 80): the colcon-install test builds
# the package with it into a temporary workspace, as a user's `colcon build` would.
COLCON_VENV="$ROOT/.venv-colcon"
colcon_stamp="$(stamp "$ROOT/requirements-colcon.txt")"
if [ "$(cat "$COLCON_VENV/.requirements.stamp" 2>/dev/null)" != "$colcon_stamp" ]; then
  echo "setup: installing colcon into $COLCON_VENV" >&2
  [ -x "$COLCON_VENV/bin/python" ] || "$PY" -m venv "$COLCON_VENV"
  "$COLCON_VENV/bin/python" -m pip install -q --disable-pip-version-check \
    -r "$ROOT/requirements-colcon.txt"
  echo "$colcon_stamp" > "$COLCON_VENV/.requirements.stamp"
fi

# Reinstall the package when any of its files changed (non-editable, so data_files land
# in the prefix exactly as colcon would put them).
pkg_files=$(cd "$ROOT" && find bumper_mdp config launch resource setup.py setup.cfg package.xml \
  scripts/setup-venv.sh \
  -type f ! -name '*.pyc' 2>/dev/null | sort)
pkg_stamp="$(cd "$ROOT" && stamp $pkg_files)"
if [ "$(cat "$VENV/.package.stamp" 2>/dev/null)" != "$pkg_stamp" ]; then
  echo "setup: installing bumper_mdp into $VENV" >&2
  (cd "$ROOT" && "$VENV/bin/python" -m pip install -q --disable-pip-version-check \
     --no-deps --no-build-isolation --force-reinstall . && rm -rf build bumper_mdp.egg-info)
  # pip ignores setup.cfg's install_scripts (colcon honours it): put the executables
  # where `ros2 run bumper_mdp <node>` looks, as colcon would.
  mkdir -p "$VENV/lib/bumper_mdp"
  "$VENV/bin/python" - "$VENV" <<'PY'
import importlib.metadata as md, os, sys
venv = sys.argv[1]
for ep in md.distribution('bumper_mdp').entry_points:
    if ep.group != 'console_scripts':
        continue
    module, func = ep.value.split(':')
    path = os.path.join(venv, 'lib', 'bumper_mdp', ep.name)
    with open(path, 'w') as f:
        # guarded, as pip's own: multiprocessing's spawn runs this file again in
        # each child as __mp_main__, where it must not start the command again
        f.write(f'#!{venv}/bin/python\n# bumper_mdp executable {ep.name!r}\n'
                f'import sys\nfrom {module} import {func}\n'
                f"if __name__ == '__main__':\n    sys.exit({func}())\n")
    os.chmod(path, 0o755)
PY
  echo "$pkg_stamp" > "$VENV/.package.stamp"
fi
) || { echo "setup: failed (see above)" >&2; return 1 2>/dev/null || exit 1; }

# The venv is the ament prefix; DDS stays on loopback unless the caller widened it.
export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export PATH="$VENV/lib/bumper_mdp:$VENV/bin:$PATH"
