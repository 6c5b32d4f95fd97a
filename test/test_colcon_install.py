"""
A ``colcon build`` install works like the venv.

Built with the real ``colcon`` into a temporary workspace, the package runs from its
install as it does from the venv.

colcon lives in ``.venv-colcon`` (made by scripts/setup-venv.sh; it needs a setuptools
older than the main venv's). The install is used the way a ROS 2 install's
``setup.bash`` would set it up: the underlay (the main venv, where the ROS wheels
are) on PYTHONPATH, LD_LIBRARY_PATH and AMENT_PREFIX_PATH behind the install. The
executables run by their own shebang, as ``ros2 run`` runs them.
"""

import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import sysconfig
import time

import pytest

from conftest import ROOT

COLCON = ROOT / '.venv-colcon' / 'bin' / 'colcon'
pytestmark = [pytest.mark.ros, pytest.mark.skipif(
    not COLCON.exists(), reason=f'{COLCON} missing: scripts/setup-venv.sh makes it (on a '
    'ROS install colcon builds the package itself)')]
PY = f'python{sys.version_info.major}.{sys.version_info.minor}'


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """``colcon build`` of a copy of this repository's tracked files."""
    ws = tmp_path_factory.mktemp('ws')
    src = ws / 'src' / 'bumper_mdp'
    files = subprocess.run(['git', 'ls-files', '-z', '--cached', '--others',
                            '--exclude-standard'], cwd=ROOT, capture_output=True,
                           check=True).stdout.decode().split('\0')
    for name in filter(None, files):
        (src / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, src / name)
    env = {k: v for k, v in os.environ.items()
           if k not in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'VIRTUAL_ENV')}
    env['PATH'] = f'{COLCON.parent}:/usr/bin:/bin'
    build = subprocess.run([str(COLCON), 'build', '--packages-select', 'bumper_mdp'],
                           cwd=ws, env=env, capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stdout + build.stderr
    return ws


def installed_env(ws):
    """Return the environment a sourced ``install/setup.bash`` over the underlay gives."""
    prefix = ws / 'install' / 'bumper_mdp'
    underlay = sysconfig.get_paths()['purelib']
    env = dict(os.environ)
    env.pop('VIRTUAL_ENV', None)
    env['PYTHONPATH'] = f'{prefix / "lib" / PY / "site-packages"}:{underlay}'
    env['AMENT_PREFIX_PATH'] = f'{prefix}:{sys.prefix}'
    # the wheels' libraries: this process was started with them (the wheels re-exec)
    assert 'ros_' in env.get('LD_LIBRARY_PATH', '')
    env['PATH'] = f'{prefix / "lib" / "bumper_mdp"}:/usr/bin:/bin'
    return env, prefix


def test_colcon_install_has_the_ament_layout(workspace):
    prefix = workspace / 'install' / 'bumper_mdp'
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' /
            'bumper_mdp').exists()
    for name in ('base_sim', 'learner', 'policy_executor', 'bumper-mdp'):
        exe = prefix / 'lib' / 'bumper_mdp' / name
        assert os.access(exe, os.X_OK), exe
        assert str(ROOT / '.venv-colcon') in exe.read_text().splitlines()[0]
    assert (prefix / 'share' / 'bumper_mdp' / 'config' / 'rooms' / 'square.yaml').exists()


def test_installed_cli_finds_its_files_through_the_ament_index(workspace, tmp_path):
    env, prefix = installed_env(workspace)
    share = prefix / 'share' / 'bumper_mdp'
    where = subprocess.run([str(ROOT / '.venv-colcon' / 'bin' / 'python'), '-c',
                            'from bumper_mdp.io.resources import config_dir; '
                            'import bumper_mdp; print(config_dir()); print(bumper_mdp.__file__)'],
                           env=env, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    config, module = where.stdout.split()
    assert Path(config) == share / 'config' and str(prefix) in module, where.stderr
    solve = subprocess.run(['bumper-mdp', 'solve', str(share / 'config' / 'paper_table1.yaml'),
                            '--json'], env=env, capture_output=True, text=True, timeout=60,
                           cwd=tmp_path)
    assert solve.returncode == 0 and '"strategy_index": [\n    1,\n    2\n  ]' in solve.stdout, \
        solve.stderr
    paper = subprocess.run(['bumper-mdp', 'reproduce-paper', '--out', str(tmp_path / 'fig')],
                           env=env, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert paper.returncode == 0, paper.stderr
    assert len(list((tmp_path / 'fig').glob('*.png'))) == 4


def test_installed_base_sim_runs_and_stops_cleanly(workspace, tmp_path):
    env, _ = installed_env(workspace)
    proc = subprocess.Popen(['base_sim'], env=env, cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    time.sleep(4.0)
    assert proc.poll() is None, proc.stdout.read()
    os.killpg(proc.pid, signal.SIGINT)
    out = proc.communicate(timeout=20)[0]
    assert proc.returncode == 0, out
    assert 'room world ready' in out and 'Error' not in out and 'Traceback' not in out


def test_colcon_test_runs_the_pytest_suite(workspace):
    """
    ``colcon test`` in the workspace: what needs this checkout's venvs skips, saying so.

    The copy has neither ``.venv`` nor ``.venv-colcon`` (as on a ROS install): the
    colcon install tests and the venv-prefix tests skip with their reason; the rest
    pass.
    """
    env, _ = installed_env(workspace)
    env['PATH'] = f'{COLCON.parent}:{env["PATH"]}'
    run = subprocess.run([str(COLCON), 'test', '--packages-select', 'bumper_mdp',
                          '--pytest-args', '-rs', '-k',
                          'test_model or test_package or test_colcon_install'],
                         cwd=workspace, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    result = subprocess.run([str(COLCON), 'test-result', '--all'], cwd=workspace, env=env,
                            capture_output=True, text=True, timeout=60)
    summary = result.stdout.strip().splitlines()[-1]
    assert summary.startswith('Summary:') and ' 0 errors, 0 failures' in summary, summary
    assert int(summary.split()[1]) >= 12  # the model and package tests ran
    skipped = int(summary.split(',')[-1].split()[0])
    assert skipped == len([n for n in dir(sys.modules[__name__]) if n.startswith('test_')]) \
        + 2, summary  # this file's tests and the two venv-prefix tests, no more


def test_a_sourced_install_has_bumper_mdp_on_the_path(workspace, tmp_path):
    """The docs say ``bumper-mdp learn``: after sourcing the install it is found."""
    env, prefix = installed_env(workspace)
    env['PATH'] = '/usr/bin:/bin'
    found = subprocess.run(['sh', '-c', f'. {workspace / "install" / "setup.sh"} && '
                            'command -v bumper-mdp && bumper-mdp solve '
                            f'{prefix / "share" / "bumper_mdp" / "config" / "paper_table1.yaml"}'
                            ' --json'], env=env, capture_output=True, text=True, timeout=60,
                           cwd=tmp_path)
    assert found.returncode == 0, found.stdout + found.stderr
    assert found.stdout.splitlines()[0] == str(prefix / 'share' / 'bumper_mdp' / 'bin' /
                                               'bumper-mdp')
    assert '"strategy_index"' in found.stdout  # the command itself ran
