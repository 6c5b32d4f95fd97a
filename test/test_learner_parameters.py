"""The learner's parameter spec (``nodes.learner_parameters``): the core's defaults, checked."""

import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.nodes.learner_parameters import CHOICES, LEARNING, learner_settings, NODE
from bumper_mdp.robot.learning import LearnerSettings, OnlineLearner
from conftest import NAMES, Said


def defaults():
    return {p.name: p.default for p in LEARNING}


def test_the_default_settings_are_the_ros_free_learners():
    s = learner_settings(*NAMES, defaults())
    plain = LearnerSettings(*NAMES)
    for field in ('step_payoffs', 'regressor', 'forgetting', 'prior', 'gate', 'method',
                  'samples', 'seed', 'world', 'checkpoint', 'snapshot_every'):
        assert getattr(s, field) == getattr(plain, field), field
    assert s.space is None  # discover is off by default


def test_every_writable_choice_is_a_choice_of_the_online_learner_with_its_default():
    learner = OnlineLearner(LearnerSettings(*NAMES), Said())
    assert [p.name for p in CHOICES] == list(vars(learner.choices))
    for p in CHOICES:
        assert p.writable
        assert getattr(learner.choices, p.name) == p.default, p.name
    names = [p.name for p in (*LEARNING, *CHOICES, *NODE)]
    assert len(names) == len(set(names))  # one home each
    assert not any(p.writable for p in LEARNING)


def test_a_reaction_space_comes_from_the_range_or_the_list_and_a_bad_range_is_named():
    on = dict(defaults(), discover=True)
    ranged = learner_settings(*NAMES, on).space
    listed = learner_settings(*NAMES, on, listed=[1.5, 0.0, -1.5]).space
    assert ranged is not None and len(ranged) > 3
    assert listed is not None and listed.angles == (-1.5, 0.0, 1.5)
    with pytest.raises(InputError, match='reaction_range'):
        learner_settings(*NAMES, dict(on, reaction_range=[0.5]))
