"""keyboard_teleop in a pseudo-terminal, alone and against real nodes over DDS."""

import json
import math
import os
import select
import signal
import subprocess
import termios
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, TwistStamped
import pytest
from std_msgs.msg import Float64, Header, Int32MultiArray, String
from std_srvs.srv import Trigger

from bumper_mdp.app.processes import node_executable as executable
from bumper_mdp.app.teach import node_parameters, TeachSettings
from bumper_mdp.nodes.common import EVENTS_QOS, LATCHED_QOS, PRESENTATIONS_QOS
from bumper_mdp.nodes.messages import (
    diagnostic_array, stamp_s, strategies_msg, strategy_msg)
from bumper_mdp.robot.teleop_screen import CLEAR
from conftest import held_turn, ROOT, TABLE1
from ros_harness import spin_for, spin_until, wait_subscribed

pytestmark = pytest.mark.ros


def set_size(fd, cols, rows):
    """Give a terminal a size, as a window does (the program hears SIGWINCH)."""
    import fcntl
    import struct
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack('HHHH', rows, cols, 0, 0))


class Terminal:
    """keyboard_teleop on a pseudo-terminal: type keys, read the screen."""

    def __init__(self, *ros_args, size=(80, 24), cmd=None, cwd=ROOT):
        self.master, self.slave = os.openpty()
        set_size(self.slave, *size)
        self.before = termios.tcgetattr(self.slave)
        line = cmd or [executable('keyboard_teleop'), '--ros-args'] + list(ros_args)
        self.proc = subprocess.Popen(line, stdin=self.slave, stdout=self.slave,
                                     stderr=self.slave, cwd=cwd, start_new_session=True)
        self.raw = b''

    def pull(self):
        """Take what it printed since (0.5 s at most: one that never stops cannot hang us)."""
        end = time.monotonic() + 0.5
        while time.monotonic() < end and select.select([self.master], [], [], 0)[0]:
            self.raw += os.read(self.master, 65536)

    def read(self):
        """Return all it printed so far."""
        self.pull()
        return self.raw.decode(errors='replace')

    def screen(self):
        """Return the screen as last drawn (only that decoded: tests ask often)."""
        self.pull()
        return self.raw.rpartition(CLEAR.encode())[2].decode(errors='replace')

    def lines(self):
        """Return the screen's lines as last drawn (without the carriage returns)."""
        return [line.rstrip('\r') for line in self.screen().split('\n')]

    def type(self, keys):
        os.write(self.master, keys)

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
        code = self.proc.wait(10)
        after = termios.tcgetattr(self.slave)
        os.close(self.master)
        os.close(self.slave)
        return code, after


def test_without_a_terminal_it_says_so_and_exits_cleanly():
    proc = subprocess.run([executable('keyboard_teleop')], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=30, cwd=ROOT)
    assert proc.returncode == 1
    assert 'needs a terminal' in proc.stderr
    assert 'Traceback' not in proc.stderr + proc.stdout


def test_drive_react_score_and_quit_with_q(ros_node):
    cmds, scores = [], []  # (when it was sent, by the sender's clock, linear, angular)
    ros_node.create_subscription(TwistStamped, '/kb/cmd_vel', lambda m: cmds.append(
        (stamp_s(m.header.stamp), m.twist.linear.x, m.twist.angular.z)), 50)
    ros_node.create_subscription(Float64, '/kb/operator_score',
                                 lambda m: scores.append(m.data), 10)
    bump = ros_node.create_publisher(Header, '/kb/bumper', EVENTS_QOS)
    # no odometry here: timed reactions, so that the keys and the screen are tested
    term = Terminal('-r', '__ns:=/kb', '-p', 'backup_duration:=0.3', '-p', 'turn_rate:=4.0',
                    '-p', 'payoff:=operator_score', '-p', 'enable_stamped_cmd_vel:=true',
                    '-p', 'reaction_control:=timed')
    try:
        assert spin_until(ros_node, lambda: '1: back_turn_left' in term.screen(), 20)
        screen = term.screen()
        assert '2: back_turn_right' in screen and 's: score' in screen  # the key map
        assert 'NO ODOMETRY' in screen  # nothing publishes odom here
        assert termios.tcgetattr(term.slave)[3] & termios.ICANON == 0  # cbreak
        term.type(b'x')
        assert spin_until(ros_node, lambda: "unknown key 'x'" in term.screen(), 5)
        term.type(b'i')
        assert spin_until(ros_node, lambda: cmds and cmds[-1][1] > 0.2, 10)
        term.type(b'\x1b[B')  # the Down arrow: back
        assert spin_until(ros_node, lambda: cmds and cmds[-1][1] < -0.2, 10), term.screen()
        term.type(b'\x1b[A')  # Up: forward again
        assert spin_until(ros_node, lambda: cmds and cmds[-1][1] > 0.2, 10), term.screen()
        assert 'unknown key' not in term.screen()
        term.type(b'1')  # no bump yet: said, and gone once a bump comes
        assert spin_until(ros_node, lambda: 'no bump to react to' in term.screen(), 5)
        bump.publish(Header(frame_id='right_bumper'))
        assert spin_until(ros_node, lambda: '>>> BUMP right_bumper' in term.screen(), 10)
        assert 'no bump to react to' not in term.screen()
        assert 'robot stopped: a bump waits for your reaction' in term.screen()
        spin_for(ros_node, 0.2)
        assert cmds[-1][1:] == (0.0, 0.0)  # holds still, waiting for the person
        term.type(b'i')  # a driving key while the bump waits: said, not remembered
        assert spin_until(ros_node, lambda: 'a bump waits' in term.screen(), 5)
        spin_for(ros_node, 0.3)
        t0 = time.time()  # the node's clock is the system clock
        term.type(b'2')
        spin_for(ros_node, 1.2)
        reaction = [c for c in cmds if c[0] >= t0]
        while reaction and reaction[0][1:] == (0.0, 0.0):  # held still until the key
            reaction.pop(0)
        assert reaction[0][1] < 0.0  # backs up
        turn = held_turn(reaction)  # each command held until the next one was sent
        # a right turn of about 90 degrees: timed, its size on the command stamps is as
        # late as the timer (-2.73 rad once, on a busy fresh-clone run); the turns
        # closed on odometry are measured on the pose in the tests with a robot
        assert -math.pi < turn < -0.8, turn
        assert cmds[-1][1:] == (0.0, 0.0)  # and then nothing: the 'i' was not kept
        assert 'reaction: right_bumper -> back_turn_right' in term.screen()
        term.type(b's43\x7f2.5\r')  # Backspace takes back the typo
        assert spin_until(ros_node, lambda: scores == [42.5], 10), term.screen()
        term.type(b's9\x1b')  # Esc cancels
        assert spin_until(ros_node, lambda: 'score cancelled' in term.screen(), 5)
        term.type(b's7')  # a bump while typing: the score is finished, then the reaction
        assert spin_until(ros_node, lambda: 'score: 7_' in term.screen(), 5)
        bump.publish(Header(frame_id='left_bumper'))
        assert spin_until(ros_node, lambda: 'a bump waits: finish the score' in
                          term.screen(), 10)
        term.type(b'5\r')  # a digit typed as the bump came is the score's, not a reaction
        assert spin_until(ros_node, lambda: scores == [42.5, 75.0], 10), term.screen()
        spin_for(ros_node, 0.3)  # a person sees the bump, then reacts
        term.type(b'1')
        assert spin_until(ros_node, lambda: 'reacting: left_bumper -> back_turn_left' in
                          term.screen(), 5)
        spin_for(ros_node, 1.2)
        term.type(b'q')
        deadline = time.monotonic() + 10
        while term.proc.poll() is None and time.monotonic() < deadline:
            spin_for(ros_node, 0.1)
        out = term.read()
    finally:
        code, after = term.stop()
    assert code == 0 and scores == [42.5, 75.0]
    assert after == term.before  # the terminal is restored
    # what comes after the screen starts on a line of its own (it was glued to the last)
    assert '\n[keyboard_teleop] stopped cleanly' in out.replace('\r', ''), out[-300:]


def test_quitting_with_a_score_owed_asks_once_more(ros_node):
    """With operator_score a presentation without its score is lost: q said nothing."""
    rec = ros_node.create_publisher(String, '/kq/recording', LATCHED_QOS)
    owed = {'session': 's', 'index': 3, 'bumps': 1, 'decisions': 0, 'scored': 0,
            'bumps_per_presentation': 2, 'payoff_kind': 'operator_score',
            'waiting_for': 'score', 'score_for': 2, 'seen': []}
    rec.publish(String(data=json.dumps(owed)))
    term = Terminal('-r', '__ns:=/kq', '-p', 'payoff:=operator_score')
    try:
        assert spin_until(ros_node, lambda: '>>> SCORE presentation 3' in term.screen(), 20)
        term.type(b'q')
        assert spin_until(ros_node, lambda: 'presentation 3 waits for its score (s); q again '
                          'quits without it (lost)' in term.screen(), 5), term.screen()
        spin_for(ros_node, 0.5)
        assert term.proc.poll() is None  # still there
        term.type(b'x')  # another key: the next q asks again
        term.type(b'q')
        spin_for(ros_node, 0.5)
        assert term.proc.poll() is None
        # unfinished and unscored: e has the recorder end it, so it can be scored
        ended = []

        def end(request, response):
            ended.append(True)
            response.success, response.message = True, 'presentation ended'
            return response
        ros_node.create_service(Trigger, '/kq/teleop_recorder/end_presentation', end)
        rec.publish(String(data=json.dumps(dict(owed, waiting_for=None, score_for=None,
                                                decisions=2, scored=1))))
        assert spin_until(ros_node, lambda: '>>> SCORE' not in term.screen(), 10)
        term.type(b'q')
        assert spin_until(ros_node, lambda: 'presentation 4 is unfinished: e ends it to score '
                          'it; q again quits' in term.screen(), 5), term.screen()
        term.type(b'e')
        assert spin_until(ros_node, lambda: ended and 'presentation ended' in term.screen(),
                          10), term.screen()
        # every reaction of the one in progress scored: kept by their sum, nothing asked
        rec.publish(String(data=json.dumps(dict(owed, waiting_for=None, score_for=None,
                                                decisions=2, scored=2))))
        spin_for(ros_node, 0.5)
        term.type(b'q')
        assert spin_until(ros_node, lambda: term.proc.poll() is not None, 10), term.screen()
    finally:
        code, _ = term.stop()
    assert code == 0


def test_the_screen_agrees_with_the_recording(ros_node, nodes, tmp_path):
    """Against base_sim, the recorder and the learner; 'j' then '1' once disagreed."""
    common = {'use_sim_time': True, 'model_file': str(TABLE1), 'bumps_per_presentation': 2}
    nodes('base_sim', {'world': 'markov', 'publish_clock': True, 'real_time_factor': 4.0,
                       'model_file': str(TABLE1), 'seed': 3}, remaps={'__ns': '/kbr'})
    nodes('teleop_recorder', dict(common, session_dir=str(tmp_path), session_name='kb'),
          remaps={'__ns': '/kbr'})
    nodes('learner', {'model_file': str(TABLE1)}, remaps={'__ns': '/kbr'})
    term = Terminal('-r', '__ns:=/kbr', '-p', 'use_sim_time:=true', '-p',
                    f'model_file:={TABLE1}', '-p', 'bumps_per_presentation:=2')
    keys = []
    try:
        assert spin_until(ros_node, lambda: 'robot connected' in term.screen(), 30)
        # a recorder that joins after the first bump records nothing from it, and the
        # screen's presentation then ends before the recording's (CI, under load: the
        # recorder's log said nothing after it started; the JSONL was empty)
        assert wait_subscribed(ros_node, {
            '/kbr/bumper': ['teleop_recorder', 'keyboard_teleop'],
            '/kbr/odom': ['teleop_recorder'], '/kbr/cmd_vel': ['teleop_recorder'],
            '/kbr/presentations': ['learner', 'keyboard_teleop']})
        term.type(b'c')  # cruise until the first bump
        for key in (b'1', b'2'):
            assert spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 30), \
                term.screen()
            if key == b'1':
                term.type(b'j')  # a driving key while the bump waits: ignored
                assert spin_until(ros_node, lambda: 'a bump waits' in term.screen(), 5)
                assert 'cruise on' in term.screen()  # and cruise stays on
            spin_for(ros_node, 0.3)  # a person sees the bump, then reacts
            term.type(key)
            keys.append(key)
            assert spin_until(ros_node, lambda: '>>> BUMP' not in term.screen(), 10)
        assert spin_until(ros_node, lambda: 'presentation 1: 2 bumps' in term.screen(), 30), \
            term.screen()
        assert spin_until(ros_node, lambda: '% of the best' in term.screen(), 20), \
            term.screen()
        # the recorder's own count of the next one (its first bump is the closing one,
        # counted while it waits for its reaction)
        assert spin_until(ros_node, lambda: 'presentation 2 in progress: 1 of 2 bumps' in
                          term.screen(), 20), term.screen()
        screen = term.screen()
    finally:
        code, _ = term.stop()
    assert code == 0
    recorded = json.loads((tmp_path / 'kb.jsonl').read_text().splitlines()[0])
    assert recorded['decisions'] == ['back_turn_left', 'back_turn_right']  # the keys
    for state, decision in zip(recorded['states'], recorded['decisions']):
        assert f'{state}->{decision}' in screen  # the screen shows what was recorded
    assert '% of the best' in screen


def test_the_screen_shows_what_the_learner_believes_and_what_it_will_try(ros_node):
    """
    The belief (best_strategy) with its confidence, its ties; what the executor runs apart.

    From the executor's active_strategy: the learner's strategy, shown once where no
    executor runs (teach), said the robot would try what nothing drives. How sure it
    is: of being within the learner's tolerance (near_confidence, the tolerance from
    /diagnostics), and the ties from near_optimal.
    """
    conf = ros_node.create_publisher(Float64, '/kbl/confidence', LATCHED_QOS)
    near = ros_node.create_publisher(Float64, '/kbl/near_confidence', LATCHED_QOS)
    ties = ros_node.create_publisher(Int32MultiArray, '/kbl/near_optimal', LATCHED_QOS)
    hint = ros_node.create_publisher(Int32MultiArray, '/kbl/next_demonstration', LATCHED_QOS)
    best = ros_node.create_publisher(Int32MultiArray, '/kbl/best_strategy', LATCHED_QOS)
    learner_strategy = ros_node.create_publisher(Int32MultiArray, '/kbl/strategy',
                                                 LATCHED_QOS)
    active = ros_node.create_publisher(Int32MultiArray, '/kbl/active_strategy', LATCHED_QOS)
    diag = ros_node.create_publisher(DiagnosticArray, '/diagnostics', 10)
    conf.publish(Float64(data=0.83))
    hint.publish(strategy_msg((1, 0)))
    best.publish(strategy_msg((0, 1)))
    learner_strategy.publish(strategy_msg((1, 0)))  # no executor runs it: not shown
    active.publish(strategy_msg((1, 1)))  # Thompson sampling explores (2,2)
    term = Terminal('-r', '__ns:=/kbl')
    try:
        # four latched topics, each in its own time: wait for all of them
        ok = spin_until(ros_node, lambda: '83% sure it is the best' in term.screen() and
                        'teach next: (2,1): left_bumper -> back_turn_right' in term.screen()
                        and 'robot tries next: (2,2)' in term.screen(), 20)
        screen = term.screen()
        assert ok, screen
        assert 'learner believes: (1,2): left_bumper -> back_turn_left' in screen
        near.publish(Float64(data=0.96))
        ties.publish(strategies_msg([(0, 1), (0, 0), (1, 1)], 2))

        def learner_says_tolerance():
            diag.publish(diagnostic_array('/kbl/learner: inverse problem', True, 'ok',
                                          {'tolerance': 0.1}, ros_node.get_clock().now()
                                          .to_msg()))
            return 'within 10% of the best' in term.screen()
        ok = spin_until(ros_node, learner_says_tolerance, 20)
        screen = term.screen()
    finally:
        code, _ = term.stop()
    assert ok, screen
    assert '  96% sure it is within 10% of the best (enough taught); tied with (1,1), (2,2)' \
        in screen
    assert 'robot tries next: (2,1)' not in screen
    assert 's: score' not in screen  # the default payoff is no score
    assert code == 0


def test_turns_come_out_right_when_the_simulation_is_slower_than_real_time(ros_node, nodes):
    """On wall time a 90 degree turn came out as 48 at half speed; on sim time it is 90."""
    from nav_msgs.msg import Odometry
    headings = []

    def on_odom(msg):
        q = msg.pose.pose.orientation
        headings.append(math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z))
    ros_node.create_subscription(Odometry, '/kbs/odom', on_odom, 10)
    nodes('base_sim', {'world': 'markov', 'publish_clock': True, 'real_time_factor': 0.5,
                       'model_file': str(TABLE1)}, remaps={'__ns': '/kbs'})
    term = Terminal('-r', '__ns:=/kbs', '-p', 'use_sim_time:=true', '-p',
                    f'model_file:={TABLE1}')
    try:
        assert spin_until(ros_node, lambda: 'robot connected' in term.screen(), 30)
        term.type(b'c')
        assert spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 40), term.screen()
        spin_for(ros_node, 0.3)  # a person sees the bump, then reacts
        before = headings[-1]
        term.type(b'1')  # back up 0.5 s and turn left by pi/2 at 2 rad/s, in sim time
        assert spin_until(ros_node, lambda: 'reacting' in term.screen(), 5)
        spin_for(ros_node, 4.0)  # 1.3 s of sim time take 2.6 s of wall time
    finally:
        code, _ = term.stop()
    turned = math.atan2(math.sin(headings[-1] - before), math.cos(headings[-1] - before))
    assert turned == pytest.approx(math.pi / 2, abs=0.2)
    assert code == 0


def test_a_digit_typed_as_the_bump_arrives_reacts_to_nothing(ros_node):
    cmds = []
    ros_node.create_subscription(Twist, '/kbe/cmd_vel', lambda m: cmds.append(
        (m.linear.x, m.angular.z)), 50)
    bump = ros_node.create_publisher(Header, '/kbe/bumper', EVENTS_QOS)
    term = Terminal('-r', '__ns:=/kbe', '-p', 'reaction_control:=timed')  # no odometry here
    try:
        assert spin_until(ros_node, lambda: 'keys:' in term.screen(), 20)
        assert wait_subscribed(ros_node, {'/kbe/bumper': ['keyboard_teleop']},
                               publishers=[bump])
        bump.publish(Header(frame_id='left_bumper'))
        term.type(b'2')  # pressed at the same moment: the screen had not shown the bump
        assert spin_until(ros_node, lambda: '>>> BUMP left_bumper' in term.screen(), 10), \
            term.screen()
        spin_for(ros_node, 0.5)
        # the 2 ran nothing: read as the bump was drawn, it says it came with the bump;
        # read before the bump arrived (DDS late on a busy machine), it found none
        screen = term.screen()
        assert '>>> BUMP left_bumper' in screen and 'reacting' not in screen, screen
        assert all(c == (0.0, 0.0) for c in cmds[-5:])  # and nothing was run
        term.type(b'1')  # now seen: it counts
        assert spin_until(ros_node, lambda: 'reacting: left_bumper -> back_turn_left' in
                          term.screen(), 5), term.screen()
    finally:
        code, _ = term.stop()
    assert code == 0


def test_the_screen_fits_80x24_and_follows_a_resize(ros_node):
    """Four long presentations once took ~27 lines and wrapped mid-word."""
    pres = ros_node.create_publisher(String, '/kbf/presentations', PRESENTATIONS_QOS)
    rec = ros_node.create_publisher(String, '/kbf/recording', LATCHED_QOS)
    term = Terminal('-r', '__ns:=/kbf', '-p', 'bumps_per_presentation:=30')
    states = ['left_bumper', 'right_bumper'] * 15 + ['left_bumper']
    decisions = ['back_turn_left', 'back_turn_right', 'back_turn_right'] * 10
    try:
        assert spin_until(ros_node, lambda: 'keys:' in term.screen(), 20)
        assert wait_subscribed(ros_node, {'/kbf/presentations': ['keyboard_teleop'],
                                          '/kbf/recording': ['keyboard_teleop']},
                               publishers=[pres, rec])
        for n in range(4):
            pres.publish(String(data=json.dumps({
                'states': states, 'decisions': decisions, 'payoff': 61.5 + n,
                'session': 's', 'index': n, 't_end': 10.0 * n, 'ended_by': 'bumps'})))
        rec.publish(String(data=json.dumps({
            'session': 's', 'index': 4, 'bumps': 12, 'decisions': 11,
            'bumps_per_presentation': 30, 'payoff_kind': 'useful_path', 'waiting_for': None,
            'seen': ['left_bumper']})))
        assert spin_until(ros_node, lambda: 'presentation 4: 30 bumps' in term.screen() and
                          'presentation 5 in progress: 11 of 30' in term.screen(), 10), \
            term.screen()
        lines = term.lines()
        assert len(lines) <= 24 and max(map(len, lines)) <= 80, lines
        assert lines[0].startswith('bumper_mdp keyboard teleop')  # the title stays
        assert any('1: back_turn_left' in line for line in lines)  # and the key map
        assert 'not bumped yet: right_bumper' in term.screen()
        for line in lines:  # wrapped between words, never inside a name
            for word in line.split():
                assert word.strip(',;').rstrip('>') in ' '.join(lines)
        set_size(term.slave, 60, 20)
        assert spin_until(ros_node, lambda: max(map(len, term.lines())) <= 60, 10), \
            term.screen()
        lines = term.lines()
        assert len(lines) <= 20 and lines[0].startswith('bumper_mdp keyboard teleop')
        assert 'presentation 4: 30 bumps' in term.screen()  # the newest kept
    finally:
        code, _ = term.stop()
    assert code == 0


@pytest.fixture
def busy_loops(request):
    """
    Burn a core each in two processes for the test's length (a busy, shared machine).

    A fixture, so they end however the test does: stopped in the test's own cleanup,
    a failure before it left them running through every later test. Each also ends by
    itself after pytest.ini's test timeout, should the worker be ended by it.
    """
    import sys
    timeout = float(request.config.getini('timeout'))
    burn = f'import time\nend = time.monotonic() + {timeout}\nwhile time.monotonic() < end: pass'
    quiet = {'stdin': subprocess.DEVNULL, 'stdout': subprocess.DEVNULL,
             'stderr': subprocess.DEVNULL}  # holds none of the run's pipes open
    loops = [subprocess.Popen([sys.executable, '-c', burn], **quiet) for _ in range(2)]
    yield loops
    for loop in loops:
        loop.kill()
        loop.wait()


def test_teaching_by_hand_on_a_busy_machine_records_what_was_taught(ros_node, nodes,
                                                                    tmp_path, busy_loops):
    """
    A person at keyboard_teleop, through the mux, with two busy loops beside it.

    Once 14% of the recorded decisions were never made (double bumps taken for
    back_turn_left); quitting with a bump waiting made one more; a restarted teleop
    showed 0 bumps while the recorder held half a presentation.
    """
    ns = '/kbh'
    names = {'model_file': '', 'bumps_per_presentation': 3}
    # as bumper-mdp teach --speed 3 runs it: lock-stepped on simulated time (free-running
    # at 3x, a starved teleop's late cruise re-presses the bumper after its 83 ms of wall
    # debounce, a bump nobody reacted to, as a robot's would)
    nodes('base_sim', dict(node_parameters(TeachSettings(speed=3.0), 'hand')['base_sim'],
                           seed=1, bumps_per_presentation=3), remaps={'__ns': ns})
    nodes('cmd_vel_mux', {'use_sim_time': True},
          remaps={'__ns': ns, 'cmd_vel_out': 'cmd_vel'})
    nodes('teleop_recorder', dict(names, use_sim_time=True, session_dir=str(tmp_path),
                                  session_name='hand'), remaps={'__ns': ns})
    nodes('learner', {'checkpoint': ''}, remaps={'__ns': ns})
    teleop_args = ('-r', f'__ns:={ns}', '-r', 'cmd_vel:=teleop_cmd_vel', '-p',
                   'use_sim_time:=true', '-p', 'bumps_per_presentation:=3')
    pressed = []
    term = Terminal(*teleop_args)
    try:
        assert spin_until(ros_node, lambda: 'robot connected' in term.screen(), 60)
        assert wait_subscribed(ros_node, {
            f'{ns}/bumper': ['teleop_recorder', 'keyboard_teleop'],
            f'{ns}/odom': ['teleop_recorder'], f'{ns}/teleop_cmd_vel': ['cmd_vel_mux'],
            f'{ns}/cmd_vel': ['base_sim', 'teleop_recorder'],
            f'{ns}/presentations': ['learner', 'keyboard_teleop']}, 60)
        term.type(b'c')
        deadline = time.monotonic() + 150
        while len(pressed) < 8 and time.monotonic() < deadline:
            if spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 5):
                spin_for(ros_node, 0.4)  # a person sees the bump, then reacts
                key = b'12'[len(pressed) % 3 == 2]  # 1, 1, 2, 1, 1, 2, ...
                term.type(bytes([key]))
                pressed.append(key)
                if len(pressed) % 2 == 0:
                    # the person steers while the robot reacts: it once made the turn
                    # another one than chosen (9 of 9 recorded wrong)
                    spin_for(ros_node, 0.2)
                    term.type(b'\x1b[C' if key == b'1' else b'\x1b[D')
                assert spin_until(ros_node, lambda: '>>> BUMP' not in term.screen(), 10)
        assert len(pressed) == 8, term.screen()
        assert spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 60)
        # quit with this bump waiting (it counts): nobody reacts to it
        assert spin_until(ros_node, lambda: 'presentation 3 in progress: 3 of 3' in
                          term.screen(), 30), term.screen()
    finally:
        code, _ = term.stop()
    assert code == 0
    term = Terminal(*teleop_args)  # the person comes back
    try:
        # the recorder's count, not the teleop's: half a presentation is still held
        assert spin_until(ros_node, lambda: 'presentation 3 in progress: 2 of 3' in
                          term.screen(), 60), term.screen()
        term.type(b'c')  # cruise on: the robot pushes against the same wall again
        assert spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 60), term.screen()
        assert spin_until(ros_node, lambda: 'ended by bump without reaction' in
                          ' '.join(term.screen().split()), 30), term.screen()
    finally:
        term.stop()
    lines = [json.loads(x) for x in (tmp_path / 'hand.jsonl').read_text().splitlines()]
    recorded = [d for p in lines for d in p['decisions']]
    taught = ['back_turn_left' if k == ord('1') else 'back_turn_right' for k in pressed]
    assert recorded == taught, (recorded, taught)  # every decision made, none other
    assert [p['ended_by'] for p in lines] == ['bumps', 'bumps', 'bump without reaction']
    assert all(p['decided_by'] == ['teleop'] * len(p['decisions']) for p in lines)


def test_bumper_mdp_teach_runs_a_session_in_one_terminal(ros_node, tmp_path):
    """What a person in the venv types: one command, keys, q; every node stops."""
    import shutil
    cmd = [shutil.which('bumper-mdp'), 'teach', '--speed', '3', '--bumps', '2',
           '--session', 'mine']
    term = Terminal(cmd=cmd, cwd=tmp_path)
    pressed = 0
    try:
        assert spin_until(ros_node, lambda: 'robot connected' in term.screen(), 60), \
            term.screen()
        # behind the mux: said once the mux's latched cmd_vel_source has come too
        assert spin_until(ros_node, lambda: 'driving the robot: teleop' in term.screen(), 10), \
            term.screen()
        # lock-stepped at --speed 3: the screen says how fast the simulated time does run
        # (slower while six nodes start on two cores), never faster than asked
        factors = []

        def rate_shown():
            screen = term.screen()
            if 'simulated time at ' in screen:
                factors.append(float(screen.split('simulated time at ')[1].split('x')[0]))
            return bool(factors) and factors[-1] > 0.5
        assert spin_until(ros_node, rate_shown, 20), term.screen()
        assert max(factors) < 3.3, (factors, term.screen())
        term.type(b'c')
        deadline = time.monotonic() + 90
        while pressed < 3 and time.monotonic() < deadline:
            if spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 5):
                spin_for(ros_node, 0.3)
                term.type(b'2')
                pressed += 1
                assert spin_until(ros_node, lambda: '>>> BUMP' not in term.screen(), 10)
        assert spin_until(ros_node, lambda: 'presentation 1: 2 bumps' in term.screen(), 60)
        assert spin_until(ros_node, lambda: '% of the best' in term.screen(), 30), \
            term.screen()
        # hand the robot to what it learned: the executor drives presentation 2 on
        for _ in range(20):  # refused while the third reaction runs: press again
            term.type(b'r')
            if spin_until(ros_node, lambda: 'handed over' in term.screen(), 3):
                break
            assert 'react first' in term.screen(), term.screen()
        assert spin_until(ros_node, lambda: 'driving the robot: executor' in term.screen(),
                          20), term.screen()
        assert 'handed over' in term.screen()
        assert spin_until(ros_node, lambda: 'presentation 2: 2 bumps' in term.screen(), 60), \
            term.screen()
        assert '>>> BUMP' not in term.screen()  # the executor's bumps are its own
        term.type(b'c')  # a driving key takes over
        assert spin_until(ros_node, lambda: 'driving the robot: teleop' in term.screen(), 20), \
            term.screen()
        # a bump while the person drives is theirs; Ctrl-C at a bump that waits in the
        # middle of a presentation, once the person reacted to one (the terminal signals
        # teach and its teleop, one process group: it exited 130 without a summary,
        # where the help says q quits as Ctrl-C does)
        taken = 0
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            assert spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 60), \
                term.screen()
            # the bump is drawn before the recorder's count of it comes: both, settled
            # (nothing bumps while a bump waits), or it was the closing bump
            spin_for(ros_node, 0.5)
            if taken and 'in progress: 2 of 2' in term.screen():
                break
            term.type(b'1')
            taken += 1
            assert spin_until(ros_node, lambda: '>>> BUMP' not in term.screen(), 10)
        os.killpg(term.proc.pid, signal.SIGINT)
        assert spin_until(ros_node, lambda: term.proc.poll() is not None, 60)
        out = term.read()
    finally:
        term.stop()
    assert term.proc.returncode == 0, out[-2000:]
    assert 'teaching ended' in out and 'presentations: the learner believes' in out
    lines = [json.loads(x) for x in
             (tmp_path / 'sessions' / 'mine.jsonl').read_text().splitlines()]
    assert lines[0]['decisions'] == ['back_turn_right', 'back_turn_right']
    assert lines[0]['decided_by'] == ['teleop', 'teleop']  # the disabled executor: never
    # the third key's reaction, then the executor's own once handed over
    assert lines[1]['decisions'][0] == 'back_turn_right'
    assert lines[1]['decided_by'] == ['teleop', 'executor'] and lines[1]['ended_by'] == 'bumps'
    # taken over: the person's reaction is theirs, after the executor's
    by = [(b, d) for p in lines[1:] for b, d in zip(p['decided_by'], p['decisions'])]
    executor = [n for n, (b, _) in enumerate(by) if b == 'executor']
    assert executor and executor == list(range(1, executor[-1] + 1)), by  # one stretch
    assert by[executor[-1] + 1:] == [('teleop', 'back_turn_left')] * taken, by
    # what was done before the quit is kept as what it is (it was dropped unsaid)
    # (written as the recorder stops; the summary learns it, and so does the session's
    # learner when the session goes on: the recorder publishes its file again)
    assert lines[-1]['ended_by'] == 'quit' and lines[-1]['decided_by'][-1] == 'teleop'
    assert (tmp_path / 'sessions' / 'mine.learner.journal.jsonl').exists()
    recorder_log = ''.join(p.read_text() for p in
                           (tmp_path / 'sessions' / 'mine.logs').glob('teleop_recorder*'))
    assert 'written, not published' in recorder_log  # the quit presentation, said
    assert 'Failed to publish log message' not in recorder_log, recorder_log[-1000:]
    left = subprocess.run(['pgrep', '-f', "session_name:='mine'"], capture_output=True,
                          timeout=10)
    assert left.stdout == b''  # no node outlives the session


def test_a_teleop_that_cannot_start_says_why_and_exits_2(ros_node):
    """It said why, and exited 0: a script took it for a session that ran."""
    term = Terminal('-p', 'release_after:=-1.0')
    try:
        assert spin_until(ros_node, lambda: term.proc.poll() is not None, 30), term.read()
        out = term.read()
    finally:
        term.stop()
    assert term.proc.returncode == 2, out
    assert 'release_after' in out and 'Traceback' not in out


def test_teach_names_a_node_that_failed_and_exits_non_zero(ros_node, tmp_path):
    """base_sim exited 2 on --seed -1, the teleop ran on, and teach reported exit 0."""
    import shutil
    term = Terminal(cmd=[shutil.which('bumper-mdp'), 'teach', '--seed', '-1', '--session',
                         'failed'], cwd=tmp_path)
    try:
        assert spin_until(ros_node, lambda: term.proc.poll() is not None, 60), term.read()
        out = term.read()
    finally:
        term.stop()
    assert term.proc.returncode not in (0, None), out[-2000:]
    assert 'bumper-mdp teach: error: base_sim exited with code 2' in out, out[-2000:]
    assert 'seed' in out.split('base_sim exited')[1]


def test_teaching_in_physics_at_real_time_on_a_busy_machine_does_what_the_keys_say(
        ros_node, tmp_path, busy_loops):
    """
    ``teach --world mujoco``: a robot's stand-in that never waits, two busy loops beside.

    Every recorded decision is the key pressed, and every turn, closed on the wheel
    odometry, is within 15 degrees of its angle (timed turns came out 50-92 degrees).
    """
    import shutil
    from std_msgs.msg import Float64MultiArray
    from bumper_mdp.nodes.messages import reaction_result_from_msg
    results = []
    ros_node.create_subscription(Float64MultiArray, '/reaction_result',
                                 lambda m: results.append(reaction_result_from_msg(m)),
                                 EVENTS_QOS)
    cmd = [shutil.which('bumper-mdp'), 'teach', '--world', 'mujoco', '--bumps', '3',
           '--session', 'phys']
    term = Terminal(cmd=cmd, cwd=tmp_path)
    pressed = []
    try:
        assert spin_until(ros_node, lambda: 'robot connected' in term.screen(), 60), \
            term.screen()
        assert 'simulated time' not in term.screen()  # the wall clock: nothing to say
        term.type(b'c')
        deadline = time.monotonic() + 120
        while len(pressed) < 3 and time.monotonic() < deadline:
            if spin_until(ros_node, lambda: '>>> BUMP' in term.screen(), 5):
                spin_for(ros_node, 0.4)
                key = b'12'[len(pressed) % 2]
                term.type(bytes([key]))
                pressed.append(key)
                assert spin_until(ros_node, lambda: '>>> BUMP' not in term.screen(), 10)
        assert len(pressed) == 3, term.screen()
        assert spin_until(ros_node, lambda: 'presentation 1: 3 bumps' in term.screen(), 60), \
            term.screen()
        assert spin_until(ros_node, lambda: len(results) >= 3, 10), results
        term.type(b'q')
        assert spin_until(ros_node, lambda: term.proc.poll() is not None, 60)
    finally:
        term.stop()
    taught = ['back_turn_left' if k == ord('1') else 'back_turn_right' for k in pressed]
    lines = [json.loads(x) for x in
             (tmp_path / 'sessions' / 'phys.jsonl').read_text().splitlines()]
    assert [d for p in lines for d in p['decisions']] == taught
    assert [k for _, k, _ in results[:3]] == [0 if k == ord('1') else 1 for k in pressed]
    for _, k, r in results[:3]:
        assert r.ended == 'done', r
        assert abs(math.degrees(r.commanded_turn)) == pytest.approx(90.0)
        # (15: two busy loops and the other test worker on two cores once made 11.6;
        # timed, turns came out up to 40 off)
        assert abs(math.degrees(r.turn_error)) < 15.0, r
