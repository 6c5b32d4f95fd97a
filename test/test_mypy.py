"""Type checks: mypy on the whole package, strict on all that holds no ROS and more."""

from pathlib import Path

from mypy import api
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Checked with ``--strict``: every function typed, no implicit Any. Everything that
#: holds no ROS: the maths (``mdp/``), the records and files (``io/``), the robot's
#: behaviour (``robot/``) and the worlds (``sim/``); of the nodes, their message
#: conversions; of the front ends, the description of a run, starting node processes
#: and the progress bar.
STRICT = tuple(str(p.relative_to(ROOT)) for folder in ('mdp', 'io', 'robot', 'sim')
               for p in sorted((ROOT / 'bumper_mdp' / folder).glob('*.py'))) + (
    'bumper_mdp/nodes/messages.py', 'bumper_mdp/app/run_spec.py',
    'bumper_mdp/app/processes.py', 'bumper_mdp/app/progress.py')


def mypy(tmp_path_factory, *args):
    cache = tmp_path_factory.getbasetemp() / 'mypy_cache'
    out, err, rc = api.run(['--ignore-missing-imports', '--cache-dir', str(cache), *args])
    return rc, out + err


@pytest.mark.linter
def test_mypy_finds_nothing_in_the_package(tmp_path_factory):
    rc, report = mypy(tmp_path_factory, str(ROOT / 'bumper_mdp'))
    assert rc == 0, report


@pytest.mark.linter
def test_mypy_strict_finds_nothing_in_the_typed_modules(tmp_path_factory):
    rc, report = mypy(tmp_path_factory, '--strict', '--follow-imports=silent',
                      *(str(ROOT / f) for f in STRICT))
    assert rc == 0, report
