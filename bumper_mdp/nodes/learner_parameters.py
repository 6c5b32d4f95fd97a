"""
The ``learner`` node's parameters, one :class:`~bumper_mdp.nodes.common.Param` each.

The defaults are those of the ROS-free learner (:class:`LearnerSettings` for what is
fixed for its life, :class:`LearnerChoices` for what may change while it runs), so
each has one home; docs/interfaces.md's table is checked against
the declared values.
``model_file``, ``states`` and ``decisions`` are every node's (``declare_names``).
"""

from dataclasses import dataclass
from typing import List

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.journal import checkpoint_path
from bumper_mdp.mdp.direct import METHODS
from bumper_mdp.mdp.exploration import EXPLORATION
from bumper_mdp.mdp.inverse import REGRESSORS
from bumper_mdp.mdp.session import STEP_PAYOFFS
from bumper_mdp.nodes.common import declare_names, declare_params, declare_settings, Param, PAYOFF
from bumper_mdp.robot.discovery import (
    DEFAULT_RANGE, DEFAULT_RESOLUTION, ReactionSpace)
from bumper_mdp.robot.learning import LearnerChoices, LearnerSettings, OnlineLearner, PUBLISH_WHEN

S, L = LearnerSettings, LearnerChoices

#: Fixed for the learner's life (read-only): how it learns and where it keeps it.
LEARNING = (
    Param('regressor', S.regressor, 'payoff regressor', choices=REGRESSORS),
    Param('forgetting', S.forgetting, 'RLS and count forgetting factor (1: none)',
          float_range=(0.5, 1.0)),
    Param('prior', S.prior, 'Dirichlet pseudo-count per row of P_hat',
          float_range=(1e-6, 1e6)),
    Param('outlier_gate', S.gate, 'hold back a presentation whose payoff is this many '
          'predicted standard deviations off (0: never)', float_range=(0.0, 1e6)),
    Param('step_payoffs', S.step_payoffs, "'use': learn each step's payoff where a "
          "presentation has one; 'ignore': the totals only, as the paper",
          choices=STEP_PAYOFFS),
    PAYOFF,  # the kind it learns: another is refused, a presentation that says none is it
    Param('world', S.world, 'what it learns about, e.g. room:l_shaped@<hash> (the launch '
          'and the demo set it); a checkpoint saved for another world is refused (empty: '
          'not checked)'),
    Param('checkpoint', S.checkpoint, 'snapshot file; the journal is beside it; $ROS_HOME '
          '(~/.ros unless set), ~ and {world} (the world as a file name) are expanded '
          '(empty: nothing is saved)'),
    Param('snapshot_every', S.snapshot_every, 'presentations between snapshots',
          int_range=(1, 10**9)),
    Param('solver', S.method, 'direct problem solver', choices=METHODS),
    Param('posterior_samples', S.samples, 'posterior samples per belief',
          int_range=(10, 100_000)),
    Param('seed', S.seed, 'seed of the posterior samples (with the count learned: the '
          'same beliefs as bumper-mdp learn)', int_range=(0, 2**31 - 1)),
    Param('discover', False, 'reaction discovery: learn each step at the turn driven, '
          'propose reactions never shown and publish reaction_strategy instead of '
          'strategy'),
    Param('reaction_range', list(DEFAULT_RANGE), 'reaction space: turns of [smallest, '
          'largest] rad either way'),
    Param('reaction_resolution', DEFAULT_RESOLUTION, 'reaction space: rad between two '
          'candidate turns'),
)

#: Writable at run time: what is published, and how much it explores.
CHOICES = (
    Param('require_identifiable', L.require_identifiable, 'publish a strategy only once '
          'every (state, decision) pair has been seen', writable=True),
    Param('publish_when', L.publish_when, 'publish the strategy once', writable=True,
          choices=PUBLISH_WHEN),
    Param('confidence_threshold', L.confidence_threshold, 'confidence needed with publish_when: '
          'confident', writable=True, float_range=(0.0, 1.0)),
    Param('tolerance', L.tolerance, 'near_confidence: how sure it is that best_strategy '
          "is within this share of the optimum's mean payoff", writable=True,
          float_range=(0.0, 1.0)),
    Param('exploration', L.exploration, 'what the executor runs after each update',
          writable=True, choices=EXPLORATION),
    Param('epsilon', L.epsilon, 'probability of a random strategy with exploration: '
          'epsilon', writable=True, float_range=(0.0, 1.0)),
    Param('thompson_scale', L.thompson_scale, "spread of Thompson sampling's posterior "
          "sample, a share of the posterior's (1: the posterior itself; less explores "
          'less)', writable=True, float_range=(0.01, 1.0)),
    Param('max_trial_share', L.max_trial_share, 'share of bumps reaction discovery may spend '
          'on trials', writable=True, float_range=(0.0, 1.0)),
)

#: The node's own: what it takes from the topic, how often it publishes, priming.
NODE = (
    Param('max_message_bytes', 1_000_000, 'longest presentation message taken',
          int_range=(100, 2**31 - 1)),
    Param('publish_period', 0.05, 'shortest time between two publications of the '
          'estimates (s)', writable=True, float_range=(0.0, 10.0)),
    Param('prime_files', [''], 'presentations JSONL or rosbag2 to learn from at start, '
          'when there is no checkpoint'),
)


@dataclass
class LearnerNodeSettings:
    """The learner node's own parameters, by name (:data:`NODE`)."""

    max_message_bytes: int
    publish_period: float
    prime_files: List[str]


#: The reaction space as a list. Its default, [0.0] (a turn of 0 is no reaction), means
#: unset: rcl has no empty double array, and a parameter with no value is left out of
#: ``ros2 param dump`` (and empties any request that names it).
REACTION_ANGLES = Param('reaction_angles', [0.0], 'reaction space as a list of turns (rad, '
                        '+ = left); [0.0]: unset, reaction_range and reaction_resolution')


def learner_settings(states, decisions, values, listed=None):
    """Return the :class:`LearnerSettings` of the declared :data:`LEARNING` values."""
    v = values
    span = v['reaction_range']
    if len(span) != 2:
        raise InputError('reaction_range', list(span), 'must be [smallest, largest]')
    space = ReactionSpace.from_list(listed) if listed is not None else \
        ReactionSpace.from_range(span[0], span[1], v['reaction_resolution'])
    return LearnerSettings(
        tuple(states), tuple(decisions), v['step_payoffs'], v['regressor'],
        v['forgetting'], v['prior'], v['outlier_gate'], v['solver'],
        v['posterior_samples'], v['seed'], v['world'],
        checkpoint_path(v['checkpoint'], v['world']), v['snapshot_every'],
        space if v['discover'] else None, v['payoff'])


def declare_learning(node) -> LearnerSettings:
    """Declare the names and the read-only :data:`LEARNING` parameters; return the settings."""
    context, decisions = declare_names(node)
    states = context.names
    values = declare_params(node, LEARNING + (REACTION_ANGLES,))
    listed = list(values.pop(REACTION_ANGLES.name))
    return learner_settings(states, decisions, values,
                            None if listed == REACTION_ANGLES.default else listed)


def declare_choices(node, core: OnlineLearner, changed) -> None:
    """
    Declare the writable :data:`CHOICES` on ``node``: they are ``core``'s choices.

    Set at run time, one takes effect at once, and ``changed()`` is called so the
    node publishes what it changes.
    """
    def setter(name):
        def apply(value):
            if name == 'max_trial_share':  # discovery takes it at once
                core.trial_share = value
            changed()
        return apply
    core.choices = declare_settings(node, LearnerChoices, CHOICES, setter)
    core.trial_share = core.choices.max_trial_share  # the declared one, in discovery too
