"""What keyboard_teleop shows, as text (no ROS)."""

from bumper_mdp.teleop_screen import render, TeleopView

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
    assert any(line.startswith('learner believes (97% sure, enough taught): (2,1)')
               for line in lines)
    assert not any('robot tries next' in line for line in lines)  # the same: not repeated
    assert all(len(line) <= 80 for line in lines)


def test_help_names_the_number_of_bumps():
    assert 'Every 8 bumps' in '\n'.join(render(view(bumps_per_presentation=8, help=True)))
