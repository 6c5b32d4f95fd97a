"""Reactions without ROS: their manoeuvres, running one on a clock, classifying a turn."""

import math

import numpy as np
import pytest

from bumper_mdp.robot.reactions import classify_turn, manoeuvre, ManoeuvreRun
from conftest import held_turn


def test_reaction_manoeuvre_and_classification():
    m = manoeuvre(math.pi / 2, 0.2, 0.5, 2.0)
    assert m.command_at(0.1) == (-0.2, 0.0)
    assert m.command_at(0.6) == (0.0, 2.0)
    assert m.duration == pytest.approx(0.5 + math.pi / 4)
    assert m.command_at(m.duration + 0.01) is None
    angles = [math.pi / 2, -math.pi / 2]
    assert classify_turn(1.2, angles) == 0 and classify_turn(-0.4, angles) == 1
    assert classify_turn(3.0, [2.5, -2.5]) == 0 and classify_turn(-3.1, [2.5, -2.5]) == 1


def commanded_turn(run, ticks):
    """Return the turn a base makes of the run's commands at ``ticks``, and them."""
    cmds = [(t, run.command(t)) for t in ticks]
    return held_turn([(t, *c[:2]) if c else (t, 0.0, 0.0) for t, c in cmds]), cmds


def test_a_run_on_time_follows_the_manoeuvre_and_promises_each_segments_end():
    m = manoeuvre(math.pi / 2, 0.2, 0.5, 2.0)
    run = ManoeuvreRun(m, 100.0)
    ticks = 0.05 * np.arange(26)  # 20 Hz, on time: the turn starts on a tick
    for t in ticks:
        v, w, until = run.command(100.0 + t)
        assert (v, w) == m.command_at(t)  # on time, it is the schedule
        assert until == pytest.approx(100.0 + (0.5 if t < 0.5 else m.duration))
    assert run.command(100.0 + 1.3) is None  # 16 ticks of turn: 91.7 degrees
    assert run.command(200.0) is None  # and stays done


def test_a_late_tick_lengthens_the_backup_but_leaves_the_turn_whole():
    m = manoeuvre(math.pi / 2, 0.2, 0.5, 4.0)  # the turn: 0.39 s
    # 20 Hz ticks, but the machine stalls 0.4 s just before the back-up ends
    ticks = [0.05 * n for n in range(10)] + [0.85 + 0.05 * n for n in range(20)]
    turn, cmds = commanded_turn(ManoeuvreRun(m, 0.0), ticks)
    # on the fixed schedule only 0.04 s of the turn would be left at 0.85 s
    assert m.command_at(0.85) == (0.0, 4.0) and 0.5 + math.pi / 8 - 0.85 < 0.05
    assert turn == pytest.approx(math.pi / 2, abs=0.05 * 4.0)
    assert turn >= math.pi / 2 - 1e-9  # never short
    assert [c[:2] for _, c in cmds[:10]] == [(-0.2, 0.0)] * 10
    assert cmds[10][1][:2] == (0.0, 4.0) and cmds[10][1][2] == pytest.approx(0.85 + math.pi / 8)


def test_a_segment_of_no_time_is_skipped_and_every_segment_runs():
    m = manoeuvre(-math.pi / 2, 0.2, 0.0, 2.0)  # no back-up
    run = ManoeuvreRun(m, 5.0)
    v, w, until = run.command(5.0)
    assert (v, w) == (0.0, -2.0) and until == pytest.approx(5.0 + math.pi / 4)
    # a tick so late that the whole manoeuvre should be over still turns, for its time
    m = manoeuvre(math.pi, 0.2, 0.5, 2.0)
    run = ManoeuvreRun(m, 0.0)
    assert run.command(0.0)[:2] == (-0.2, 0.0)
    assert run.command(10.0)[:2] == (0.0, 2.0)
    assert run.command(10.0 + math.pi / 2 - 0.01)[:2] == (0.0, 2.0)
    assert run.command(10.0 + math.pi / 2) is None
