"""
Start and stop node processes the way ``ros2 run`` and ``ros2 launch`` do.

One home for it: the demo, the benchmarks and the tests all start nodes through
:class:`NodeProcess`. Each node is the installed executable found through the ament
index (``<prefix>/lib/bumper_mdp/<name>``, where ``ros2 run`` looks), runs in its own
process group with the caller's environment (the wheels re-exec python to set
``LD_LIBRARY_PATH``, so children must inherit it), DDS on loopback unless the caller
widened it, and is stopped with SIGINT to its group, as a launcher or a terminal does.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import signal
import subprocess
import time
from typing import Dict, List, Optional

from bumper_mdp.io.errors import InputError

#: The drivers feed the mux, which alone drives the base (the launch file and the demo
#: both wire it so); each command's horizon goes the same way.
REMAPS = {'policy_executor': {'cmd_vel': 'executor_cmd_vel',
                              'cmd_vel_horizon': 'executor_cmd_vel_horizon'},
          'scripted_operator': {'cmd_vel': 'teleop_cmd_vel',
                                'cmd_vel_horizon': 'teleop_cmd_vel_horizon'},
          'keyboard_teleop': {'cmd_vel': 'teleop_cmd_vel'},
          'cmd_vel_mux': {'cmd_vel_out': 'cmd_vel', 'cmd_vel_out_horizon': 'cmd_vel_horizon'}}

#: base_sim's time step when lock-stepped with the drivers: one step per tick of their
#: 20 Hz ``control_rate``, so no step waits out ``lockstep_timeout`` for a command.
LOCKSTEP_TIME_STEP = 0.05

#: In a fleet sharing one learner, the learner's topics: every robot's recorder feeds
#: ``/presentations``, every robot's executor and teleop reads the rest from the root.
FLEET_SHARED = ('presentations', 'strategy', 'best_strategy', 'confidence', 'near_confidence',
                'near_optimal', 'next_demonstration', 'learned_presentations')


def robot_remaps(node, namespace, shared_learner):
    """
    Return ``node``'s remaps for a robot in ``namespace`` ('' : the only robot).

    The mux wiring (:data:`REMAPS`), the robot's own simulated clock
    (``/clock`` -> ``<ns>/clock``) and TF (base_sim's ``/tf`` -> ``<ns>/tf``, as
    multi-robot setups keep one tree per robot) and, with a shared learner, its topics at the
    root (:data:`FLEET_SHARED`). The learner of a fleet itself is at the root.
    """
    out = dict(REMAPS.get(node, {}))
    if namespace:
        out['/clock'] = f'{namespace}/clock'
        if node == 'base_sim':  # each robot's frames in its own TF tree
            out.update({'/tf': f'{namespace}/tf', '/tf_static': f'{namespace}/tf_static'})
        if shared_learner:
            out.update({name: f'/{name}' for name in FLEET_SHARED})
    return out


@dataclass(frozen=True)
class NodeSpec:
    """One node of the graph: its executable, namespace and remaps, and whose it is."""

    executable: str
    namespace: str           # '' or '/robotI'
    remaps: Dict[str, str]   # without ``__ns``
    robot: Optional[int]     # 0-based robot; None: the fleet's shared learner

    @property
    def key(self) -> str:
        """Return a unique name for the node: ``robot1/base_sim``, ``learner``."""
        return f'{self.namespace}/{self.executable}'.lstrip('/')


#: What stands for the robot in each kind of run: the simulated base, or the relay (or
#: scan_bumper) that makes a real robot's contacts the ``bumper`` events.
ROBOT_SENSORS = {'sim': (), 'create3': ('hazard_relay',), 'kobuki': ('kobuki_relay',),
                 'turtlebot3': ('scan_bumper',)}
ROBOTS = tuple(ROBOT_SENSORS)
#: Where a robot's driver takes its velocity command, where it is not ``cmd_vel``: the
#: mux publishes there and the recorder listens there.
ROBOT_CMD_VEL = {'kobuki': 'commands/velocity'}


def node_graph(robots: int = 1, sensor: str = 'bumper', operator: str = 'scripted',
               learner_per_robot: bool = False, robot: str = 'sim') -> List[NodeSpec]:
    """
    Return the nodes of the closed loop, as the launch file and the demo start them.

    Per robot (``/robot1``, ... when more than one): with ``robot`` ``sim``, base_sim
    (its contacts on ``contact_bumper`` with ``sensor: scan``, where scan_bumper makes
    the bumps); on a real robot (:data:`ROBOT_SENSORS`) no base_sim, but what makes its
    contacts the bumps (a relay, or scan_bumper on a TurtleBot 3's lidar). Then the
    operator (``scripted_operator``, or ``keyboard_teleop``, which a person runs in a
    terminal), teleop_recorder, policy_executor and cmd_vel_mux; the learner per robot,
    or one at the root for the fleet (``learner_per_robot`` false, more than one robot).
    """
    if robot not in ROBOT_SENSORS:
        raise InputError('robot', robot, f'must be one of {list(ROBOTS)}')
    shared = robots > 1 and not learner_per_robot
    out = []
    for i in range(robots):
        ns = f'/robot{i + 1}' if robots > 1 else ''
        base = (['base_sim'] + (['scan_bumper'] if sensor == 'scan' else [])
                if robot == 'sim' else list(ROBOT_SENSORS[robot]))
        names = base + [
            'scripted_operator' if operator == 'scripted' else 'keyboard_teleop',
            'teleop_recorder', 'policy_executor', 'cmd_vel_mux'] + \
            ([] if shared else ['learner'])
        for name in names:
            remaps = robot_remaps(name, ns, shared)
            if name == 'base_sim' and sensor == 'scan':
                remaps['bumper'] = 'contact_bumper'
            if robot in ROBOT_CMD_VEL and name in ('cmd_vel_mux', 'teleop_recorder'):
                remaps['cmd_vel_out' if name == 'cmd_vel_mux' else 'cmd_vel'] = \
                    ROBOT_CMD_VEL[robot]
            out.append(NodeSpec(name, ns, remaps, i))
    if shared:
        out.append(NodeSpec('learner', '', {}, None))
    return out


def world_id(kind, room_file='', model_file=''):
    """
    Name a simulated world for the learner: kind, file stem and a hash of its content.

    ``room:l_shaped@1a2b3c4d``; an empty file is the shipped default (the square room,
    Table 1). The learner keeps its checkpoint per world, so learning of one world is
    never resumed in another, nor in an edited copy of it.
    """
    import hashlib
    from bumper_mdp.io.resources import config_path
    from bumper_mdp.sim.worlds import WORLDS
    if kind not in WORLDS:
        raise InputError('world', kind, f"must be {' or '.join(WORLDS)}")
    world = WORLDS[kind]
    given = {'room_file': room_file, 'model_file': model_file}[world.file_parameter]
    path = Path(given) if given else config_path(world.default_file)
    try:
        digest = hashlib.sha256(path.read_bytes()).hexdigest()[:8]
    except OSError as e:
        raise InputError(world.file_parameter, str(path),
                         f'cannot be read: {e.strerror}') from None
    return f'{kind}:{path.stem}@{digest}'


def node_executable(name):
    """Find a node where ``ros2 run`` would: ``<prefix>/lib/bumper_mdp/<name>``."""
    from bumper_mdp.io.resources import prefix
    path = prefix() / 'lib' / 'bumper_mdp' / name
    if not path.exists():
        raise InputError('executable', str(path), 'not installed: run scripts/setup-venv.sh '
                         '(or colcon build and source install/setup.bash)')
    return str(path)


def child_env(log_dir=None, base=None):
    """Environment of node processes: inherited, DDS on loopback by default."""
    env = dict(os.environ if base is None else base)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if log_dir is not None:
        env.setdefault('ROS_LOG_DIR', str(Path(log_dir) / 'ros_log'))
    return env


def ros_value(value):
    """Format a parameter value as ``-p name:=value`` wants it (YAML)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(ros_value(v) for v in value) + ']'
    if isinstance(value, str):  # always quoted: ``true``, ``123`` or ``[a, b]`` stay text
        return "'" + value.replace("'", "''") + "'"
    return repr(value)


def ros_arguments(params=None, params_file=None, remaps=None):
    """Return ``--ros-args`` with a parameter file, ``-p`` overrides and ``-r`` remaps."""
    line = ['--ros-args']
    if params_file:
        line += ['--params-file', str(params_file)]
    for key, value in (params or {}).items():
        line += ['-p', f'{key}:={ros_value(value)}']
    for src, dst in (remaps or {}).items():
        line += ['-r', f'{src}:={dst}']
    return line


def stop_processes(procs, timeout=10.0):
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

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        return kind is ProcessLookupError


class NodeProcess:
    """
    One node in a child process: ``NodeProcess('learner', log_dir, {'prior': 2.0})``.

    ``params`` become ``-p`` overrides, ``params_file`` a ``--params-file``,
    ``remaps`` ``-r`` rules (``{'__ns': '/robot1'}`` sets the namespace); ``cmd``
    replaces the executable (a baseline process). Output goes to a log file.
    """

    def __init__(self, name, log_dir, params=None, params_file=None, remaps=None, args=(),
                 env=None, cmd=None, cwd=None):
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
    def pid(self):
        """Process id (= its process group id)."""
        return self.proc.pid

    def output(self):
        """Everything the node printed so far (also after :meth:`close`)."""
        if not self.log.closed:
            self.log.flush()
        with open(self.log_path, errors='replace') as f:
            return f.read()

    def alive(self):
        """Whether the process is still running."""
        return self.proc.poll() is None

    def signal(self, sig=signal.SIGINT):
        """Send ``sig`` to the node's process group, as a terminal does on Ctrl-C."""
        with _gone():
            os.killpg(self.proc.pid, sig)

    def stop(self, timeout=10.0):
        """SIGINT to the process group; SIGKILL if it hangs. Returns the exit code."""
        stop_processes([self.proc], timeout)
        self.log.flush()
        return self.proc.returncode

    def kill(self):
        """SIGKILL, as a crash would."""
        self.signal(signal.SIGKILL)
        self.proc.wait()

    def close(self):
        """Stop it and close its log."""
        self.stop()
        if not self.log.closed:
            self.log.close()
