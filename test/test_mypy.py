"""Type checks: mypy on the whole package, strict on the maths."""

from pathlib import Path

from mypy import api
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Checked with ``--strict``: every function typed, no implicit Any. The maths (every
#: module of ``mdp/``), the records and files (``io/``), the worlds (``sim/`` but the
#: closed loop), the learner (its core, store and reaction discovery), the recorder's
#: cutting, the teleop's screen, the mux, the manoeuvres, contacts and scan zones, the
#: description of a run and the progress bar.
STRICT = tuple(str(p.relative_to(ROOT)) for folder in ('mdp', 'io', 'sim')
               for p in sorted((ROOT / 'bumper_mdp' / folder).glob('*.py'))
               if p.name != 'closed_loop.py') + (
    'bumper_mdp/app/run_spec.py', 'bumper_mdp/app/progress.py',
    'bumper_mdp/robot/learning.py', 'bumper_mdp/robot/learner_store.py',
    'bumper_mdp/robot/discovery.py', 'bumper_mdp/robot/recording.py',
    'bumper_mdp/robot/teleop_screen.py', 'bumper_mdp/robot/mux.py',
    'bumper_mdp/robot/reactions.py', 'bumper_mdp/robot/contacts.py',
    'bumper_mdp/robot/scan_zones.py')


def mypy(tmp_path_factory, *args):
    cache = tmp_path_factory.getbasetemp() / 'mypy_cache'
    out, err, rc = api.run(['--ignore-missing-imports', '--cache-dir', str(cache), *args])
    return rc, out + err


@pytest.mark.linter
def test_mypy_finds_nothing_in_the_package(tmp_path_factory):
    rc, report = mypy(tmp_path_factory, str(ROOT / 'bumper_mdp'))
    assert rc == 0, report


@pytest.mark.linter
def test_mypy_strict_finds_nothing_in_the_maths(tmp_path_factory):
    rc, report = mypy(tmp_path_factory, '--strict', '--follow-imports=silent',
                      *(str(ROOT / f) for f in STRICT))
    assert rc == 0, report
