"""The test suite's own settings (pytest.ini): a test that hangs fails by name."""

import configparser
import subprocess
import sys

from conftest import ROOT


def test_a_hanging_test_fails_by_name_and_the_run_goes_on(tmp_path):
    """
    A test stuck forever ends the run's wait, not the run: pytest.ini's timeout.

    Without it one stuck DDS test keeps the whole suite waiting, saying nothing of
    which test it is.
    """
    ini = configparser.ConfigParser()
    ini.read(ROOT / 'pytest.ini')
    dump, fail = (float(ini['pytest'][k]) for k in ('faulthandler_timeout', 'timeout'))
    assert 0 < dump < fail  # the stacks are printed before the test is failed
    (tmp_path / 'test_stuck.py').write_text(
        'import time\n\n\ndef test_stuck():\n    time.sleep(600)\n\n\n'
        'def test_after():\n    pass\n')
    run = subprocess.run(
        [sys.executable, '-m', 'pytest', '-c', str(ROOT / 'pytest.ini'), '--rootdir',
         str(tmp_path), '-p', 'no:cacheprovider', '-n', '1', '-o', 'timeout=4',
         '-o', 'faulthandler_timeout=2',
         str(tmp_path / 'test_stuck.py')],
        cwd=tmp_path, capture_output=True, text=True, timeout=120)
    out = run.stdout + run.stderr
    assert run.returncode == 1, out
    assert 'Timeout' in out and 'in test_stuck' in out  # where it hung: the stack
    assert "crashed while running 'test_stuck.py::test_stuck'" in out  # by name
    assert '1 failed, 1 passed' in out  # and the run went on
