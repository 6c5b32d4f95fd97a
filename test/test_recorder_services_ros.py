"""
teleop_recorder's service mode over DDS, as a user calls it with ``ros2 service call``.

A scripted robot (this test) publishes odometry and bumps on the wall clock; the
presentation is cut by ``~/start_presentation`` and ``~/end_presentation``.
"""

import json
import math

from nav_msgs.msg import Odometry
import pytest
from std_msgs.msg import Header, String
from std_srvs.srv import Trigger

from bumper_mdp.nodes.common import EVENTS_QOS, PRESENTATIONS_QOS
from bumper_mdp.nodes.messages import set_yaw
from ros_harness import call, spin_for, spin_until, wait_subscribed

pytestmark = pytest.mark.ros

NS = '/svc'


class Robot:
    """Odometry at 20 Hz and bumps, stamped on the node's (wall) clock."""

    def __init__(self, node):
        self.node = node
        self.odom = node.create_publisher(Odometry, f'{NS}/odom', 100)
        self.bumper = node.create_publisher(Header, f'{NS}/bumper', EVENTS_QOS)
        self.x = self.y = self.yaw = 0.0

    def sample(self, v, w):
        msg = Odometry()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.pose.pose.position.x, msg.pose.pose.position.y = self.x, self.y
        set_yaw(msg.pose.pose.orientation, self.yaw)
        msg.twist.twist.linear.x, msg.twist.twist.angular.z = v, w
        self.odom.publish(msg)
        spin_for(self.node, 0.05)

    def forward(self, metres, steps=10):
        for _ in range(steps):
            self.x += metres / steps * math.cos(self.yaw)
            self.y += metres / steps * math.sin(self.yaw)
            self.sample(0.25, 0.0)

    def bump(self, state):
        self.sample(0.0, 0.0)
        self.bumper.publish(Header(stamp=self.node.get_clock().now().to_msg(),
                                   frame_id=state))
        spin_for(self.node, 0.05)

    def turn_left(self):
        for _ in range(3):
            self.sample(-0.2, 0.0)
        for _ in range(5):
            self.yaw += math.pi / 2 / 5
            self.sample(0.0, 2.0)


def test_end_presentation_while_the_robot_drives_on_ends_it_at_the_next_bump(ros_node,
                                                                             nodes):
    # after a decided reaction, while the robot cruised, this call killed the recorder
    heard = []
    ros_node.create_subscription(String, f'{NS}/presentations',
                                 lambda m: heard.append(json.loads(m.data)),
                                 PRESENTATIONS_QOS)
    recorder = nodes('teleop_recorder', {'bumps_per_presentation': 0, 'model_file': ''},
                     remaps={'__ns': NS})
    robot = Robot(ros_node)
    assert wait_subscribed(ros_node, {f'{NS}/odom': ['teleop_recorder'],
                                      f'{NS}/bumper': ['teleop_recorder']},
                           publishers=[robot.odom, robot.bumper])
    service = f'{NS}/teleop_recorder/'
    assert call(ros_node, Trigger, service + 'start_presentation').success
    robot.forward(1.0)
    robot.bump('left_bumper')
    robot.turn_left()
    robot.forward(0.5)  # back_turn_left decided; the robot cruises on
    ended = call(ros_node, Trigger, service + 'end_presentation')
    assert ended.success and 'next bump' in ended.message, ended.message
    robot.forward(0.5)
    robot.bump('right_bumper')
    robot.sample(0.0, 0.0)
    assert spin_until(ros_node, lambda: heard, 10), recorder.output()
    (p,) = heard
    assert p['states'] == ['left_bumper', 'right_bumper']
    assert p['decisions'] == ['back_turn_left'] and p['ended_by'] == 'service'
    assert p['payoff'] == pytest.approx(1.0, abs=0.05)
    assert recorder.alive()
    refused = call(ros_node, Trigger, service + 'end_presentation')
    assert not refused.success and 'end_presentation' in refused.message
