"""bench discovery's own parts: the oracle's candidates, and runs that teach too little."""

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
