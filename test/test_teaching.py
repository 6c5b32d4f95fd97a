"""Teaching with the learner's hints (``mdp.teaching``): each presentation shows the hint."""

import numpy as np

from bumper_mdp.mdp.model import random_model
from bumper_mdp.mdp.posterior import belief, belief_rng
from bumper_mdp.mdp.session import LearningSession
from bumper_mdp.mdp.teaching import SimulatedLearner, teach


def test_with_hints_each_presentation_demonstrates_what_the_learner_suggested(table1):
    ps, learner = teach(table1, 6, 30, np.random.default_rng(1), teaching='hints')
    assert len(ps) == 6 and len(learner.beliefs) == 6
    replay = LearningSession(table1.m, table1.K)
    for n, p in enumerate(ps):
        if n:  # the first comes before any hint
            hint = belief(replay.est, belief_rng(0, replay.est)).next_demonstration
            assert all(k == hint[i] for i, k in zip(p.states, p.decisions)), (n, hint)
        replay.offer(p)
    assert replay.est.to_dict() == learner.est.to_dict()  # it learned all of them, once


def test_a_simulated_learner_learns_each_presentation_once_however_often_it_is_asked():
    rng = np.random.default_rng(2)
    model = random_model(2, 2, rng)
    ps, _ = teach(model, 3, 20, rng)
    learner = SimulatedLearner(2, 2)
    assert learner.hint([]) is None
    learner.take(ps[:2])
    first = learner.beliefs[-1]
    assert learner.take(ps[:2]) is first and learner.est.presentations == 2
    learner.take(ps)
    assert learner.est.presentations == 3 and len(learner.beliefs) == 3
