"""
The robots' relays over DDS, against the real message types built from their definitions.

``irobot_create_msgs`` and ``kobuki_ros_interfaces`` are built from ``test/interfaces``
with rosidl (``interfaces_build``); this test publishes a Create 3's hazard reports and
a Kobuki's bumper events as the robots do, and counts what reaches ``bumper``.
"""

import os
import time

import pytest
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Header

from bumper_mdp.nodes.common import EVENTS_QOS
from interfaces_build import build, PACKAGES, use
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros


@pytest.fixture(scope='module')
def robot_msgs():
    """Build the message packages; return the environment a relay needs for them."""
    import sys
    saved_env, saved_path = dict(os.environ), list(sys.path)
    yield use(build())
    # later tests in this worker see the venv as it is: no tf2_msgs, no robots' messages
    os.environ.clear()
    os.environ.update(saved_env)
    sys.path[:] = saved_path
    for name in [m for m in sys.modules if m.split('.')[0] in PACKAGES]:
        del sys.modules[name]


def relay(ros_node, nodes, robot_msgs, name, ns):
    """Start relay ``name`` in ``ns``; return (its process, the bumps it publishes)."""
    bumps = []
    sub = ros_node.create_subscription(Header, f'{ns}/bumper', bumps.append, EVENTS_QOS)
    proc = nodes(name, remaps={'__ns': ns}, env=dict(os.environ, **robot_msgs))
    # matched, not only in the graph: a relay seen there had not always matched this
    # subscription yet, and its first bumps went to nobody (a busy CI run)
    assert spin_until(ros_node, lambda: sub.get_publisher_count() >= 1, 30), proc.output()
    spin_for(ros_node, 0.3)  # the relay's side of the match
    return proc, bumps


def test_a_create3_bump_is_one_bump_however_long_it_is_reported(
        ros_node, nodes, robot_msgs):
    from irobot_create_msgs.msg import HazardDetection, HazardDetectionVector
    ns = '/create3'
    proc, bumps = relay(ros_node, nodes, robot_msgs, 'hazard_relay', ns)
    pub = ros_node.create_publisher(HazardDetectionVector, f'{ns}/hazard_detection',
                                    qos_profile_sensor_data)  # as the Create 3 does
    spin_for(ros_node, 1.0)  # best effort: let the relay's subscription match first

    def report(*hazards, times=5):
        for _ in range(times):  # the robot reports what it senses again and again
            msg = HazardDetectionVector()
            for kind, frame in hazards:
                d = HazardDetection(type=kind)
                d.header.frame_id = frame
                d.header.stamp = ros_node.get_clock().now().to_msg()
                msg.detections.append(d)
            pub.publish(msg)
            spin_for(ros_node, 0.05)
    BUMP, CLIFF, STALL = HazardDetection.BUMP, HazardDetection.CLIFF, HazardDetection.STALL
    report((BUMP, 'bump_front_left'))                      # 1: left_bumper
    report()                                               # released
    report((BUMP, 'bump_right'), (CLIFF, 'cliff_front_right'))  # 2: right_bumper
    report((BUMP, 'bump_right'), (BUMP, 'bump_front_right'))    # the same state, held
    report((CLIFF, 'cliff_side_left'), (STALL, 'base_link'))    # no bump hazards
    report((BUMP, 'bump_front_center'))                    # 3: head on, left_bumper
    spin_for(ros_node, 0.8)                                # no report: released
    report((BUMP, 'bump_front_center'))                    # 4
    assert spin_until(ros_node, lambda: len(bumps) >= 4, 5), proc.output()
    spin_for(ros_node, 0.5)
    assert [b.frame_id for b in bumps] == ['left_bumper', 'right_bumper', 'left_bumper',
                                           'left_bumper'], proc.output()
    assert all(b.stamp.sec > 0 for b in bumps)  # the detection's stamp


def test_a_kobuki_press_is_one_bump_and_a_release_none(ros_node, nodes, robot_msgs):
    from kobuki_ros_interfaces.msg import BumperEvent
    ns = '/kobuki'
    proc, bumps = relay(ros_node, nodes, robot_msgs, 'kobuki_relay', ns)
    pub = ros_node.create_publisher(BumperEvent, f'{ns}/events/bumper', 10)
    deadline = time.monotonic() + 10
    while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
        spin_for(ros_node, 0.05)
    # best effort: a reader that has not matched this writer yet drops what it sends,
    # though the writer already counts the reader (the first press went to nobody)
    spin_for(ros_node, 1.0)
    L, C, R = BumperEvent.LEFT, BumperEvent.CENTER, BumperEvent.RIGHT
    for bumper, state in ((L, BumperEvent.PRESSED),    # 1: left_bumper
                          (C, BumperEvent.PRESSED),    # the same state, still held
                          (L, BumperEvent.RELEASED), (C, BumperEvent.RELEASED),
                          (R, BumperEvent.PRESSED),    # 2: right_bumper
                          (R, BumperEvent.RELEASED),
                          (R, BumperEvent.PRESSED),    # 3
                          (7, BumperEvent.PRESSED)):   # no such bumper: refused, logged
        pub.publish(BumperEvent(bumper=bumper, state=state))
        spin_for(ros_node, 0.05)
    assert spin_until(ros_node, lambda: len(bumps) >= 3, 5), proc.output()
    spin_for(ros_node, 0.5)
    assert [b.frame_id for b in bumps] == ['left_bumper', 'right_bumper', 'right_bumper']
    assert proc.alive() and 'events/bumper.bumper' in proc.output()


def test_a_relay_without_its_message_package_says_how_to_get_it(nodes):
    proc = nodes('hazard_relay')
    assert proc.proc.wait(60) == 2
    assert 'irobot_create_msgs' in proc.output() and 'apt install' in proc.output()


def test_base_sim_publishes_tf_for_rviz(ros_node, nodes, robot_msgs):
    # no TF was published: RViz could place neither base_link nor base_scan
    from tf2_msgs.msg import TFMessage
    from bumper_mdp.nodes.common import LATCHED_QOS
    tf, static = [], []
    ros_node.create_subscription(TFMessage, '/tf', tf.append, 100)
    ros_node.create_subscription(TFMessage, '/tf_static', static.append, LATCHED_QOS)
    sim = nodes('base_sim', {'world': 'room'}, env=dict(os.environ, **robot_msgs))
    assert spin_until(ros_node, lambda: len(tf) >= 5 and static, 30), sim.output()
    (scan,) = static[0].transforms
    assert (scan.header.frame_id, scan.child_frame_id) == ('base_link', 'base_scan')
    odom = tf[-1].transforms[0]
    assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_link')
    assert odom.header.stamp.sec > 0 and odom.transform.rotation.w != 0.0
