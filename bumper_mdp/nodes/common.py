"""
What the nodes share: QoS profiles, labelled arrays, the strategy message, main().

Topic layouts (see the README's topic contract):

* ``strategy`` / ``active_strategy``: ``std_msgs/Int32MultiArray``, one dim labelled
  ``state`` of size m; ``data[i]`` is the 0-based decision in 0-based state ``i``.
* ``payoff_estimates``: ``std_msgs/Float64MultiArray`` dims ``decision`` (K) x
  ``state`` (m), row-major: ``r_hat[k, i]``.
* ``transition_estimates``: dims ``decision`` x ``state`` x ``next_state``.
"""

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray, Int32MultiArray, MultiArrayDimension

from bumper_mdp.core.errors import InputError

#: The latest strategy: latched, so a node that starts late gets it at once.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     history=HistoryPolicy.KEEP_LAST)
#: Bumper events: never dropped, never replayed to a late joiner (stale contacts).
EVENTS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
#: Finished presentations: kept for a learner that (re)starts late; it drops repeats.
PRESENTATIONS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: Streams (cmd_vel, odom, coverage): the usual reliable depth 10.
STREAM = QoSProfile(depth=10)


def labelled_array(msg_type, values, dims):
    """Fill a ``*MultiArray`` with row-major ``values`` and ``(label, size)`` dims."""
    msg = msg_type()
    stride = 1
    for _, size in dims:
        stride *= size
    for label, size in dims:
        msg.layout.dim.append(MultiArrayDimension(label=label, size=size, stride=stride))
        stride //= max(size, 1)
    msg.layout.data_offset = 0
    msg.data = list(values)
    return msg


def float_array(array, labels):
    """``Float64MultiArray`` of a numpy array with one label per axis."""
    return labelled_array(Float64MultiArray, [float(v) for v in array.ravel()],
                          list(zip(labels, array.shape)))


def strategy_msg(strategy):
    """``Int32MultiArray`` of a 0-based strategy (dim ``state``)."""
    return labelled_array(Int32MultiArray, [int(k) for k in strategy],
                          [('state', len(strategy))])


def strategy_from_msg(msg, states, decisions):
    """Validate a strategy message; returns the 0-based tuple or raises InputError."""
    dims = list(msg.layout.dim)
    if len(dims) != 1 or dims[0].label != 'state':
        raise InputError('layout.dim', [d.label for d in dims],
                         "must be one dimension labelled 'state'")
    data = list(msg.data)
    if len(data) != len(states) or dims[0].size != len(states):
        raise InputError('data', data, f'must have one decision per state '
                         f'({len(states)}: {list(states)})')
    for i, k in enumerate(data):
        if not 0 <= k < len(decisions):
            raise InputError(f'data[{i}]', k, f'unknown decision for state {states[i]!r}, '
                             f'expected 0..{len(decisions) - 1}')
    return tuple(int(k) for k in data)


def run(node_class, args=None):
    """Spin one node the way demo_nodes_py does, and shut down cleanly on Ctrl-C."""
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def declare(node, name, default, description, read_only=False, **ranges):
    """Declare a parameter with a descriptor; returns its value."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
    desc = ParameterDescriptor(description=description, read_only=read_only)
    if 'float_range' in ranges:
        lo, hi = ranges['float_range']
        desc.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi)]
    if 'int_range' in ranges:
        lo, hi = ranges['int_range']
        desc.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    return node.declare_parameter(name, default, desc).value


def declare_names(node):
    """
    Declare ``model_file``, ``states``, ``decisions``; returns the two name tuples.

    A non-empty ``model_file`` supplies the names (and wins over ``states`` and
    ``decisions``), so every node can be pointed at the same model.
    """
    from bumper_mdp.core.model import check_names, load_model
    model_file = declare(node, 'model_file', '', 'YAML model file whose state and '
                         'decision names are used (empty: use states and decisions)',
                         read_only=True)
    states = declare(node, 'states', ['left_bumper', 'right_bumper'],
                     'state names = bumper frame ids, in model order', read_only=True)
    decisions = declare(node, 'decisions', ['back_turn_left', 'back_turn_right'],
                        'decision names, in model order', read_only=True)
    if model_file:
        model = load_model(model_file)
        return model.states, model.decisions
    return check_names('states', list(states)), check_names('decisions', list(decisions))


def declare_manoeuvre(node, decisions):
    """Declare the reaction parameters shared by executor, recorder and Markov world."""
    from bumper_mdp.core.reactions import check_turn_angles
    angles = declare(node, 'turn_angles', [1.5708, -1.5708],
                     'heading change (rad, + = left) of each decision after backing up')
    return check_turn_angles(angles, decisions)
