"""
Start and stop node processes the way ``ros2 run`` and ``ros2 launch`` do.

One home for it: the demo, the benchmarks and the tests all start nodes through
:class:`NodeProcess`. Each node is the installed executable found through the ament
index (``<prefix>/lib/bumper_mdp/<name>``, where ``ros2 run`` looks), runs in its own
process group with the caller's environment (the wheels re-exec python to set
``LD_LIBRARY_PATH``, so children must inherit it), DDS on loopback unless the caller
widened it, and is stopped with SIGINT to its group, as a launcher or a terminal does.
"""

import os
from pathlib import Path
import signal
import subprocess
import time
from types import TracebackType
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Type

from bumper_mdp.io.errors import InputError


def node_executable(name: str) -> str:
    """Find a node where ``ros2 run`` would: ``<prefix>/lib/bumper_mdp/<name>``."""
    from bumper_mdp.io.resources import prefix
    path = prefix() / 'lib' / 'bumper_mdp' / name
    if not path.exists():
        raise InputError('executable', str(path), 'not installed: run scripts/setup-venv.sh '
                         '(or colcon build and source install/setup.bash)')
    return str(path)


def child_env(log_dir: 'Optional[os.PathLike[str] | str]' = None,
              base: Optional[Mapping[str, str]] = None) -> Dict[str, str]:
    """Environment of node processes: inherited, DDS on loopback by default."""
    env = dict(os.environ if base is None else base)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if log_dir is not None:
        env.setdefault('ROS_LOG_DIR', str(Path(log_dir) / 'ros_log'))
    return env


def ros_value(value: Any) -> str:
    """Format a parameter value as ``-p name:=value`` wants it (YAML)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(ros_value(v) for v in value) + ']'
    if isinstance(value, str):  # always quoted: ``true``, ``123`` or ``[a, b]`` stay text
        return "'" + value.replace("'", "''") + "'"
    return repr(value)


def ros_arguments(params: Optional[Mapping[str, Any]] = None,
                  params_file: 'Optional[os.PathLike[str] | str]' = None,
                  remaps: Optional[Mapping[str, str]] = None) -> List[str]:
    """Return ``--ros-args`` with a parameter file, ``-p`` overrides and ``-r`` remaps."""
    line = ['--ros-args']
    if params_file:
        line += ['--params-file', str(params_file)]
    for key, value in (params or {}).items():
        line += ['-p', f'{key}:={ros_value(value)}']
    for src, dst in (remaps or {}).items():
        line += ['-r', f'{src}:={dst}']
    return line


def stop_processes(procs: Iterable['subprocess.Popen[Any]'], timeout: float = 10.0) -> None:
    """
    SIGINT to each process group, as ros2 launch does; SIGKILL what hangs.

    Before the SIGKILL a node that hangs gets SIGUSR1, on which it prints its threads'
    stacks into its log (``nodes.common.run``): what it was stuck in.
    """
    for proc in procs:
        if proc.poll() is None:
            with _gone():
                os.killpg(proc.pid, signal.SIGINT)
    deadline = time.monotonic() + timeout
    for proc in procs:
        try:
            proc.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            with _gone():
                os.killpg(proc.pid, signal.SIGUSR1)
            try:
                proc.wait(0.5)
            except subprocess.TimeoutExpired:
                pass
            with _gone():
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


class _gone:
    """Ignore ProcessLookupError: the group may have exited already."""

    def __enter__(self) -> '_gone':
        return self

    def __exit__(self, kind: Optional[Type[BaseException]], value: Optional[BaseException],
                 tb: Optional[TracebackType]) -> bool:
        return kind is ProcessLookupError


class NodeProcess:
    """
    One node in a child process: ``NodeProcess('learner', log_dir, {'prior': 2.0})``.

    ``params`` become ``-p`` overrides, ``params_file`` a ``--params-file``,
    ``remaps`` ``-r`` rules (``{'__ns': '/robot1'}`` sets the namespace); ``cmd``
    replaces the executable (a baseline process). Output goes to a log file.
    """

    def __init__(self, name: str, log_dir: 'os.PathLike[str] | str',
                 params: Optional[Mapping[str, Any]] = None,
                 params_file: 'Optional[os.PathLike[str] | str]' = None,
                 remaps: Optional[Mapping[str, str]] = None, args: Sequence[str] = (),
                 env: Optional[Mapping[str, str]] = None, cmd: Optional[Sequence[str]] = None,
                 cwd: 'Optional[os.PathLike[str] | str]' = None) -> None:
        self.name = name
        exe = list(cmd) if cmd else [node_executable(name)]
        line = exe + list(args) + ros_arguments(params, params_file, remaps)
        os.makedirs(log_dir, exist_ok=True)
        self.log_path = os.path.join(str(log_dir), f'{name}-{time.monotonic_ns()}.log')
        self.log = open(self.log_path, 'w+')
        self.proc = subprocess.Popen(line, cwd=cwd, env=child_env(log_dir, env),
                                     stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)

    @property
    def pid(self) -> int:
        """Process id (= its process group id)."""
        return self.proc.pid

    def output(self) -> str:
        """Everything the node printed so far (also after :meth:`close`)."""
        if not self.log.closed:
            self.log.flush()
        with open(self.log_path, errors='replace') as f:
            return f.read()

    def alive(self) -> bool:
        """Whether the process is still running."""
        return self.proc.poll() is None

    def signal(self, sig: int = signal.SIGINT) -> None:
        """Send ``sig`` to the node's process group, as a terminal does on Ctrl-C."""
        with _gone():
            os.killpg(self.proc.pid, sig)

    def stop(self, timeout: float = 10.0) -> Optional[int]:
        """SIGINT to the process group; SIGKILL if it hangs. Returns the exit code."""
        stop_processes([self.proc], timeout)
        self.log.flush()
        return self.proc.returncode

    def kill(self) -> None:
        """SIGKILL, as a crash would."""
        self.signal(signal.SIGKILL)
        self.proc.wait()

    def close(self) -> None:
        """Stop it and close its log."""
        self.stop()
        if not self.log.closed:
            self.log.close()
