"""
What the nodes share: QoS profiles, parameter declaration, guarded callbacks, main().

A node's parameters can be written as a spec, one :class:`Param` record each (name,
default, one line of doc, limits, writable), that :func:`declare_settings` declares
into a typed record of the node's settings (a dataclass, updated when a writable one
is set), as generate_parameter_library does for C++ nodes; :func:`declare_params`
returns plain values by name, for what a node reads once.

Messages and the records they carry are converted in :mod:`bumper_mdp.nodes.messages`.
"""

from dataclasses import dataclass
import faulthandler
import math
import os
import signal
import sys
import time
import weakref
from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Type, TypeVar

from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from bumper_mdp.io.errors import InputError, loggable
from bumper_mdp.io.presentations import PAYOFFS
from bumper_mdp.robot.reactions import DEFAULT_DECISIONS, DEFAULT_STATES
from bumper_mdp.robot.recording import DEFAULT_BUMPS

#: The latest strategy: latched, so a node that starts late gets it at once.
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         history=HistoryPolicy.KEEP_LAST)
#: Bumper events: never dropped, never replayed to a late joiner (stale contacts).
EVENTS_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
#: Subscriptions to contacts, ``bumper`` and a robot's own (the relays'
#: ``hazard_detection``, ``events/bumper``): best effort and volatile, so they take any
#: publisher, a robot bridge's best-effort one as well as a reliable one (base_sim,
#: scan_bumper, the relays publish EVENTS_QOS), which then delivers best effort;
#: loss-free on one machine at bump rates.
BUMPER_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
#: Finished presentations: kept for a learner that (re)starts late; it drops repeats.
PRESENTATIONS_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                               durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: Rejected messages of a topic logged one by one before the log is rate-limited.
LOG_EVERY = 10
#: Streams (cmd_vel, odom, coverage): the usual reliable depth 10.
STREAM_QOS = QoSProfile(depth=10)
#: Streams a node must take whole (the recorder's odometry and commands, the simulator's
#: commands): reliable and deep, so a busy moment queues samples instead of overwriting
#: them (a depth of 10 lost whole manoeuvres at a high real-time factor: docs/interfaces.md).
WHOLE_STREAM_QOS = QoSProfile(depth=1000)

#: The longest a node waits for work before it looks whether it was stopped (s). On
#: Ctrl-C rclpy's signal thread wakes the executor, then shuts the context down; an
#: executor that looked in between would otherwise wait again, for ever if no message
#: or timer comes (seen on a busy machine).
STOP_POLL = 0.5


def run(node_class, args=None):
    """
    Spin one node the way demo_nodes_py does; returns the process's exit code.

    It waits for work at most ``STOP_POLL`` at a time.

    Ctrl-C in a terminal signals the whole process group, and ``ros2 launch`` then
    signals its nodes again. rclpy's own handler shuts the context down, which ends
    the spin at a safe point; the Python-level handler behind it does nothing, so no
    KeyboardInterrupt is raised in the middle of rclpy's or our code, and once the
    spin has ended further signals are ignored so the cleanup (closing a bag, a last
    snapshot) runs to its end. A node that cannot start with its parameters, or with
    the files they name (missing, read-only, a full disk), says why in one line and
    exits 2.
    """
    import rclpy
    from rclpy.exceptions import ParameterException
    stopper = _Stopper(os.path.basename(sys.argv[0]) or node_class.__name__)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _behind_rclpy)  # before init: rclpy chains to it
    # SIGUSR1 prints every thread's stack: what a node that does not stop is doing
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    try:
        rclpy.init(args=args)
        try:
            try:
                stopper.node = node_class()
            except OSError as e:  # a file it was given: one line, as for a bad value
                raise InputError('file', e.filename or '', os.strerror(e.errno)
                                 if e.errno else str(e)) from None
            executor = stopper.executor = SingleThreadedExecutor()
            executor.add_node(stopper.node)
            while rclpy.ok():  # not rclpy.spin: see STOP_POLL
                executor.spin_once(timeout_sec=STOP_POLL)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except (InputError, ParameterException) as e:
            stopper.code = 2
            print(f'[{stopper.name()}] error: {e}', file=sys.stderr, flush=True)
        except Exception:  # noqa: B902
            if rclpy.ok():
                raise
            # rclpy's take raised while Ctrl-C shut the context down: a clean stop
        finally:
            stopper.stop()
    except KeyboardInterrupt:  # a signal before rclpy's handler was in place
        stopper.stop()
    return stopper.code


def _behind_rclpy(signum, frame):
    """Python-level SIGINT/SIGTERM handler: rclpy's, in front of it, does the work."""


class _Stopper:
    """Cleanup that runs once, whatever signals arrive meanwhile."""

    def __init__(self, name):
        self.node, self.code, self.done, self._name = None, 0, False, name
        self.executor = None

    def name(self):
        return self.node.get_name() if self.node is not None else self._name

    def stop(self):
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if self.done:
            return
        self.done = True
        import rclpy
        name = self.name()
        if self.executor is not None:
            # drops its wait, which may still hold the node's handles after a stop
            # between two spins; destroying the node under it once hung a base_sim
            self.executor.shutdown(timeout_sec=0)
        if self.node is not None:
            self.node.destroy_node()
        rclpy.try_shutdown()
        if self.node is not None:
            print(f'[{name}] stopped cleanly', flush=True)
        elif self.code == 0:  # a signal while the node was being built (it is in the
            print(f'[{name}] stopped while starting', flush=True)  # graph already)


def subscribe(node, msg_type, topic, callback, qos, **kwargs):
    """
    ``create_subscription`` whose callback can never kill the node.

    A message the callback refuses (InputError) or chokes on (any exception) is
    logged in one short line and counted in ``rejected(node)[topic]``: the first
    ``LOG_EVERY`` of a topic each, then at most one line a second with the count.
    The node keeps its last good state because every handler validates before it
    changes anything.
    """
    counts = rejected(node)
    counts.setdefault(topic, 0)
    last_log = [-math.inf]

    def guarded(msg):
        try:
            callback(msg)
        except Exception as e:  # noqa: B902 - whatever a message holds, the node lives on
            counts[topic] += 1
            now = time.monotonic()
            if counts[topic] <= LOG_EVERY or now - last_log[0] >= 1.0:
                last_log[0] = now
                kind = '' if isinstance(e, InputError) else f'{type(e).__name__}: '
                node.get_logger().warn(loggable(f'{topic}: message rejected ({counts[topic]}'
                                                f' so far): {kind}{str(e)[:300]}', 400))
    guarded.handler = callback
    return node.create_subscription(msg_type, topic, guarded, qos, **kwargs)


def configured_names(node, group):
    """
    Return the names configured under ``group`` in ``node``'s parameter overrides.

    As twist_mux lists its sources: ``<group>.<name>.<field>`` from a YAML file (flat
    or nested) or ``-p``, sorted.
    """
    return sorted({key.split('.')[1] for key in node._parameter_overrides
                   if key.startswith(group + '.') and key.count('.') == 2})


def robot_messages(package, install):
    """
    Import a robot's message package ``<package>.msg``, only when a node needs it.

    InputError if it is missing, saying how to get it (``install``): the node then
    says so in one line and exits 2.
    """
    import importlib
    try:
        return importlib.import_module(f'{package}.msg')
    except ImportError as e:
        raise InputError(package, str(e), f'the ROS 2 message package is missing: install '
                         f'it ({install}) or build it in your workspace, then source '
                         'its setup') from None


#: Per node: messages refused per topic (``subscribe``), and the runtime parameters'
#: checks and appliers (``declare``). Kept beside the node, not on it.
_REJECTED: 'weakref.WeakKeyDictionary[Any, Dict[str, int]]' = weakref.WeakKeyDictionary()
_RUNTIME: 'weakref.WeakKeyDictionary[Any, Dict[str, Any]]' = weakref.WeakKeyDictionary()


def rejected(node):
    """Return ``{topic: messages refused}`` of a node's :func:`subscribe` callbacks."""
    return _REJECTED.setdefault(node, {})


def runtime_parameters(node):
    """Return the names of the parameters :func:`declare` made writable on a node."""
    return set(_RUNTIME.get(node, ()))


def declare(node, name, default, description, read_only=False, check=None, apply=None,
            choices=None, **ranges):
    """
    Declare a parameter with a descriptor; returns its (checked) value.

    A writable parameter must say how it takes effect: ``apply(value)`` is called
    when it is set at run time, after ``check(value)`` (which returns the value to
    use, or raises InputError) has passed for every parameter of the same request,
    so a request is applied all or nothing. ``choices`` restricts a string.
    """
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
    if not read_only and apply is None:
        raise TypeError(f'{name}: a writable parameter needs apply= (or read_only=True)')
    if choices is not None:
        description += f' ({" | ".join(choices)})'
        check = _choice_check(name, choices, check)
    desc = ParameterDescriptor(description=description, read_only=read_only)
    if 'float_range' in ranges:
        lo, hi = ranges['float_range']
        desc.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi)]
    if 'int_range' in ranges:
        lo, hi = ranges['int_range']
        desc.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    if isinstance(default, float):  # rclpy's ranges let NaN through (no comparison holds)
        check = _finite_check(name, check)
    value = node.declare_parameter(name, default, desc).value
    if check is not None:
        value = check(value)
    if not read_only:
        runtime = _RUNTIME.get(node)
        if runtime is None:
            runtime = _RUNTIME[node] = {}
            node.add_on_set_parameters_callback(lambda ps: _set_parameters(runtime, ps))
        runtime[name] = (check, apply)
    return value


@dataclass(frozen=True)
class Param:
    """One parameter of a node: what :func:`declare` needs, in one record."""

    name: str
    default: Any    # its type is the parameter's (a list of str: a string array)
    doc: str        # one line, shown by ``ros2 param describe``
    writable: bool = False  # settable at run time (else read-only)
    choices: Optional[Tuple[str, ...]] = None
    float_range: Optional[Tuple[float, float]] = None
    int_range: Optional[Tuple[int, int]] = None

    def declare(self, node, apply=None):
        """Declare it on ``node``; return its value (``apply``: how a set takes effect)."""
        ranges = {k: v for k, v in (('float_range', self.float_range),
                                    ('int_range', self.int_range)) if v is not None}
        default = list(self.default) if isinstance(self.default, list) else self.default
        return declare(node, self.name, default, self.doc, read_only=not self.writable,
                       apply=apply, choices=self.choices, **ranges)


#: How the recorder cuts and scores presentations (the teleop and the scripted operator
#: share the count, each with a doc of its own).
BUMPS = Param('bumps_per_presentation', DEFAULT_BUMPS, 'bumps per presentation (0: start and '
              'end by service)', int_range=(0, 1_000_000))
PAYOFF = Param('payoff', 'useful_path', 'presentation payoff', choices=PAYOFFS)


def declare_params(node, spec: Sequence[Param],
                   apply: Optional[Callable[[str], Optional[Callable[[Any], None]]]] = None
                   ) -> Dict[str, Any]:
    """
    Declare a spec's parameters; return their values by name.

    A writable one needs ``apply(name)`` to give its setter; a node that keeps its
    settings takes them as a record instead (:func:`declare_settings`).
    """
    return {p.name: p.declare(node, apply(p.name) if p.writable and apply is not None
                              else None) for p in spec}


Settings = TypeVar('Settings')


def field_of(parameter: str) -> str:
    """Return the settings field of a parameter: its name, dots as underscores."""
    return parameter.replace('.', '_')


def declare_settings(node, settings: Type[Settings], spec: Sequence[Param],
                     apply: Optional[Callable[[str], Optional[Callable[[Any], None]]]] = None
                     ) -> Settings:
    """
    Declare ``spec``'s parameters; return their values as a ``settings`` record.

    ``settings`` is a dataclass with one field per parameter, named as it
    (:func:`field_of`), so editors and type checkers see every setting a node has (a
    field with a default may have no parameter: a setting this kind of node fixes). A
    writable parameter set at run time updates its field; ``apply(name)`` may give a
    setter that acts on it first, while the record still holds the old value.
    TypeError (at start) if the fields and the parameters differ.
    """
    import dataclasses
    fields = dataclasses.fields(settings)  # type: ignore[arg-type]
    by_field = {field_of(p.name): p for p in spec}
    needed = {f.name for f in fields if f.default is dataclasses.MISSING and
              f.default_factory is dataclasses.MISSING}
    odd = (set(by_field) - {f.name for f in fields}) | (needed - set(by_field))
    if odd:
        raise TypeError(f'{settings.__name__}: fields and parameters differ: {sorted(odd)}')

    def setter(name: str) -> Callable[[Any], None]:  # for each writable one
        own = apply(name) if apply is not None else None

        def take(value: Any) -> None:
            if own is not None:
                own(value)
            vars(made)[field_of(name)] = value  # the record's own field: a plain dataclass
        return take
    values = declare_params(node, spec, setter)
    made = settings(**{field_of(name): value for name, value in values.items()})
    return made


def _finite_check(name, check):
    def checked(value):
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(name, value, 'must be a finite number')
        return check(value) if check is not None else value
    return checked


def _choice_check(name, choices, check):
    def checked(value):
        if value not in choices:
            raise InputError(name, value, f'must be one of {list(choices)}')
        return check(value) if check is not None else value
    return checked


def _set_parameters(runtime, params):
    from rcl_interfaces.msg import SetParametersResult
    todo = []
    for p in params:
        if p.name not in runtime:
            continue  # read-only ones are refused by rclpy; use_sim_time is rclpy's own
        check, apply = runtime[p.name]
        try:
            todo.append((apply, check(p.value) if check is not None else p.value))
        except (InputError, TypeError, ValueError) as e:
            return SetParametersResult(successful=False, reason=f'{p.name}: {e}')
    for apply, value in todo:
        apply(value)
    return SetParametersResult(successful=True)


#: The names every node that speaks of states and decisions declares (``declare_names``).
NAMES = (
    Param('model_file', '', 'YAML model file whose state and decision names are used (empty: '
          'use states and decisions)'),
    Param('states', list(DEFAULT_STATES), 'state names = bumper frame ids, in model order'),
    Param('decisions', list(DEFAULT_DECISIONS), 'decision names, in model order'),
    Param('context', 'none', 'what a state adds to its bumper zone, observed at the bump: '
          'none | short_leg | previous_zone | previous_zone_short_leg (a model_file\'s own '
          'wins); the states are then named zone|label'),
)


def declare_names(node):
    """
    Declare ``model_file``, ``states``, ``decisions``, ``context``.

    Returns the :class:`~bumper_mdp.mdp.context.ContextStates` (the zones, which are
    the bumper frame ids, under the context) and the decision names. A non-empty
    ``model_file`` supplies the names (and wins over the parameters), so every node can
    be pointed at the same model; its context, if it has one, wins over ``context``.
    """
    from bumper_mdp.mdp.context import ContextStates, DEFAULT_CONTEXT
    from bumper_mdp.mdp.model import check_names, load_model
    values = declare_params(node, NAMES)
    model_file, states, decisions, context = (values[p.name] for p in NAMES)
    if model_file:
        model = load_model(model_file)
        own = model.context if model.context != DEFAULT_CONTEXT else context
        return ContextStates.of(model.zones, own), model.decisions
    return (ContextStates.of(check_names('states', list(states)), context),
            check_names('decisions', list(decisions)))


def declare_manoeuvre(node, decisions, apply):
    """
    Declare ``turn_angles``, shared by executor, operators, recorder and Markov world.

    Writable: ``apply(angles)`` gets the checked list (one distinct, finite angle per
    decision) when it is set at run time.
    """
    from bumper_mdp.mdp.angles import check_turn_angles
    from bumper_mdp.robot.reactions import DEFAULT_MANOEUVRE
    return declare(node, 'turn_angles', list(DEFAULT_MANOEUVRE.turn_angles),
                   'heading change (rad, + = left) of each decision after backing up',
                   check=lambda v: check_turn_angles(v, decisions), apply=apply)
