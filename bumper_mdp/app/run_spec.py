"""
One typed description of a run, :class:`RunSpec`, and :func:`render` of it to nodes.

The launch file, ``bumper-mdp demo``, ``bumper-mdp teach`` and the benchmarks all
describe what they start as a spec, and :func:`render` turns it into each node's
executable, namespace, remaps and parameters (:class:`NodeRun`): one place says which
node takes which setting, so they cannot disagree.

A field left ``None`` is not given: the node's parameter file (or its own default)
holds, as a launch argument left out does. The launch file gives only the arguments
on its command line; the demo and teach give everything they decide.

Tests: test_run_spec.py, test_launch_file.py (the launch and the demo render one graph).
"""

from dataclasses import dataclass, field, fields
import hashlib
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.resources import config_path
from bumper_mdp.mdp.context import context_kind
from bumper_mdp.sim.worlds import WORLDS

#: The drivers feed the mux, which alone drives the base; each command's horizon goes
#: the same way.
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
                'near_optimal', 'next_demonstration', 'learned_presentations',
                'reaction_strategy')

#: What stands for the robot in each kind of run: the simulated base, or the relay (or
#: scan_bumper) that makes a real robot's contacts the ``bumper`` events.
ROBOT_SENSORS: Dict[str, Tuple[str, ...]] = {
    'sim': (), 'create3': ('hazard_relay',), 'kobuki': ('kobuki_relay',),
    'turtlebot3': ('scan_bumper',)}
ROBOTS = tuple(ROBOT_SENSORS)
#: Where a robot's driver takes its velocity command, where it is not ``cmd_vel``: the
#: mux publishes there and the recorder listens there.
ROBOT_CMD_VEL = {'kobuki': 'commands/velocity'}
SENSORS = ('bumper', 'scan')
OPERATORS = ('scripted', 'keyboard')
#: The executor runs the learner's ``strategy`` (explored) or its ``best_strategy``.
EXECUTOR_FOLLOWS = ('strategy', 'best_strategy')

#: The nodes that count bumps into presentations: they must agree on how many.
COUNTS_BUMPS = ('base_sim', 'scripted_operator', 'teleop_recorder', 'keyboard_teleop')

#: The nodes that name states and decisions (``declare_names``): they must agree on them.
NAMES_STATES = ('scripted_operator', 'policy_executor', 'keyboard_teleop', 'teleop_recorder',
                'learner')

#: Which nodes take a spec field, and as which parameter; ``*``: every node. The
#: fields not here are rendered by rules of their own in :func:`render`.
PARAMETERS: Dict[str, Tuple[Tuple[str, ...], str]] = {
    'model_file': (('*',), 'model_file'),
    'context': (NAMES_STATES, 'context'),
    'world': (('base_sim',), 'world'),
    'room_file': (('base_sim',), 'room_file'),
    'drift_file': (('base_sim',), 'drift_file'),
    'drift_at': (('base_sim',), 'drift_at_presentation'),
    'real_time_factor': (('base_sim',), 'real_time_factor'),
    'lockstep': (('base_sim',), 'lockstep'),
    'lockstep_timeout': (('base_sim',), 'lockstep_timeout'),
    'paused': (('base_sim',), 'paused'),
    'time_step': (('base_sim',), 'time_step'),
    'bumps': (COUNTS_BUMPS, 'bumps_per_presentation'),
    'payoff': (('teleop_recorder', 'learner', 'keyboard_teleop'), 'payoff'),
    'session_dir': (('teleop_recorder',), 'session_dir'),
    'discover': (('teleop_recorder', 'learner'), 'discover'),
    'checkpoint': (('learner',), 'checkpoint'),
    'exploration': (('learner',), 'exploration'),
    'step_payoffs': (('learner',), 'step_payoffs'),
    'max_trial_share': (('learner',), 'max_trial_share'),
    'publish_period': (('learner',), 'publish_period'),
    'reaction_control': (('scripted_operator', 'policy_executor'), 'reaction_control'),
    'command_horizon': (('scripted_operator', 'policy_executor'), 'command_horizon'),
    'strategies': (('scripted_operator',), 'strategies'),
    'epsilon': (('scripted_operator',), 'epsilon'),
    'release_after': (('keyboard_teleop',), 'release_after'),
}


@dataclass(frozen=True)
class RunSpec:
    """
    What a run starts: the robots and their sensing, the world, the rates, the seeds.

    ``robot`` is ``sim`` (base_sim) or a real robot (:data:`ROBOTS`); ``robots`` > 1 is a
    fleet in ``/robot1`` ... (one learner at the root unless ``learner_per_robot``).
    ``None``: not given, the parameter file's value holds. ``seed`` is robot 1's; robot
    I of a fleet gets ``seed + I - 1`` (``I - 1`` when not given), and its recorder
    ``<session_name>_robotI``. ``bumps`` is every counting node's
    ``bumps_per_presentation`` (:data:`COUNTS_BUMPS`).
    """

    robot: str = 'sim'
    robots: int = 1
    learner_per_robot: bool = False
    sensor: str = 'bumper'
    operator: str = 'scripted'
    # the simulated world and its clock
    world: Optional[str] = None
    room_file: Optional[str] = None
    model_file: Optional[str] = None
    drift_file: Optional[str] = None
    drift_at: Optional[int] = None
    use_sim_time: Optional[bool] = None
    real_time_factor: Optional[float] = None
    lockstep: Optional[bool] = None
    lockstep_timeout: Optional[float] = None
    paused: Optional[bool] = None   # base_sim starts paused: the run starts it
    time_step: Optional[float] = None
    seed: Optional[int] = None
    # presentations
    bumps: Optional[int] = None
    payoff: Optional[str] = None
    session_dir: Optional[str] = None
    session_name: Optional[str] = None
    discover: Optional[bool] = None
    context: Optional[str] = None   # a context kind (bumper_mdp.mdp.context)
    # the learner
    checkpoint: Optional[str] = None
    exploration: Optional[str] = None
    step_payoffs: Optional[str] = None
    max_trial_share: Optional[float] = None
    publish_period: Optional[float] = None
    # the drivers
    executor_enabled: Optional[bool] = None
    executor_follows: str = 'strategy'
    reaction_control: Optional[str] = None
    command_horizon: Optional[float] = None
    strategies: Optional[str] = None
    epsilon: Optional[float] = None
    release_after: Optional[float] = None

    def check(self) -> 'RunSpec':
        """Refuse a spec that cannot run, naming the field and its value."""
        for name, value, kinds in (('robot', self.robot, tuple(ROBOT_SENSORS)),
                                   ('sensor', self.sensor, SENSORS),
                                   ('operator', self.operator, OPERATORS),
                                   ('executor_follows', self.executor_follows,
                                    EXECUTOR_FOLLOWS)):
            if value not in kinds:
                raise InputError(name, value, f'must be one of {list(kinds)}')
        if self.world is not None and self.world not in WORLDS:
            raise InputError('world', self.world, f'must be one of {list(WORLDS)}')
        if self.context is not None:
            context_kind(self.context)
        if isinstance(self.robots, bool) or not isinstance(self.robots, int) or \
                self.robots < 1:
            raise InputError('robots', self.robots, 'must be a whole number, 1 or more')
        if self.robot != 'sim':
            for name in ('world', 'use_sim_time', 'real_time_factor', 'lockstep'):
                if getattr(self, name) is not None:
                    raise InputError(name, getattr(self, name), f'only with robot sim '
                                     f'(robot {self.robot} runs on its own clock)')
            if self.sensor != 'bumper':
                raise InputError('sensor', self.sensor, 'only with robot sim (a '
                                 'turtlebot3 uses its lidar)')
        kind = WORLDS.get(self.world or 'room')
        if self.sensor == 'scan' and kind is not None and not kind.scans:
            raise InputError('sensor', 'scan', f'needs a world with walls (the {self.world} '
                             'world has no geometry to scan)')
        return self

    @property
    def shared_learner(self) -> bool:
        """Whether a fleet shares one learner at the root."""
        return self.robots > 1 and not self.learner_per_robot

    def given(self) -> Dict[str, Any]:
        """Return the fields that are set, by name: those that are not ``None``."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if getattr(self, f.name) is not None}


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

    @property
    def full_name(self) -> str:
        """Return the node's fully qualified name: ``/robot1/base_sim``."""
        return f'{self.namespace}/{self.executable}'


@dataclass(frozen=True)
class NodeRun:
    """A node of a rendered spec: where it sits and the parameters the spec gives it."""

    node: NodeSpec
    parameters: Dict[str, Any] = field(default_factory=dict)

    @property
    def executable(self) -> str:
        """Return the name of the node's program, which is its node name too."""
        return self.node.executable


def robot_remaps(node: str, namespace: str, shared_learner: bool) -> Dict[str, str]:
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
        raise InputError('robot', robot, f'must be one of {list(ROBOT_SENSORS)}')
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


def world_id(kind: str, room_file: str = '', model_file: str = '') -> str:
    """
    Name a simulated world for the learner: kind, file stem and a hash of its content.

    ``room:l_shaped@1a2b3c4d``; an empty file is the shipped default (the square room,
    Table 1). The learner keeps its checkpoint per world, so learning of one world is
    never resumed in another, nor in an edited copy of it.
    """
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


#: What a node's parameter file sets for it: ``file_parameters(node) -> {name: value}``.
FileParameters = Callable[[str], Mapping[str, Any]]


def no_file(node: str) -> Mapping[str, Any]:
    """No parameter file: the nodes' own defaults hold."""
    return {}


def file_parameters(params_file: str) -> FileParameters:
    """
    Return what ``params_file`` sets for a node, by the node's name; read once.

    As rcl reads them for a node in any namespace: ``/**``, overridden by the
    ``/**/<node>`` section, overridden by the node's own.
    """
    import yaml
    try:
        with open(params_file, encoding='utf-8') as f:
            data = yaml.safe_load(f) or {}
    except (OSError, yaml.YAMLError) as e:
        raise InputError('params_file', params_file, f'cannot be read: {e}') from None
    if not isinstance(data, dict):
        raise InputError('params_file', params_file, 'is not a parameter file (a mapping '
                         'of node names)')

    def of(node: str) -> Mapping[str, Any]:
        out: Dict[str, Any] = {}
        for section in ('/**', f'/**/{node}', f'/{node}'):
            entry = data.get(section)
            values = entry.get('ros__parameters') if isinstance(entry, dict) else None
            out.update(values if isinstance(values, dict) else {})
        return out
    return of


def render(spec: RunSpec, file: FileParameters = no_file,
           root_namespace: str = '') -> List[NodeRun]:
    """
    Return every node of ``spec`` with the parameters it gives that node.

    ``file`` says what the nodes' parameter file sets (for what the spec leaves out:
    the learner names the world it learns in, the mux trusts promises only of a
    lock-stepped base_sim). ``root_namespace`` is one the whole graph is pushed into
    (a ``PushRosNamespace``), for the names parameters hold.
    """
    spec.check()
    sim_file = dict(file('base_sim'))
    base_given = spec.given()
    world = spec.world or sim_file.get('world', 'room')
    learner_world = (world_id(world, spec.room_file or sim_file.get('room_file', ''),
                              spec.model_file or sim_file.get('model_file', ''))
                     if spec.robot == 'sim' else f'robot:{spec.robot}')
    lockstep = spec.lockstep if spec.lockstep is not None else sim_file.get('lockstep')
    clock = spec.use_sim_time if spec.use_sim_time is not None else \
        sim_file.get('publish_clock')
    lockstepped = lockstep is True and clock is True and world in WORLDS and \
        not WORLDS[world].free_running
    enabled = spec.executor_enabled if spec.executor_enabled is not None else (
        False if spec.operator == 'keyboard' else None)  # it waits for you
    out = []
    for node in node_graph(spec.robots, spec.sensor, spec.operator, not spec.shared_learner,
                           spec.robot):
        name, i = node.executable, node.robot
        p: Dict[str, Any] = {}
        if spec.use_sim_time is not None:
            p['use_sim_time'] = spec.use_sim_time
        for attr, (nodes, parameter) in PARAMETERS.items():
            if attr in base_given and ('*' in nodes or name in nodes):
                p[parameter] = base_given[attr]
        remaps = dict(node.remaps)
        if name == 'base_sim' and spec.use_sim_time is not None:
            # base_sim is the clock: it never waits for one
            p.update(publish_clock=spec.use_sim_time, use_sim_time=False)
        if name == 'learner':
            # the learner controls nothing and follows no robot's clock: /clock at a high
            # real-time factor would wake it far more often than people look
            p['world'] = learner_world
            if spec.use_sim_time is not None:
                p['use_sim_time'] = False
        if name in ('base_sim', 'scripted_operator') and i is not None:
            if spec.robots > 1:
                p['seed'] = (spec.seed or 0) + i
            elif spec.seed is not None:
                p['seed'] = spec.seed
        if name == 'teleop_recorder' and spec.session_name is not None:
            p['session_name'] = spec.session_name + (f'_robot{i + 1}' if spec.robots > 1
                                                     and i is not None else '')
        if name == 'teleop_recorder' and spec.robot != 'sim':
            # a robot's odometry comes best effort
            p[f'qos_overrides.{root_namespace}{node.namespace}/odom.subscription.'
              'reliability'] = 'best_effort'
        if name == 'cmd_vel_mux' and lockstepped:
            # promises keep a source alive only for a lock-stepped base_sim (on the clock
            # it publishes); on a robot a dead driver's promise holds nothing
            p['lockstepped_base'] = True
        if name == 'policy_executor':
            if enabled is not None:
                p['enabled'] = enabled
            if spec.executor_follows != 'strategy':
                remaps['strategy'] = remaps.get(spec.executor_follows,
                                                spec.executor_follows)
        if name == 'keyboard_teleop' and enabled is False:
            p['executor'] = 'policy_executor'  # its r key hands the robot over
        out.append(NodeRun(NodeSpec(name, node.namespace, remaps, i), p))
    return out
