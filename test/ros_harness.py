"""
Start real nodes in their own processes and talk to them over DDS from the test.

Each node runs as the installed executable in ``.venv/lib/bumper_mdp`` (where
``ros2 run`` looks), in its own process group, with the test's loopback-only
environment, and is stopped with SIGINT as a launcher would.
"""

import os
import signal
import subprocess
import sys
import time

from bumper_mdp.demo import stop_processes
from conftest import ROOT

LIB = os.path.join(sys.prefix, 'lib', 'bumper_mdp')


def executable(name):
    """Path of an installed node executable; fails loudly if set-up did not run."""
    path = os.path.join(LIB, name)
    assert os.path.exists(path), f'{path} missing: run scripts/setup-venv.sh'
    return path


class NodeProcess:
    """One node in a child process: ``NodeProcess('learner', {'param': 1})``."""

    def __init__(self, name, params=None, remaps=None, args=(), log_dir=None):
        cmd = [executable(name)] + list(args) + ['--ros-args']
        for key, value in (params or {}).items():
            cmd += ['-p', f'{key}:={_param(value)}']
        for src, dst in (remaps or {}).items():
            cmd += ['-r', f'{src}:={dst}']
        self.name = name
        self.log = open(os.path.join(log_dir or os.environ.get('ROS_LOG_DIR', '/tmp'),
                                     f'{name}-{time.monotonic_ns()}.out'), 'w+')
        self.proc = subprocess.Popen(cmd, cwd=ROOT, env=os.environ.copy(),
                                     stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)

    def output(self):
        """Everything the node printed so far."""
        self.log.flush()
        with open(self.log.name) as f:
            return f.read()

    def alive(self):
        """Whether the process is still running."""
        return self.proc.poll() is None

    def stop(self, timeout=10.0):
        """SIGINT to the process group, as ros2 launch does; SIGKILL if it hangs."""
        stop_processes([self.proc], timeout)
        self.log.close()
        return self.proc.returncode

    def kill(self):
        """SIGKILL, as a crash would."""
        os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait()


def _param(value):
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_param(v) for v in value) + ']'
    if isinstance(value, str):
        return f"'{value}'" if value == '' else value
    return repr(value)


def spin_until(node, predicate, timeout=10.0):
    """Spin ``node`` until ``predicate()`` is true; returns its last value."""
    import rclpy
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        rclpy.spin_once(node, timeout_sec=0.02)
    return predicate()


def spin_for(node, seconds):
    """Spin ``node`` for ``seconds``."""
    import rclpy
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)
