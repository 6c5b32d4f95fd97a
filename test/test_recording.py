"""Cutting bumps and odometry into presentations, without ROS."""

import math

import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.robot.recording import PresentationCutter

STATES = ('left_bumper', 'right_bumper')
DECISIONS = ('back_turn_left', 'back_turn_right')
ANGLES = [math.pi / 2, -math.pi / 2]


class Drive:
    """A scripted robot: forward legs, bumps, and reactions, as odometry."""

    def __init__(self, cutter):
        self.c, self.t, self.x, self.y, self.yaw = cutter, 0.0, 0.0, 0.0, 0.0

    def sample(self, v, w):
        self.t += 0.1
        self.c.odom(self.t, self.x, self.y, self.yaw, v, w)

    def forward(self, metres, steps=5):
        for _ in range(steps):
            self.x += metres / steps * math.cos(self.yaw)
            self.y += metres / steps * math.sin(self.yaw)
            self.sample(0.3, 0.0)

    def bump(self, state, odom_first=True):
        if odom_first:
            self.sample(0.0, 0.0)
            self.c.bump(state, self.t)
        else:  # the bump overtakes the odometry stamped at the same time
            self.t += 0.1
            self.c.bump(state, self.t)
            self.c.odom(self.t, self.x, self.y, self.yaw, 0.0, 0.0)

    def leg(self, state, metres=1.0, angle=1.5, covered=None):
        """
        React to the last bump, drive on ``metres`` and bump ``state``.

        ``covered``: the area the coverage says just before that bump.
        """
        self.react(angle)
        self.forward(metres)
        if covered is not None:
            self.c.coverage(covered)
        self.bump(state)

    def react(self, angle):
        for _ in range(3):  # back up 0.3 m: not useful path
            self.x -= 0.1 * math.cos(self.yaw)
            self.y -= 0.1 * math.sin(self.yaw)
            self.sample(-0.2, 0.0)
        for _ in range(4):
            self.yaw += angle / 4
            self.sample(0.0, math.copysign(1.0, angle))


def test_bumps_decisions_and_useful_path():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=2)
    d = Drive(c)
    d.forward(1.0)                 # before the first bump: no presentation yet
    d.bump('left_bumper')
    d.react(math.pi / 2)           # back_turn_left
    d.forward(2.0)
    d.bump('right_bumper', odom_first=False)
    d.react(-1.3)                  # nearest: back_turn_right
    d.forward(0.5)
    d.bump('right_bumper')
    d.react(1.7)
    d.forward(4.0)
    assert len(c.finished) == 1
    p = c.finished[0].presentation
    assert p.states == (0, 1, 1) and p.decisions == (0, 1)
    assert p.payoff == pytest.approx(2.5)  # 2.0 + 0.5; back-ups excluded
    d.bump('left_bumper')
    d.react(1.6)
    d.forward(1.0)
    d.bump('left_bumper')
    assert len(c.finished) == 2
    q = c.finished[1].presentation
    assert q.states == (1, 0, 0) and q.decisions == (0, 0)  # shares the boundary bump
    assert q.payoff == pytest.approx(5.0)


def test_with_a_context_a_bump_s_state_is_its_zone_and_its_leg():
    """The leg before a bump is the useful path since the bump before (SHORT_LEG = 2 m)."""
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=3,
                           context='short_leg')
    assert c.states == ('left_bumper|short', 'left_bumper|long',
                        'right_bumper|short', 'right_bumper|long')
    d = Drive(c)
    d.forward(1.0)
    d.bump('left_bumper')          # no bump before it: the leg is unknown, long
    d.react(math.pi / 2)           # its back-up is no leg
    d.forward(2.5)
    d.bump('right_bumper', odom_first=False)   # 2.5 m: long
    d.react(-1.5)
    d.forward(0.5)
    d.bump('right_bumper')         # 0.5 m: short
    d.react(1.5)
    d.forward(1.9)
    d.bump('left_bumper')          # 1.9 m: short
    d.react(1.5)
    d.forward(3.0)
    p = c.finished[0].presentation
    assert p.states == (1, 3, 2, 0) and p.decisions == (0, 1, 0)
    assert p.payoff == pytest.approx(4.9)  # the payoff means what it meant
    with pytest.raises(InputError, match='left_bumper.short'):
        c.bump('left_bumper|short', d.t + 1)  # a bump names its zone
    with pytest.raises(InputError, match='context'):
        PresentationCutter(STATES, DECISIONS, ANGLES, context='later')


def test_presentation_waits_for_odometry_up_to_its_last_bump():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=1)
    d = Drive(c)
    d.bump('left_bumper')
    d.react(1.5)
    d.forward(3.0)
    d.t += 0.1
    c.bump('left_bumper', d.t)   # odometry stamped d.t not here yet
    assert c.finished == []
    c.odom(d.t, d.x, d.y, d.yaw, 0.0, 0.0)
    assert c.finished[0].presentation.payoff == pytest.approx(3.0)


def test_service_mode_and_operator_score():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=0,
                           payoff='operator_score')
    d = Drive(c)
    d.bump('left_bumper')  # not recording yet
    d.react(1.5)
    with pytest.raises(InputError, match='end_presentation'):
        c.end()
    c.start()
    for state in ('left_bumper', 'right_bumper', 'left_bumper'):
        d.forward(1.0)
        d.bump(state)
        d.react(-1.5)
    c.end()
    assert c.finished == []  # waits for the score
    c.score(42.0)
    p = c.finished[0].presentation
    assert p.states == (0, 1, 0) and p.decisions == (1, 1) and p.payoff == 42.0
    with pytest.raises(InputError, match='no presentation is waiting'):
        c.score(1.0)


def test_ending_by_service_while_the_robot_drives_on_ends_at_the_next_bump():
    # the documented service mode: end_presentation after a decided reaction, while the
    # robot cruises, once raised IndexError and killed the recorder
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=0)
    d = Drive(c)
    c.start()
    d.forward(1.0)
    d.bump('left_bumper')
    d.react(1.5)
    d.forward(1.0)                 # decided: back_turn_left; its outcome is not known yet
    assert c.end() is False        # it ends at the next bump
    assert c.finished == []
    d.forward(1.0)
    d.bump('right_bumper')
    d.sample(0.0, 0.0)
    (f,) = c.finished
    assert f.presentation.states == (0, 1) and f.presentation.decisions == (0,)
    assert f.ended_by == 'service' and f.presentation.payoff == pytest.approx(2.0)
    d.react(1.5)
    d.forward(1.0)
    d.bump('left_bumper')
    assert c.current is None and len(c.finished) == 1  # not recording until started
    with pytest.raises(InputError, match='end_presentation'):
        c.end()


def test_coverage_payoff_and_bad_input():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, 1, payoff='coverage')
    d = Drive(c)
    c.coverage(1.0)
    d.bump('left_bumper')
    d.leg('right_bumper', covered=1.75)
    assert c.finished[0].presentation.payoff == pytest.approx(0.75)
    with pytest.raises(InputError, match='bumper.frame_id'):
        c.bump('rear_bumper', 99.0)
    with pytest.raises(InputError, match='payoff'):
        PresentationCutter(STATES, DECISIONS, ANGLES, 1, payoff='fun')


def test_a_presentation_longer_than_the_odometry_history():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=1)
    d = Drive(c)
    d.forward(1.0)
    d.bump('left_bumper')
    d.react(1.5)
    for _ in range(10):            # 10 m in 5,000 samples: more than the history holds
        d.forward(1.0, steps=500)
    d.bump('right_bumper')
    assert c.finished[0].presentation.payoff == pytest.approx(10.0)


def one_decision_then_a_bump(leg):
    """Return a cutter (and its drive) after: left bump, turn right, ``leg`` m, right bump."""
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=5)
    d = Drive(c)
    d.forward(1.0)
    d.bump('left_bumper')
    d.react(-math.pi / 2)
    d.forward(leg)
    d.bump('right_bumper')
    return c, d


def test_a_bump_without_any_reaction_is_no_decision():
    c, d = one_decision_then_a_bump(2.0)
    for _ in range(20):  # nobody reacts (the teleop restarted): the robot sits there
        d.sample(0.0, 0.0)
    d.bump('right_bumper')  # the bump is reported again
    assert len(c.finished) == 1  # odometry up to the unreacted bump is in
    p = c.finished[0]
    # one decision, the one really taken; the unreacted bump is the last state only
    assert p.presentation.decisions == (1,) and p.presentation.states == (0, 1)
    assert p.ended_by == 'bump without reaction'
    assert p.presentation.payoff == pytest.approx(2.0)
    d.react(math.pi / 2)  # the next presentation starts at the repeated bump
    d.forward(1.0)
    d.bump('left_bumper')
    assert c._current.states == [1, 0] and c._current.decisions == [0]


def test_odometry_lost_between_two_bumps_ends_the_presentation_without_a_guess():
    c, d = one_decision_then_a_bump(1.0)  # the reaction to that bump goes unseen:
    c.odom = lambda *sample: None  # a busy recorder: its odometry queue overwritten
    d.react(math.pi / 2)
    d.forward(2.0)
    t_next = d.t + 0.1
    d.t += 0.1
    del c.odom  # odometry flows again; the next bump's message comes after it
    for _ in range(3):
        d.sample(-0.2, 0.0)
    c.bump('left_bumper', t_next)
    # neither 'bump without reaction' nor a decision read off a stale heading
    assert len(c.finished) == 1
    p = c.finished[0]
    assert p.ended_by == 'odometry lost'
    assert p.presentation.states == (0, 1) and p.presentation.decisions == (1,)


def test_an_unreacted_first_bump_is_dropped():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=5)
    d = Drive(c)
    d.forward(1.0)
    d.bump('left_bumper')
    for _ in range(5):
        d.sample(0.0, 0.0)
    d.bump('right_bumper')
    assert c.finished == [] and c._current.states == [1] and c._current.decisions == []


def test_each_decision_is_marked_with_the_source_that_drove_its_reaction():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=3)
    d = Drive(c)
    c.set_source('executor')
    d.bump('left_bumper')
    d.react(math.pi / 2)
    c.set_source('teleop')      # the operator takes over after the reaction started
    d.forward(1.0)
    d.bump('right_bumper')
    d.react(-math.pi / 2)       # the operator's reaction
    d.forward(1.0)
    c.set_source('')            # the operator falls silent a moment: still theirs
    d.bump('left_bumper')
    d.react(math.pi / 2)
    c.set_source('executor')
    d.forward(1.0)
    d.bump('right_bumper')
    d.forward(0.1)
    (done,) = c.finished
    assert done.presentation.decisions == (0, 1, 0)
    assert done.decided_by == ('executor', 'teleop', 'teleop')
    with pytest.raises(InputError, match='cmd_vel_source'):
        c.set_source('x' * 101)


def test_without_a_mux_nothing_is_marked():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=1)
    d = Drive(c)
    d.bump('left_bumper')
    d.react(math.pi / 2)
    d.forward(1.0)
    d.bump('left_bumper')
    d.forward(0.1)
    assert c.finished[0].decided_by is None


def test_a_turn_with_some_forward_speed_does_not_end_the_reaction_early():
    c = PresentationCutter(STATES, DECISIONS, [0.5, 2.5], bumps_per_presentation=1)
    d = Drive(c)
    d.bump('left_bumper')
    for _ in range(3):
        d.x -= 0.1
        d.sample(-0.2, 0.0)
    for n in range(4):  # turning to 2.5 rad, creeping forward in the first step
        d.yaw += 2.5 / 4
        d.sample(0.05 if n == 0 else 0.0, 1.0)
    d.forward(1.0)
    d.bump('left_bumper')
    d.forward(0.1)
    assert c.finished[0].presentation.decisions == (1,)


def test_a_double_bump_is_one_contact_and_no_phantom_decision():
    """A bump reported again before any reaction, its odometry late: not a decision."""
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=3)
    d = Drive(c)
    d.forward(1.0)
    d.bump('left_bumper')
    d.react(-math.pi / 2)
    d.forward(1.0)
    d.bump('right_bumper')
    t_bump = d.t
    # 0.04 s later the same bumper again, before the odometry of that moment arrives
    c.bump('right_bumper', t_bump + 0.04)
    d.t = t_bump + 0.04
    c.odom(d.t, d.x, d.y, d.yaw, 0.0, 0.0)
    d.react(math.pi / 2)  # the person's one reaction to it
    d.forward(1.0)
    d.bump('left_bumper')
    d.react(math.pi / 2)
    d.forward(1.0)
    d.bump('right_bumper')
    (done,) = c.finished
    assert done.presentation.decisions == (1, 0, 0)  # no back_turn_left made up
    assert done.presentation.states == (0, 1, 0, 1) and done.ended_by == 'bumps'
    assert c.repeated_bumps == 1


def test_a_bump_overtaking_its_odometry_waits_for_it_before_it_is_judged():
    """An unreacted bump, the next one before the odometry: 'bump without reaction'."""
    c, d = one_decision_then_a_bump(2.0)
    for _ in range(10):  # nobody reacts (the teleop quit with the bump waiting)
        d.sample(0.0, 0.0)
    d.t += 0.1
    c.bump('right_bumper', d.t)  # the new teleop cruises: the same wall, a new contact
    assert c.finished == []      # not judged before the odometry up to it is in
    c.odom(d.t, d.x, d.y, d.yaw, 0.0, 0.0)
    (done,) = c.finished
    assert done.ended_by == 'bump without reaction'
    assert done.presentation.decisions == (1,) and done.presentation.states == (0, 1)


def test_a_turn_between_two_decisions_is_no_decision_and_says_so():
    c, d = one_decision_then_a_bump(1.5)
    d.react(0.02)  # backed up, then (nearly) no turn: as far from left as from right
    d.forward(1.0)
    (done,) = c.finished
    assert done.ended_by == 'unclear reaction'
    assert done.unclear_turn == pytest.approx(0.02)
    assert done.presentation.decisions == (1,) and done.presentation.states == (0, 1)
    assert c.current is None  # the next bump starts the next presentation
    d.bump('left_bumper')
    d.react(0.4)  # 23 degrees to the left: clear enough
    d.forward(1.0)
    d.bump('left_bumper')
    assert c.current.decisions == [0]


def test_classify_reaction_refuses_only_what_is_between():
    from bumper_mdp.robot.reactions import classify_reaction
    assert classify_reaction(0.0, ANGLES) is None
    assert classify_reaction(math.radians(8), ANGLES) is None
    assert classify_reaction(math.radians(10), ANGLES) == 0
    assert classify_reaction(math.radians(-120), ANGLES) == 1
    assert classify_reaction(math.pi, ANGLES) is None  # turned around: neither
    assert classify_reaction(1.0, [0.5]) == 0
    assert classify_reaction(2.0, [math.pi / 2, -math.pi / 2, math.pi]) == 0
