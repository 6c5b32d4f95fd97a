"""
``policy_executor``: drives forward and reacts to bumps with the active strategy.

Subscribes:
  ``bumper`` (std_msgs/Header): ``frame_id`` names the state (bumper) that fired.
  ``strategy`` (std_msgs/Int32MultiArray, latched): the latest strategy, dim
  ``state``, ``data[i]`` = 0-based decision in state i.
  ``reaction_strategy`` (std_msgs/Float64MultiArray, latched): a strategy named by
  its reactions, dim ``state``, ``data[i]`` = the turn (rad, + = left) in state i,
  any turn within ``turn_limits``: reactions the parameter file never named (what
  reaction discovery proposes). The later of the two topics' messages is the one run.
  A new strategy is swapped in between manoeuvres, never during one (one that arrives
  mid-manoeuvre is taken when the manoeuvre ends or is cut by ``enabled``; while
  disabled, at once); a message that does not fit is rejected with a logged reason
  and the active strategy stays.
Publishes:
  ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with ``enable_stamped_cmd_vel``).
  ``active_strategy`` (std_msgs/Int32MultiArray, latched): the strategy in use, each
  reaction as its nearest decision.
  ``active_reactions`` (std_msgs/Float64MultiArray, latched): the turn (rad) run in
  each state, the same layout as ``reaction_strategy``.
A decision's manoeuvre: back up at ``backup_speed`` for ``backup_duration``, then
turn in place by ``turn_angles[k]`` (a reaction's: by its turn) at ``turn_rate``;
then forward at ``forward_speed``. Runtime-settable: the speeds, durations, angles
and ``enabled``.
"""

import math

from std_msgs.msg import Float64MultiArray, Int32MultiArray

from bumper_mdp.io.errors import InputError
from bumper_mdp.nodes.common import declare_params, LATCHED_QOS, Param, run, subscribe
from bumper_mdp.nodes.driver import ReactiveDriver
from bumper_mdp.nodes.messages import (
    reactions_from_msg, reactions_msg, strategy_from_msg, strategy_msg)
from bumper_mdp.robot.reactions import classify_turn, describe_reactions


#: Its parameters besides a driver's.
PARAMETERS = (
    Param('initial_strategy', [''], 'decision names, one per state (empty: the first '
          'decision everywhere)'),
    Param('turn_limits', [-math.pi, math.pi], 'the turns (rad) it runs from '
          'reaction_strategy: [smallest, largest]'),
)


class PolicyExecutor(ReactiveDriver):
    """Runs the active strategy's reactions; hot-swaps new strategies between them."""

    def __init__(self, **kwargs):
        super().__init__('policy_executor', **kwargs)
        values = declare_params(self, PARAMETERS)
        initial, limits = values['initial_strategy'], values['turn_limits']
        if len(limits) != 2 or not -math.pi <= limits[0] <= limits[1] <= math.pi:
            raise InputError('turn_limits', list(limits), 'must be [lo, hi] with '
                             '-pi <= lo <= hi <= pi')
        self.turn_limits = (float(limits[0]), float(limits[1]))
        self.strategy = self.parse_initial(initial)
        self.reactions = None  # the turns per state of a reaction strategy, if one runs
        self.pending = None    # (strategy, reactions) that came mid-manoeuvre
        self.active_pub = self.create_publisher(Int32MultiArray, 'active_strategy', LATCHED_QOS)
        self.reactions_pub = self.create_publisher(Float64MultiArray, 'active_reactions',
                                                   LATCHED_QOS)
        subscribe(self, Int32MultiArray, 'strategy', self.on_strategy, LATCHED_QOS)
        subscribe(self, Float64MultiArray, 'reaction_strategy', self.on_reactions,
                  LATCHED_QOS)
        self.publish_active()
        self.get_logger().info(f'active strategy {self.describe(self.strategy, None)}')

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

    def turn_of(self, state, decision):
        """Return a reaction strategy's turn in ``state``; else the decision's angle."""
        if self.reactions is not None:
            return self.reactions[state]
        return super().turn_of(state, decision)

    def manoeuvre_done(self):
        """Swap in a strategy that arrived during the manoeuvre."""
        if self.pending is not None:
            self.swap(*self.pending)

    def on_strategy(self, msg):
        """Validate a new strategy; apply it now, or after the running manoeuvre."""
        self.offer(strategy_from_msg(msg, self.states, self.decisions), None)

    def on_reactions(self, msg):
        """Validate a reaction strategy (turns within ``turn_limits``); apply as a strategy."""
        reactions = reactions_from_msg(msg, self.states, self.turn_limits)
        nearest = tuple(classify_turn(a, self.turn_angles) for a in reactions)
        self.offer(nearest, reactions)

    def offer(self, strategy, reactions):
        """Swap now, or once the running manoeuvre ends (never mid-manoeuvre)."""
        if self.active is None or not self.settings.enabled:
            self.swap(strategy, reactions)
        else:
            self.pending = (strategy, reactions)

    def swap(self, strategy, reactions):
        """Make ``strategy`` (with its turns, if a reaction strategy) the active one."""
        self.pending = None
        if (strategy, reactions) == (self.strategy, self.reactions):
            return
        self.get_logger().info(f'strategy swapped: '
                               f'{self.describe(self.strategy, self.reactions)} -> '
                               f'{self.describe(strategy, reactions)}')
        self.strategy, self.reactions = strategy, reactions
        self.publish_active()

    def publish_active(self):
        """Publish the active strategy and the turn it runs in each state."""
        self.active_pub.publish(strategy_msg(self.strategy))
        turns = self.reactions or tuple(self.turn_angles[k] for k in self.strategy)
        self.reactions_pub.publish(reactions_msg(turns))

    def describe(self, strategy, reactions):
        """Show a strategy to people: decisions by name, a reaction strategy by its turns."""
        if reactions is None:
            return self.show(strategy)
        return f'({describe_reactions(reactions, self.states)})'


def main(args=None):
    """Run the policy_executor node."""
    return run(PolicyExecutor, args)


if __name__ == '__main__':
    main()
