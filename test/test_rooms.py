"""The benchmarks' room driving (``bench.rooms.Drive``): reactions in whole control ticks."""

import math

from bumper_mdp.bench.rooms import Drive, drive, DT
from bumper_mdp.io.resources import config_path
from bumper_mdp.robot.reactions import DEFAULT_MANOEUVRE
from bumper_mdp.sim.room import load_room


def test_a_reaction_takes_the_same_whole_ticks_however_long_the_run():
    # summed float time once made 40% of the 90 degree turns one tick short (85.9 deg)
    room = load_room(config_path('rooms/l_shaped.yaml'))
    d = Drive(room, 1)
    d.first_bump()
    turns = {round(d.react(math.pi / 2)[0], 9) for _ in range(40)}
    ticks = math.ceil((math.pi / 2) / DEFAULT_MANOEUVRE.turn_rate / DT)  # 16
    assert turns == {round(ticks * DEFAULT_MANOEUVRE.turn_rate * DT, 9)}
    assert d.t == d.ticks * DT


def test_a_pure_strategy_run_counts_its_bumps_and_useful_path():
    room = load_room(config_path('rooms/square.yaml'))
    per_bump, area, bumps = drive(room, (0, 0), 1, 60.0)
    assert bumps >= 3 and 0.5 < per_bump < 5.0 and area > 0.0
    assert drive(room, (0, 0), 1, 60.0) == (per_bump, area, bumps)  # seeded: the same
