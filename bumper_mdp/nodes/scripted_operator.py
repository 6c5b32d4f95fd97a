"""
``scripted_operator``: an unattended operator that teaches by driving the robot.

It drives like a person with a teleop would (``cmd_vel``), and on each bump picks
its reaction from the pure strategy it demonstrates in this presentation, drawn
anew every ``bumps_per_presentation`` bumps from ``strategies``; with ``epsilon``
it takes a random other decision, as a real operator mixes. The options are those
of ``bumper-mdp simulate``. With ``follow_hints`` it demonstrates, in each new
presentation, the learner's latest ``next_demonstration`` (std_msgs/Int32MultiArray,
latched, dim ``state``) instead, as ``simulate --teach hints`` does.

Tests: test_operator.py (the operator it runs), test_posterior.py (its hints) and
test_learning_loop_ros.py.
"""

from dataclasses import dataclass, replace

import numpy as np

from std_msgs.msg import Int32MultiArray

from bumper_mdp.mdp.operator import parse_strategies, ScriptedOperator
from bumper_mdp.nodes.common import BUMPS, declare_settings, LATCHED_QOS, Param, run, subscribe
from bumper_mdp.nodes.driver import ReactiveDriver
from bumper_mdp.nodes.messages import strategy_from_msg


#: Its parameters besides a driver's: those of ``bumper-mdp simulate``.
PARAMETERS = (
    Param('strategies', '', '1-based pure strategies it picks from, e.g. "1,1 2,2" '
          '(empty: all)'),
    Param('epsilon', 0.0, 'probability per bump of a random other decision',
          float_range=(0.0, 1.0)),
    Param('seed', 0, 'random seed', int_range=(0, 2**31 - 1)),
    replace(BUMPS, doc='bumps before a new strategy is drawn', int_range=(1, 1_000_000)),
    Param('follow_hints', False, "demonstrate the learner's next_demonstration in each new "
          'presentation', writable=True),
)


@dataclass
class ScriptSettings:
    """The scripted operator's own parameters, by name (:data:`PARAMETERS`)."""

    strategies: str
    epsilon: float
    seed: int
    bumps_per_presentation: int
    follow_hints: bool


class ScriptedOperatorNode(ReactiveDriver):
    """Teaches with a :class:`bumper_mdp.mdp.operator.ScriptedOperator`."""

    def __init__(self, **kwargs):
        super().__init__('scripted_operator', **kwargs)
        self.script = values = declare_settings(self, ScriptSettings, PARAMETERS)
        m, K = len(self.states), len(self.decisions)
        text = values.strategies
        strategies = parse_strategies(text, m, K) if text.strip() else None
        self.operator = ScriptedOperator(m, K, np.random.default_rng(values.seed),
                                         strategies, values.epsilon)
        self.hint = None
        subscribe(self, Int32MultiArray, 'next_demonstration', self.on_hint, LATCHED_QOS)
        self.bumps = 0
        self.get_logger().info(f'demonstrating {self.show(self.operator.current)}')

    def on_hint(self, msg):
        """Keep the learner's latest suggestion for the next presentation."""
        self.hint = strategy_from_msg(msg, self.states, self.decisions)

    def choose(self, state):
        """Take the demonstrated strategy's decision (or a mixed one)."""
        if self.bumps and self.bumps % self.script.bumps_per_presentation == 0:
            self.operator.new_presentation()
            if self.script.follow_hints and self.hint is not None:
                self.operator.current = self.hint
            self.get_logger().info(f'demonstrating {self.show(self.operator.current)}')
        self.bumps += 1
        return self.operator.decide(state)


def main(args=None):
    """Run the scripted_operator node."""
    return run(ScriptedOperatorNode, args)


if __name__ == '__main__':
    main()
