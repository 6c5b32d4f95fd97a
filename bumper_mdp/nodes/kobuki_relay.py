"""
``kobuki_relay``: a Kobuki's bumper events as ``bumper`` events.

Subscribes ``events/bumper`` (kobuki_ros_interfaces/BumperEvent: ``bumper`` LEFT,
CENTER or RIGHT (0, 1, 2), ``state`` PRESSED or RELEASED; any QoS). Publishes
``bumper`` (std_msgs/Header, reliable: ``frame_id`` the state the bumper is, by
``states``, ``stamp`` the node's clock, as the event has none): one message per new
contact, none while it is held, none on release (:mod:`bumper_mdp.robot.contacts`).
Needs the kobuki_ros_interfaces package; without it the node says how to get it and
exits 2.

Tests: test_relays_ros.py (and test_contacts.py for what it does per event).
"""

import sys

from rclpy.node import Node
from std_msgs.msg import Header

from bumper_mdp.io.errors import InputError
from bumper_mdp.nodes.common import (
    BUMPER_QOS, declare_params, EVENTS_QOS, Param, robot_messages, run, subscribe)
from bumper_mdp.robot.contacts import ContactEdges, KOBUKI_BUMPERS, KOBUKI_STATES, state_map

PACKAGE, INSTALL = 'kobuki_ros_interfaces', 'sudo apt install ros-jazzy-kobuki-ros-interfaces'

PARAMETERS = (
    Param('states', list(KOBUKI_STATES), 'the state of the left, center and right bumper'),
)


class KobukiRelay(Node):
    """Relays a Kobuki's bumps to ``bumper``; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('kobuki_relay', **kwargs)
        msgs = robot_messages(PACKAGE, INSTALL)
        self.PRESSED, self.RELEASED = msgs.BumperEvent.PRESSED, msgs.BumperEvent.RELEASED
        states = declare_params(self, PARAMETERS)['states']
        self.edges = ContactEdges(state_map(KOBUKI_BUMPERS, states), release_timeout=0.0)
        self.pub = self.create_publisher(Header, 'bumper', EVENTS_QOS)
        subscribe(self, msgs.BumperEvent, 'events/bumper', self.on_event, BUMPER_QOS)
        self.get_logger().info('relaying ' + ', '.join(
            f'{b} -> {s}' for b, s in self.edges.state_of.items()))

    def on_event(self, msg):
        """Publish a bump when a bumper is pressed that no other of its state holds."""
        if msg.bumper >= len(KOBUKI_BUMPERS):
            raise InputError('events/bumper.bumper', msg.bumper, 'must be 0, 1 or 2 '
                             '(LEFT, CENTER, RIGHT)')
        bumper = KOBUKI_BUMPERS[msg.bumper]
        if msg.state == self.RELEASED:
            self.edges.release(bumper)
            return
        if msg.state != self.PRESSED:
            raise InputError('events/bumper.state', msg.state, 'must be 0 or 1 (RELEASED, '
                             'PRESSED)')
        now = self.get_clock().now()
        for state in self.edges.press(now.nanoseconds * 1e-9, bumper):
            self.pub.publish(Header(stamp=now.to_msg(), frame_id=state))


def main(args=None):
    """Run the kobuki_relay node."""
    return run(KobukiRelay, args)


if __name__ == '__main__':
    sys.exit(main())
