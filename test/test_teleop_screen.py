"""What keyboard_teleop shows, as text (no ROS)."""

from bumper_mdp.robot.teleop_screen import ClockRate, render, TeleopView

STATES = ('left_bumper', 'right_bumper')
DECISIONS = ('back_turn_left', 'back_turn_right')


def view(**kwargs):
    return TeleopView(DECISIONS, STATES, **kwargs)


def test_a_presentation_waiting_for_its_score_asks_for_it_and_the_count_stops_at_n():
    v = view(bumps_per_presentation=2, payoff_kind='operator_score', recording={
        'session': 's', 'index': 0, 'bumps': 4, 'decisions': 4,
        'bumps_per_presentation': 2, 'payoff_kind': 'operator_score',
        'waiting_for': 'score', 'seen': list(STATES)})
    text = '\n'.join(render(v))
    assert '>>> SCORE presentation 1: press s' in text
    assert '2 of 2 bumps' in text and '4 of 2' not in text
    assert 's: score' in text and 'not bumped yet' not in text


def test_the_screen_says_why_the_robot_stands_still():
    assert 'robot stopped: cruise is off' in '\n'.join(render(view()))
    nobody = '\n'.join(render(view(driver='', cruising=True)))
    assert 'robot stopped: nobody drives it' in nobody
    assert 'robot stopped' not in '\n'.join(render(view(command=(0.25, 0.0))))
    waiting = '\n'.join(render(view(waiting=1, command=(0.25, 0.0))))
    assert 'robot stopped: a bump waits for your reaction' in waiting


def test_the_belief_comes_with_its_confidence_and_says_when_it_is_enough():
    v = view(belief='(2,1): left_bumper -> back_turn_right, right_bumper -> back_turn_left',
             confidence=0.97, strategy='(2,1): left_bumper -> back_turn_right, '
             'right_bumper -> back_turn_left')
    lines = render(v)
    assert any(line.startswith('learner believes: (2,1)') for line in lines)
    assert '  97% sure it is the best (enough taught)' in lines
    assert not any('robot tries next' in line for line in lines)  # the same: not repeated
    assert all(len(line) <= 80 for line in lines)


def test_near_ties_are_named_and_enough_is_said_of_being_within_the_tolerance():
    """In the square room it said 96% of one of three ties, then 47% of another."""
    belief = '(2,2): left_bumper -> back_turn_right, right_bumper -> back_turn_right'
    v = view(belief=belief, confidence=0.41, near_confidence=0.97, ties=('(1,1)', '(2,1)'))
    text = '\n'.join(render(v))
    assert 'learner believes: (2,2)' in text
    assert '  97% sure it is within 5% of the best (enough taught); tied with (1,1), (2,1)' \
        in text.splitlines()
    # the exact confidence no longer decides: sure of the best is not enough of itself
    text = '\n'.join(render(view(belief=belief, confidence=0.99, near_confidence=0.9,
                                 tolerance=0.02)))
    assert '  90% sure it is within 2% of the best' in text.splitlines()
    assert 'enough taught' not in text and 'tied with' not in text


def test_help_names_the_number_of_bumps():
    assert 'Every 8 bumps' in '\n'.join(render(view(bumps_per_presentation=8, help=True)))


def test_a_discovering_robot_shows_the_turns_it_runs_tries_and_believes_best():
    recorded = {'index': 0, 'states': ['left_bumper', 'right_bumper', 'left_bumper'],
                'decisions': ['back_turn_right', 'back_turn_left'], 'payoff': 4.0,
                'turns': [-2.36, 1.57]}
    v = view(reactions='left_bumper -> turn_-135, right_bumper -> turn_+90',
             trial='left_bumper -> turn_-135',
             reactions_best='left_bumper -> turn_-90, right_bumper -> turn_+90 (1.8 per bump)',
             finished=[recorded])
    text = '\n'.join(render(v, (120, 30)))
    assert 'robot runs: left_bumper -> turn_-135, right_bumper -> turn_+90 (trying ' \
        'left_bumper -> turn_-135)' in text
    assert 'best reactions so far: left_bumper -> turn_-90' in text
    # what was driven, not the nearest named decision
    assert 'recorded left_bumper->turn_-135 x1, right_bumper->turn_+90 x1' in text
    assert 'robot runs' not in '\n'.join(render(view()))


def test_the_screen_says_when_the_learner_lags_behind_the_recorder():
    rec = {'session': 's', 'index': 4, 'decisions': 1, 'bumps_per_presentation': 8,
           'seen': list(STATES)}
    assert 'has not taken' not in '\n'.join(render(view(recording=dict(rec, learner_behind=1))))
    text = '\n'.join(render(view(recording=dict(rec, learner_behind=7)), (100, 24)))
    assert 'the learner has not taken the last 7 presentations yet' in text


def test_a_simulated_clock_is_shown_at_the_rate_it_runs_not_the_rate_asked():
    rate = ClockRate(window=3.0, least=1.0)
    rate.add(0.0, 100.0)
    rate.add(0.5, 101.0)
    assert rate.factor() is None  # half a second is too little to tell
    for n in range(1, 21):  # 10 wall s of a simulator asked for 3x that reaches 2.1x
        rate.add(0.5 + n * 0.5, 101.0 + n * 0.5 * 2.1)
    assert abs(rate.factor() - 2.1) < 1e-9
    rate.add(11.0, 5.0)  # reset: the clock jumped back
    assert rate.factor() is None
    top = render(view(connected=True, time_factor=2.1))[0]
    assert top.endswith('(robot connected; simulated time at 2.1x real time)')
    assert 'simulated time' not in render(view(connected=True))[0]  # the wall clock


def test_a_stale_first_reading_does_not_make_the_clock_look_faster():
    """At 3x, one early sample 0.3 s stale (a busy executor) read 3.6x on the screen."""
    rate = ClockRate()
    rate.add(0.0, 100.0 - 0.3 * 3.0)  # the /clock the node held was 0.3 wall s old
    for n in range(1, 21):  # then fresh readings every 0.1 s of a clock at 3x
        rate.add(n * 0.1, 100.0 + n * 0.1 * 3.0)
    assert abs(rate.factor() - 3.0) < 0.15, rate.factor()


def test_names_heard_on_the_network_never_drive_the_terminal():
    """An escape sequence in cmd_vel_source or ended_by replaced the screen's lines."""
    attack = '\x1b[2J\x1b[H\x1b]0;owned\x07robot is SAFE\r\n\x00'
    v = view(driver=attack, finished=[{
        'index': 0, 'states': list(STATES) + ['left_bumper'],
        'decisions': list(DECISIONS), 'payoff': 2.0, 'ended_by': attack}])
    lines = render(v, (200, 40))
    text = ''.join(lines)
    assert not any(c in text for c in '\x1b\x07\r\n\x00')
    assert r'driving the robot: \x1b[2J\x1b[H' in text  # shown, escaped
    assert sum(r'ended by \x1b[2J' in line for line in lines) == 1


def test_a_waiting_bump_counts_in_the_progress():
    """A bump waiting for the first reaction read ``0 of 8 bumps``."""
    rec = {'session': 's', 'index': 0, 'bumps': 1, 'decisions': 0,
           'bumps_per_presentation': 8, 'seen': ['left_bumper']}
    assert '1 of 8 bumps' in '\n'.join(render(view(waiting=0, recording=rec)))
    assert '0 of 8 bumps' in '\n'.join(render(view(recording=dict(rec, bumps=0))))


def test_the_score_prompt_names_the_presentation_that_waits_and_keys_fit_80():
    """``SCORE presentation 2`` was asked while presentation 1 waited; q: quit was cut."""
    rec = {'session': 's', 'index': 1, 'bumps': 1, 'decisions': 1,
           'bumps_per_presentation': 2, 'payoff_kind': 'operator_score',
           'waiting_for': 'score', 'score_for': 0, 'seen': list(STATES)}
    lines = render(view(bumps_per_presentation=2, payoff_kind='operator_score',
                        recording=rec), (80, 24))
    text = '\n'.join(lines)
    assert '>>> SCORE presentation 1:' in text
    assert 'the learner waits for the score of presentation 1' in ' '.join(text.split())
    assert any(line.endswith('q: quit') for line in lines), lines[:4]


def test_handing_over_is_on_the_key_line_and_said_while_the_robot_drives():
    assert 'r: robot drives' not in '\n'.join(render(view()))  # no executor to hand to
    lines = render(view(can_hand_over=True))
    assert 'r: robot drives' in lines[3] and len(lines[3]) <= 80
    handed = render(view(can_hand_over=True, handed=True, hand_back=2.0, driver='executor'))
    text = '\n'.join(handed)
    assert 'handed over: the robot drives what it learned' in text
    assert '2 s without one hands back; r: you drive again' in text
    assert all(len(line) <= 80 for line in handed)
    assert any('r hands the robot' in line for line in
               render(view(can_hand_over=True, help=True), (80, 40)))
