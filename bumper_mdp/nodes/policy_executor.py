"""
``policy_executor``: drives forward and reacts to bumps with the active strategy.

Subscribes:
  ``bumper`` (std_msgs/Header): ``frame_id`` names the state (bumper) that fired.
  ``strategy`` (std_msgs/Int32MultiArray, latched): the latest strategy, dim
  ``state``, ``data[i]`` = 0-based decision in state i. It is swapped in between
  manoeuvres, never during one (one that arrives mid-manoeuvre is taken when the
  manoeuvre ends or is cut by ``enabled``; while disabled, at once); a message that
  does not fit is rejected with a logged reason and the active strategy stays.
Publishes:
  ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with ``enable_stamped_cmd_vel``).
  ``active_strategy`` (std_msgs/Int32MultiArray, latched): the strategy in use.
A decision's manoeuvre: back up at ``backup_speed`` for ``backup_duration``, then
turn in place by ``turn_angles[k]`` at ``turn_rate``; then forward at
``forward_speed``. Runtime-settable: the speeds, durations, angles and ``enabled``.
"""

from std_msgs.msg import Int32MultiArray

from bumper_mdp.core.errors import InputError
from bumper_mdp.nodes.common import (
    declare, LATCHED_QOS, run, strategy_from_msg, strategy_msg, subscribe)
from bumper_mdp.nodes.driver import ReactiveDriver


class PolicyExecutor(ReactiveDriver):
    """Runs the active strategy's reactions; hot-swaps new strategies between them."""

    def __init__(self, **kwargs):
        super().__init__('policy_executor', **kwargs)
        initial = declare(self, 'initial_strategy', [''], 'decision names, one per state '
                          '(empty: the first decision everywhere)', read_only=True)
        self.strategy = self.parse_initial(initial)
        self.pending = None
        self.active_pub = self.create_publisher(Int32MultiArray, 'active_strategy', LATCHED_QOS)
        subscribe(self, Int32MultiArray, 'strategy', self.on_strategy, LATCHED_QOS)
        self.active_pub.publish(strategy_msg(self.strategy))
        self.get_logger().info(f'active strategy {self.show(self.strategy)}')

    def parse_initial(self, names):
        """Turn ``initial_strategy`` names into a 0-based strategy."""
        names = [n for n in names if n]
        if not names:
            return tuple(0 for _ in self.states)
        if len(names) != len(self.states):
            raise InputError('initial_strategy', names, f'needs one decision per state '
                             f'({len(self.states)})')
        for n in names:
            if n not in self.decisions:
                raise InputError('initial_strategy', n, f'unknown decision, expected one of '
                                 f'{list(self.decisions)}')
        return tuple(self.decisions.index(n) for n in names)

    def choose(self, state):
        """Take the active strategy's decision."""
        return self.strategy[state]

    def manoeuvre_done(self):
        """Swap in a strategy that arrived during the manoeuvre."""
        if self.pending is not None:
            self.swap(self.pending)

    def on_strategy(self, msg):
        """Validate a new strategy; apply it now, or after the running manoeuvre."""
        strategy = strategy_from_msg(msg, self.states, self.decisions)
        if self.active is None or not self.enabled:
            self.swap(strategy)
        else:
            self.pending = strategy  # never mid-manoeuvre; taken when it ends or is cut

    def swap(self, strategy):
        """Make ``strategy`` the active one, logging old and new."""
        self.pending = None
        if strategy == self.strategy:
            return
        self.get_logger().info(f'strategy swapped: {self.show(self.strategy)} -> '
                               f'{self.show(strategy)}')
        self.strategy = strategy
        self.active_pub.publish(strategy_msg(strategy))


def main(args=None):
    """Run the policy_executor node."""
    return run(PolicyExecutor, args)


if __name__ == '__main__':
    main()
