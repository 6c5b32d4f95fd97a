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


# -- closed on odometry --------------------------------------------------------------

from bumper_mdp.robot.reactions import (  # noqa: E402
    ClosedLoop, ClosedLoopRun, CUT, DONE, ODOMETRY_LOST, OdomSample, TIMEOUT)


class LaggingBase:
    """
    A base that does each command ``delay`` s late and reports odometry every ``period``.

    Its turn rate is ``gain`` times the one commanded (a slipping or slow base): a
    timed turn comes out ``gain`` times the angle, a closed one does not.
    """

    def __init__(self, delay=0.1, period=0.05, gain=1.0):
        self.delay, self.period, self.gain = delay, period, gain
        self.x = self.y = self.theta = 0.0
        self.t = 0.0
        self.queue = []          # (time it takes effect, v, w)
        self.v = self.w = 0.0
        self.last_report = -math.inf

    def command(self, t, v, w):
        self.queue.append((t + self.delay, v, w))

    def advance(self, t_end, h=0.001):
        while self.t < t_end - 1e-12:
            while self.queue and self.queue[0][0] <= self.t:
                _, self.v, w = self.queue.pop(0)
                self.w = self.gain * w
            self.theta += self.w * h
            self.x += self.v * h * math.cos(self.theta)
            self.y += self.v * h * math.sin(self.theta)
            self.t += h

    def report(self):
        """Odometry due now, or None."""
        if self.t - self.last_report >= self.period - 1e-9:
            self.last_report = self.t
            return OdomSample(self.t, self.x, self.y, self.theta, self.v, self.w)
        return None


def drive(base, m, ticks, settings=ClosedLoop()):
    """Run ``m`` closed on ``base``'s odometry at control ``ticks``; return the run."""
    run = ClosedLoopRun(m, ticks[0], base.report(), settings)
    for t in ticks:
        base.advance(t)
        sample = base.report()
        if sample is not None:
            run.observe(sample)
        cmd = run.command(t)
        base.command(t, *(cmd[:2] if cmd else (0.0, 0.0)))
        if cmd is None and run.settled(t):
            break
    return run


def test_a_closed_turn_is_the_angle_on_a_late_slow_base_where_a_timed_one_is_not():
    m = manoeuvre(math.pi / 2, 0.2, 0.5, 2.0)
    ticks = [0.05 * n for n in range(200)]
    for gain in (0.6, 1.0, 1.3):  # a base that turns slower or faster than commanded
        base = LaggingBase(delay=0.1, gain=gain)
        run = drive(base, m, ticks)
        assert run.ended == DONE
        assert base.theta == pytest.approx(math.pi / 2, abs=math.radians(3))
        result = run.result(ticks[-1])
        assert result.measured_turn == pytest.approx(base.theta, abs=math.radians(1))
        assert result.backed_up == pytest.approx(0.1, abs=0.01)
        # timed: the same base turns gain times the angle
        timed = LaggingBase(delay=0.1, gain=gain)
        run = ManoeuvreRun(m, 0.0)
        for t in ticks:
            timed.advance(t)
            cmd = run.command(t)
            timed.command(t, *(cmd[:2] if cmd else (0.0, 0.0)))
        if gain != 1.0:
            assert abs(timed.theta - math.pi / 2) > math.radians(20)


def test_a_turn_of_half_a_circle_is_not_wrapped_and_ticks_that_stall_do_not_cut_it():
    m = manoeuvre(-math.pi, 0.2, 0.5, 2.0)
    ticks = [0.05 * n for n in range(12)] + [1.2 + 0.05 * n for n in range(100)]
    base = LaggingBase(delay=0.05)
    run = drive(base, m, ticks)
    assert run.ended == DONE and base.theta == pytest.approx(-math.pi, abs=math.radians(3))


def test_lost_odometry_ends_the_manoeuvre_and_a_clock_jump_waits_for_it():
    m = manoeuvre(math.pi / 2, 0.2, 0.5, 2.0)
    run = ClosedLoopRun(m, 0.0, OdomSample(0.0, 0.0, 0.0, 0.0))
    assert run.command(0.0)[:2] == (-0.2, 0.0)
    # the clock jumped past the odometry: stand still and wait for it, twice
    assert run.command(0.8)[:2] == (0.0, 0.0) and run.command(0.85)[:2] == (0.0, 0.0)
    run.observe(OdomSample(0.8, -0.1, 0.0, 0.0))  # it came: backed up, on to the turn
    v, w, until = run.command(0.85)
    assert (v, w) == (0.0, 2.0) and until == pytest.approx(0.85 + 0.5)  # capped ahead
    for t in (1.5, 1.55):
        assert run.command(t)[:2] == (0.0, 0.0)
    assert run.command(1.6) is None and run.ended == ODOMETRY_LOST


def test_a_phase_that_cannot_finish_times_out_and_a_cut_is_said():
    m = manoeuvre(math.pi / 2, 0.2, 0.5, 2.0)
    run = ClosedLoopRun(m, 0.0, OdomSample(0.0, 0.0, 0.0, 0.0))
    t = 0.0
    while run.command(t) is not None:  # against a wall: it never moves
        t += 0.05
        run.observe(OdomSample(t, 0.0, 0.0, 0.0))
        assert t < 10.0
    settings = ClosedLoop()
    backup_limit = settings.timeout_factor * 0.5 + settings.timeout_margin
    turn_limit = settings.timeout_factor * math.pi / 4 + settings.timeout_margin
    assert run.ended == TIMEOUT
    assert backup_limit + turn_limit - 0.1 <= t <= backup_limit + turn_limit + 0.15
    run = ClosedLoopRun(m, 0.0, OdomSample(0.0, 0.0, 0.0, 0.0))
    run.cut(0.2)
    assert run.ended == CUT and run.command(0.25) is None


def test_a_lock_stepped_base_turns_in_few_steps_each_ending_at_the_goal():
    """A promise's ``until`` is when the goal is reached at the commanded rate."""
    m = manoeuvre(math.pi / 2, 0.2, 0.5, 2.0)
    run = ClosedLoopRun(m, 0.0, OdomSample(0.0, 0.0, 0.0, 0.0))
    t, x, theta, steps = 0.0, 0.0, 0.0, 0
    while True:
        cmd = run.command(t)
        if cmd is None:
            break
        v, w, until = cmd
        x, theta, t = x + v * (until - t), theta + w * (until - t), until  # exactly
        run.observe(OdomSample(t, x, 0.0, theta, v, w))
        steps += 1
    assert theta == pytest.approx(math.pi / 2) and x == pytest.approx(-0.1)
    assert steps <= 4  # back-up 0.5 s, turn 0.79 s: promises of at most 0.5 s


def test_a_robot_still_coasting_forward_after_the_bump_has_not_backed_up():
    """
    The back-up counted any distance from where it began, forward too.

    A base that still rolls on at cruise speed for a moment after the bump (its own
    latency, a late odometry) ended the back-up at once; the robot never backed up
    (a busy run of the executor's probe: the first command was already the turn).
    """
    m = manoeuvre(-math.pi / 2, 0.2, 0.5, 2.0)  # back up 0.1 m, then turn right
    run = ClosedLoopRun(m, 0.0, OdomSample(0.0, 0.0, 0.0, 0.0, v=0.25))
    assert run.command(0.0)[:2] == (-0.2, 0.0)
    run.observe(OdomSample(0.2, 0.05, 0.0, 0.0, v=0.25))  # 5 cm on, forward
    run.observe(OdomSample(0.4, 0.1, 0.0, 0.0, v=0.0))    # 10 cm on: stopped at last
    assert run.command(0.4)[:2] == (-0.2, 0.0)  # it has not backed up yet
    run.observe(OdomSample(0.9, 0.0, 0.0, 0.0, v=-0.2))  # back where it bumped
    assert run.command(0.9)[:2] == (-0.2, 0.0)
    # 0.1 m behind the bump: backed up (it was the distance from the bump, either way)
    run.observe(OdomSample(1.4, -0.1, 0.0, 0.0, v=0.0))
    assert run.command(1.4)[:2] == (0.0, -2.0)  # on to the turn
