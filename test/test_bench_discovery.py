"""bench discovery's own parts: the oracle's candidates, short teaching, the chain check."""

import math

import numpy as np

from bumper_mdp.bench import discovery as bench
from bumper_mdp.io.resources import config_dir
from bumper_mdp.robot.discovery import ReactionSpace
from bumper_mdp.sim.room import load_room


def test_the_oracle_only_tries_strategies_the_robot_can_be_told_to_run():
    """Mirroring +180 once gave the right bumper -180, a turn outside the space."""
    space = ReactionSpace.from_range(math.radians(45), math.pi, math.radians(15))
    mirrored = bench.mirror_symmetric(space)
    assert len(mirrored) == len(space) == 19
    assert all(a in space.angles and b in space.angles for a, b in mirrored)
    assert (math.pi, math.pi) in mirrored and (math.pi / 2, -math.pi / 2) in mirrored


def test_a_state_never_bumped_while_taught_gets_more_teaching():
    """One taught bump cannot show both bumpers: the operator goes on, nothing crashes."""
    room = load_room(config_dir() / 'rooms' / 'square.yaml')
    space = ReactionSpace.from_range(math.radians(45), math.pi, math.radians(45))
    per, incumbent, _ = bench.run(room, 1, space, 0.2, presentations=6, bumps=1, teach=1)
    assert len(per) == 6 and np.all(np.isfinite(per))
    assert incumbent is not None  # both bumpers were bumped in the end


def test_the_chain_check_drives_the_models_own_optimum_and_ranks_the_oracle():
    """The check's strategy is a member of the space; a rank is among all strategies."""
    path = config_dir() / 'rooms' / 'square.yaml'
    space = ReactionSpace.from_range(math.radians(90), math.pi, math.radians(90))
    c = bench.chain_check(map_pool(), path, space, (math.pi, math.pi), seeds=[1],
                          data_seeds=[1], data_presentations=4, drive=short_runs)
    assert all(a in space.angles for a in c.chosen)
    assert c.strategies == len(space) ** 2 == 9 and 1 <= c.rank <= c.strategies
    assert c.steps == 4 * bench.BUMPS and c.real > 0.0
    assert 0.0 < c.model < 100.0 and 0.0 < c.oracle_model < 100.0  # metres per step


def map_pool():
    """Return a stand-in for a multiprocessing pool that maps in this process."""
    class Pool:
        def map(self, f, jobs):
            return list(map(f, jobs))
    return Pool()


def short_runs(job):
    """Drive a fixed strategy as ``fixed_runs`` does, one bump per presentation."""
    path, angles, seed = job
    return bench.run(load_room(path), seed, None, 0.0, fixed=angles,
                     presentations=bench.LATE + 10, bumps=1)[0]


def test_a_fleet_feeds_one_learner_and_each_robot_drives_its_own_room():
    room = load_room(config_dir() / 'rooms' / 'square.yaml')
    space = ReactionSpace.from_range(math.radians(90), math.pi, math.radians(90))
    out = bench.fleet_run(room, 1, space, 0.2, robots=2, presentations=5, bumps=2, teach=1,
                          context='short_leg')
    assert out.shape == (2, 5) and np.all(np.isfinite(out)) and np.all(out >= 0)
    assert not np.array_equal(out[0], out[1])  # two starts, two paths


def test_a_context_row_drives_discovery_over_the_context_and_checks_its_chain():
    path = config_dir() / 'rooms' / 'square.yaml'
    space = ReactionSpace.from_range(math.radians(90), math.pi, math.radians(90))

    def learn(job):
        path, space, share, seed, oracle, context = job
        assert context == 'short_leg'
        per, _, _ = bench.run(load_room(path), seed, space, share, presentations=bench.LATE + 10,
                              bumps=1, context=context)
        return per, None, None

    def drive(job):
        path, angles, seed, context = job
        assert len(angles) == 4  # a turn per state of the context
        return bench.run(load_room(path), seed, None, 0.0, fixed=angles, context=context,
                         presentations=bench.LATE + 10, bumps=1)[0]
    r = bench.context_row(map_pool(), path, space, [2], [1], 'short_leg', (math.pi, math.pi),
                          data_seeds=[1], data_presentations=3, drive=drive, learn=learn)
    assert r.steps == 3 * bench.BUMPS and len(r.per_seed) == 1 and r.robot > 0
    assert r.pick.count('|') == 4 and r.real > 0 and r.model > 0


def test_choosing_the_context_scores_every_kind_on_the_same_observed_steps():
    from bumper_mdp.mdp.context import CONTEXT_KINDS
    path = config_dir() / 'rooms' / 'square.yaml'
    space = ReactionSpace.from_range(math.radians(90), math.pi, math.radians(90))
    scores = bench.choose_context(map_pool(), path, space, data_seeds=[1], data_presentations=3)
    assert sorted(s.context for s in scores) == sorted(CONTEXT_KINDS)
    assert {s.steps for s in scores} == {3 * bench.BUMPS}  # one set of steps for all
    assert [s.total for s in scores] == sorted((s.total for s in scores), reverse=True)
