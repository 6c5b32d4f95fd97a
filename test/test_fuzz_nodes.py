"""
Thousands of generated messages through every subscription of every node.

Real rclpy nodes, built in this process, get each generated message through the
handler their subscription calls. A message is either taken, or refused with an
InputError that leaves the node's state exactly as it was; any other exception is
a bug (the guard would keep the node alive, but it would hide a hole). Every
subscription of every node must go through the guard.
"""

import copy
import io
import json
import math

from geometry_msgs.msg import Twist, TwistStamped
from hypothesis import given, HealthCheck, settings, strategies as st
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import (
    Bool, Float64, Float64MultiArray, Header, Int32MultiArray, MultiArrayDimension, String)

from bumper_mdp.io.errors import InputError
from bumper_mdp.nodes.base_sim import BaseSim
from bumper_mdp.nodes.cmd_vel_mux import CmdVelMux
from bumper_mdp.nodes.keyboard_teleop import KeyboardTeleop
from bumper_mdp.nodes.learner import Learner
from bumper_mdp.nodes.policy_executor import PolicyExecutor
from bumper_mdp.nodes.scan_bumper import ScanBumper
from bumper_mdp.nodes.scripted_operator import ScriptedOperatorNode
from bumper_mdp.nodes.teleop_recorder import TeleopRecorder
from conftest import TABLE1

EXAMPLES = 250
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))
NAMES = ['left_bumper', 'right_bumper', 'back_turn_left', 'back_turn_right']

floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from([0.0, -0.0, 1e308, -1e308, 5e-324, 0.25, -0.2]))
int32 = st.integers(-2**31, 2**31 - 1)
names = st.one_of(st.sampled_from(NAMES), st.text(max_size=12))
json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**30, 10**30), floats, names),
    lambda inner: st.one_of(st.lists(inner, max_size=6),
                            st.dictionaries(st.text(max_size=8), inner, max_size=5)),
    max_leaves=20)
presentation_objs = st.fixed_dictionaries(
    {'states': st.one_of(st.lists(names, max_size=8), json_values),
     'decisions': st.one_of(st.lists(names, max_size=7), json_values),
     'payoff': st.one_of(floats, st.integers(-10**400, 10**400), json_values)},
    optional={'session': st.one_of(st.text(max_size=5), json_values),
              'run': st.one_of(st.text(max_size=5), json_values),
              'index': st.one_of(st.integers(-5, 2**63), json_values)})


def to_json(obj):
    try:
        return json.dumps(obj)
    except (ValueError, OverflowError):
        return repr(obj)


valid_objs = st.integers(1, 6).flatmap(lambda n: st.fixed_dictionaries({
    'states': st.lists(st.sampled_from(NAMES[:2]), min_size=n + 1, max_size=n + 1),
    'decisions': st.lists(st.sampled_from(NAMES[2:]), min_size=n, max_size=n),
    'payoff': st.floats(-1e6, 1e6), 'session': st.sampled_from(['s', 't']),
    'index': st.integers(0, 30)}))
texts = st.builds(String, data=st.one_of(
    valid_objs.map(to_json), presentation_objs.map(to_json), json_values.map(to_json),
    st.text(max_size=200),
    st.binary(max_size=100).map(lambda b: b.decode('latin-1')),
    st.integers(1, 3000).map(lambda n: '[' * n + ']' * n)))


def header(frame, sec, nanosec):
    msg = Header(frame_id=frame)
    msg.stamp.sec, msg.stamp.nanosec = sec, nanosec
    return msg


headers = st.builds(header, names, int32, st.integers(0, 2**32 - 1))


def twist(v, w, others):
    msg = Twist()
    msg.linear.x, msg.angular.z = v, w
    msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y = others
    return msg


twists = st.builds(twist, floats, floats, st.tuples(floats, floats, floats, floats))
promises = st.builds(lambda t, h: TwistStamped(twist=t, header=h), twists, headers)


def odometry(pose, twist_, sec):
    msg = Odometry()
    p = msg.pose.pose
    p.position.x, p.position.y = pose[0], pose[1]
    p.orientation.z, p.orientation.w = pose[2], pose[3]
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = twist_
    msg.header.stamp.sec = sec
    return msg


odoms = st.builds(odometry, st.tuples(floats, floats, floats, floats),
                  st.tuples(floats, floats), st.integers(0, 2**31 - 1))
float64s = st.builds(Float64, data=floats)


def multi_arrays(msg_type, labels, values, good):
    """Arrays of any layout, and of the right one (dim ``state`` of 2) with ``good`` data."""
    def build(dims, data):
        msg = msg_type(data=data)
        msg.layout.dim = [MultiArrayDimension(label=label, size=size, stride=size)
                          for label, size in dims]
        return msg
    return st.one_of(
        st.builds(build, st.lists(st.tuples(st.sampled_from(labels),
                                            st.integers(0, 2**32 - 1)), max_size=3),
                  st.lists(values, max_size=6)),
        st.builds(build, st.just([('state', 2)]), st.lists(good, min_size=2, max_size=2)))


arrays = multi_arrays(Int32MultiArray, ['state', 'decision', '', 'x'],
                      st.one_of(st.integers(-3, 3), int32), st.integers(0, 1))
float_arrays = multi_arrays(Float64MultiArray, ['state', 'bound', '', 'x'], floats,
                            st.floats(-4.0, 4.0))
floats32 = st.one_of(st.floats(width=32), st.sampled_from([0.2, 0.1, math.inf, 3.0]))


def laser_scan(angles, limits, ranges, sec):
    msg = LaserScan(angle_min=angles[0], angle_max=angles[1], angle_increment=angles[2],
                    range_min=limits[0], range_max=limits[1], ranges=ranges)
    msg.header.stamp.sec = sec
    return msg


scans = st.builds(laser_scan, st.tuples(floats32, floats32, floats32),
                  st.tuples(floats32, floats32), st.lists(floats32, max_size=400),
                  st.integers(0, 2**31 - 1))


def diagnostics(name, pairs):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    return DiagnosticArray(status=[DiagnosticStatus(
        name=name, values=[KeyValue(key=k, value=v) for k, v in pairs])])


diagnostic_arrays = st.builds(
    diagnostics, st.sampled_from(['/learner: inverse problem', 'x', '']),
    st.lists(st.tuples(st.sampled_from(['reaction_steps', 'reaction_trial', 'reactions_best',
                                        'reactions_best_mean_payoff', 'x']),
                       st.text(max_size=300)), max_size=6))
MESSAGES = {String: texts, Header: headers, Twist: twists, TwistStamped: promises,
            Odometry: odoms,
            Float64: float64s, Int32MultiArray: arrays, Float64MultiArray: float_arrays,
            Bool: st.builds(Bool, data=st.booleans()), LaserScan: scans,
            DiagnosticArray: diagnostic_arrays}


def state_of(node):
    """Return what a rejected message must leave untouched."""
    if isinstance(node, Learner):
        return json.dumps(node.session.to_dict(), default=repr)
    if isinstance(node, TeleopRecorder):
        return repr(copy.deepcopy({k: v for k, v in node.cutter.__dict__.items()}))
    if isinstance(node, BaseSim):
        return repr((node.cmd, node.cmd_time, node.world.x, node.world.y))
    if isinstance(node, ScanBumper):
        return repr(node.detector.zones)
    if isinstance(node, CmdVelMux):
        return repr((node.arbiter.sources, node.arbiter.locks, node.current))
    return repr((getattr(node, 'strategy', None), getattr(node, 'pending', None),
                 getattr(node, 'reactions', None), node.active, getattr(node, 'waiting', None)))


def check_invariants(node):
    """Assert what no message, taken or not, may break."""
    if isinstance(node, TeleopRecorder):
        c = node.cutter
        assert math.isfinite(c._useful) and 0.0 <= c._coverage <= 1e12
    if isinstance(node, BaseSim):
        node.tick()  # a taken command drives the world one step, in bounded time
        assert all(math.isfinite(v) for v in (node.world.x, node.world.y, node.world.theta))
    if isinstance(node, Learner):
        assert np.isfinite(node.est.r_hat).all() and np.isfinite(node.est.rls.C).all()


NODE_SETUPS = [(Learner, {'model_file': str(TABLE1)}),
               (Learner, {'discover': True}),
               (PolicyExecutor, {}),
               (ScriptedOperatorNode, {}),
               (TeleopRecorder, {'session_dir': ''}),
               (BaseSim, {}),
               (BaseSim, {'world': 'markov', 'model_file': str(TABLE1)}),
               (BaseSim, {'world': 'markov', 'model_file': str(TABLE1),
                          'publish_clock': True, 'lockstep': True}),
               (KeyboardTeleop, {}),
               (CmdVelMux, {}),
               (ScanBumper, {})]


@pytest.mark.parametrize('node_class, params', NODE_SETUPS,
                         ids=[f'{c.__name__}-{p.get("world", "")}'
                              + ('-discover' if p.get('discover') else '')
                              + ('-lockstep' if p.get('lockstep') else '')
                              for c, p in NODE_SETUPS])
def test_generated_messages_are_taken_or_refused_cleanly(make_node, node_class, params):
    node = make_node(node_class, **params) if node_class is not KeyboardTeleop else \
        make_node(lambda **kw: KeyboardTeleop(stream=io.StringIO(), **kw))
    subs = list(node.subscriptions)
    assert subs
    for sub in subs:
        handler = getattr(sub.callback, 'handler', None)
        assert handler is not None, f'{sub.topic_name} is not guarded'
        counts = {'taken': 0, 'refused': 0}

        @SETTINGS
        @given(MESSAGES[sub.msg_type])
        def feed(msg):
            before = state_of(node)
            try:
                handler(msg)
                counts['taken'] += 1
            except InputError as e:
                counts['refused'] += 1
                assert len(str(e)) < 600
                assert state_of(node) == before, f'{sub.topic_name}: refused but changed'
            check_invariants(node)
        feed()
        expected = 2 if sub.msg_type is Bool else EXAMPLES  # a Bool has two values
        assert counts['taken'] + counts['refused'] >= expected, (sub.topic_name, counts)
        print(node_class.__name__, sub.topic_name, counts)
