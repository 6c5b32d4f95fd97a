"""
Crafted snapshots, drawn by hypothesis: each is refused in one clear error, or learns on.

A learner's snapshot after 12 presentations of Table 1, with one value anywhere in it
replaced by another (a negative count, 1e99, 2**53, NaN, a string, a list, null):
loading it raises InputError naming what it refused, or the learner loads it and then
learns 10 valid presentations, neither raising anything else nor losing its strategy
(negative counts once meant no strategy was ever published; a fit of 1e99 held back
every valid presentation; ``counts.refused`` of 2**53 let a seen run [0, 2**53]
through, and every later presentation was a repeat).
"""

import json
import math
import os
import tempfile

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import dumps
from bumper_mdp.mdp.model import load_model
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.robot.learning import LearnerSettings, OnlineLearner
from conftest import Said, TABLE1

TABLE = load_model(TABLE1)
PS = simulate(TABLE, 22, 30, np.random.default_rng(8), with_step_payoffs=True)


def line(q):
    """Presentation ``q`` as the recorder sends it."""
    return json.loads(dumps(PS[q], TABLE.states, TABLE.decisions,
                            {'session': 's', 'run': 'r', 'index': q}))


def new_learner(path):
    core = OnlineLearner(LearnerSettings(TABLE.states, TABLE.decisions,
                                         checkpoint=str(path)), Said())
    core.recover([])
    return core


def saved_snapshot():
    """Return a snapshot (as JSON data) of a learner that took 12 presentations."""
    with tempfile.TemporaryDirectory() as d:
        core = new_learner(os.path.join(d, 'ckpt.json'))
        for q in range(12):
            core.take(line(q))
        core.close()
        with open(os.path.join(d, 'ckpt.json')) as f:
            return json.load(f), open(os.path.join(d, 'ckpt.journal.jsonl')).read()


SNAPSHOT, JOURNAL = saved_snapshot()
VALUES = st.one_of(
    st.integers(-2**60, 2**60), st.sampled_from([-1, 0, 2**53, 2**53 + 1, -2**53]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e99, -1e99, 1e6, -1e6, 1e300, 5e-324]),
    st.none(), st.booleans(), st.text(max_size=5),
    st.lists(st.integers(-3, 2**53), max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))


@st.composite
def mutated(draw):
    """Return a copy of the snapshot with one value somewhere in it replaced."""
    data = json.loads(json.dumps(SNAPSHOT))
    node, path = data, []
    while True:
        keys = list(node) if isinstance(node, dict) else list(range(len(node)))
        if not keys:
            break
        key = draw(st.sampled_from(keys))
        path.append(key)
        child = node[key]
        if not isinstance(child, (dict, list)) or not child or draw(st.integers(0, 4)) == 0:
            node[key] = draw(VALUES)
            break
        node = child
    return data, path


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_a_crafted_snapshot_is_refused_clearly_or_learns_on(case):
    data, path = case
    with tempfile.TemporaryDirectory() as d:
        ckpt = os.path.join(d, 'ckpt.json')
        with open(ckpt, 'w') as f:
            json.dump(data, f)  # NaN and Infinity as Python writes them
        with open(os.path.join(d, 'ckpt.journal.jsonl'), 'w') as f:
            f.write(JOURNAL)
        try:
            core = new_learner(ckpt)
        except InputError as e:
            assert str(e) and len(str(e)) < 2000, path
            assert str(e).count('(got') <= 2, (path, str(e))  # no error wrapped in another
            return
        try:
            for q in range(12, 22):
                try:
                    core.take(line(q))
                except InputError:
                    pass  # refused clearly, and nothing changed
            core.update(force=True)
            best = core.best()
            assert best is not None, path
            est = core.est
            assert est.presentations >= 1
            assert all(math.isfinite(v) for v in np.ravel(est.r_hat)), path
        finally:
            core.release()


def crafted(change):
    """Return the snapshot with ``change(data)`` applied."""
    data = json.loads(json.dumps(SNAPSHOT))
    change(data)
    return data


def test_the_crafted_snapshots_seen_in_the_wild_are_refused(tmp_path):
    def negative_counts(d):
        d['estimator']['counts'][0][0][0] = -5.0

    def huge_fit(d):
        d['estimator']['rls']['theta'] = [1e99] * len(d['estimator']['rls']['theta'])

    def everything_seen(d):
        d['counts']['refused'] = 2**53
        d['seen'] = {'s#r': [[0, 2**53 - 1]]}
    for change, says in ((negative_counts, 'estimator.counts'),
                         (huge_fit, 'estimator.rls.theta'),
                         (everything_seen, 'checkpoint: seen')):
        ckpt = tmp_path / f'{change.__name__}.json'
        ckpt.write_text(json.dumps(crafted(change)))
        (tmp_path / f'{change.__name__}.journal.jsonl').write_text(JOURNAL)
        try:
            new_learner(ckpt)
        except InputError as e:
            assert str(e).startswith(says), str(e)
        else:
            raise AssertionError(f'{change.__name__} was loaded')
