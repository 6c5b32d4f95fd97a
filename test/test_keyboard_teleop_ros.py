"""keyboard_teleop in a pseudo-terminal, alone and against real nodes over DDS."""

import json
import math
import os
import select
import signal
import subprocess
import termios
import time

from geometry_msgs.msg import Twist
import pytest
from std_msgs.msg import Float64, Header, Int32MultiArray

from bumper_mdp.nodes.common import EVENTS_QOS, LATCHED_QOS, strategy_msg
from bumper_mdp.processes import node_executable as executable
from bumper_mdp.teleop_screen import CLEAR
from conftest import ROOT, TABLE1
from ros_harness import spin_for, spin_until, wait_subscribed

pytestmark = pytest.mark.ros


class Terminal:
    """keyboard_teleop on a pseudo-terminal: type keys, read the screen."""

    def __init__(self, *ros_args):
        self.master, self.slave = os.openpty()
        self.before = termios.tcgetattr(self.slave)
        self.proc = subprocess.Popen([executable('keyboard_teleop'), '--ros-args'] +
                                     list(ros_args), stdin=self.slave, stdout=self.slave,
                                     stderr=self.slave, cwd=ROOT, start_new_session=True)
        self.raw = b''

    def read(self):
        while select.select([self.master], [], [], 0)[0]:
            self.raw += os.read(self.master, 65536)
        return self.raw.decode(errors='replace')

    def screen(self):
        """Return the screen as last drawn."""
        return self.read().rsplit(CLEAR, 1)[-1]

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
    cmds, scores = [], []
    ros_node.create_subscription(Twist, '/kb/cmd_vel', lambda m: cmds.append(
        (time.monotonic(), m.linear.x, m.angular.z)), 50)
    ros_node.create_subscription(Float64, '/kb/operator_score',
                                 lambda m: scores.append(m.data), 10)
    bump = ros_node.create_publisher(Header, '/kb/bumper', EVENTS_QOS)
    term = Terminal('-r', '__ns:=/kb', '-p', 'backup_duration:=0.3', '-p', 'turn_rate:=4.0',
                    '-p', 'payoff:=operator_score')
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
        bump.publish(Header(frame_id='right_bumper'))
        assert spin_until(ros_node, lambda: '>>> BUMP right_bumper' in term.screen(), 10)
        spin_for(ros_node, 0.2)
        assert cmds[-1][1:] == (0.0, 0.0)  # holds still, waiting for the person
        term.type(b'i')  # a driving key while the bump waits: said, not remembered
        assert spin_until(ros_node, lambda: 'a bump waits' in term.screen(), 5)
        t0 = time.monotonic()
        term.type(b'2')
        spin_for(ros_node, 1.2)
        reaction = [c for c in cmds if c[0] >= t0]
        while reaction and reaction[0][1:] == (0.0, 0.0):  # held still until the key
            reaction.pop(0)
        assert reaction[0][1] < 0.0  # backs up
        turn = sum(w * (t2 - t1) for (t1, _, w), (t2, _, _) in zip(reaction, reaction[1:]))
        assert turn == pytest.approx(-math.pi / 2, abs=0.35)
        assert cmds[-1][1:] == (0.0, 0.0)  # and then nothing: the 'i' was not kept
        assert 'reaction: right_bumper -> back_turn_right' in term.screen()
        term.type(b's43\x7f2.5\r')  # Backspace takes back the typo
        assert spin_until(ros_node, lambda: scores == [42.5], 10), term.screen()
        term.type(b's9\x1b')  # Esc cancels
        assert spin_until(ros_node, lambda: 'score cancelled' in term.screen(), 5)
        term.type(b's7')  # a bump while typing: the prompt gives way, the digit reacts
        assert spin_until(ros_node, lambda: 'score: 7_' in term.screen(), 5)
        bump.publish(Header(frame_id='left_bumper'))
        assert spin_until(ros_node, lambda: 'score cancelled: a bump waits' in
                          term.screen(), 10)
        term.type(b'1')
        assert spin_until(ros_node, lambda: 'reacting: left_bumper -> back_turn_left' in
                          term.screen(), 5)
        spin_for(ros_node, 1.2)
        term.type(b'q')
        deadline = time.monotonic() + 10
        while term.proc.poll() is None and time.monotonic() < deadline:
            spin_for(ros_node, 0.1)
    finally:
        code, after = term.stop()
    assert code == 0 and scores == [42.5]
    assert after == term.before  # the terminal is restored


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
            term.type(key)
            keys.append(key)
            assert spin_until(ros_node, lambda: '>>> BUMP' not in term.screen(), 10)
        assert spin_until(ros_node, lambda: 'presentation 1: 2 bumps' in term.screen(), 30), \
            term.screen()
        assert spin_until(ros_node, lambda: '% sure' in term.screen(), 20), term.screen()
        screen = term.screen()
    finally:
        code, _ = term.stop()
    assert code == 0
    recorded = json.loads((tmp_path / 'kb.jsonl').read_text().splitlines()[0])
    assert recorded['decisions'] == ['back_turn_left', 'back_turn_right']  # the keys
    for state, decision in zip(recorded['states'], recorded['decisions']):
        assert f'{state}->{decision}' in screen  # the screen shows what was recorded
    assert 'presentation in progress' in screen and 'learner:' in screen


def test_the_screen_shows_what_the_learner_thinks(ros_node):
    conf = ros_node.create_publisher(Float64, '/kbl/confidence', LATCHED_QOS)
    hint = ros_node.create_publisher(Int32MultiArray, '/kbl/next_demonstration', LATCHED_QOS)
    strategy = ros_node.create_publisher(Int32MultiArray, '/kbl/strategy', LATCHED_QOS)
    conf.publish(Float64(data=0.83))
    hint.publish(strategy_msg((1, 0)))
    strategy.publish(strategy_msg((0, 1)))
    term = Terminal('-r', '__ns:=/kbl')
    try:
        # three latched topics, each in its own time: wait for all of them
        ok = spin_until(ros_node, lambda: '83% sure' in term.screen() and
                        'teach next: (2,1): left_bumper -> back_turn_right' in term.screen()
                        and 'learner: (1,2)' in term.screen(), 20)
        screen = term.screen()
    finally:
        code, _ = term.stop()
    assert ok, screen
    assert 'learner: (1,2): left_bumper -> back_turn_left' in screen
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
        before = headings[-1]
        term.type(b'1')  # back up 0.5 s and turn left by pi/2 at 2 rad/s, in sim time
        assert spin_until(ros_node, lambda: 'reacting' in term.screen(), 5)
        spin_for(ros_node, 4.0)  # 1.3 s of sim time take 2.6 s of wall time
    finally:
        code, _ = term.stop()
    turned = math.atan2(math.sin(headings[-1] - before), math.cos(headings[-1] - before))
    assert turned == pytest.approx(math.pi / 2, abs=0.2)
    assert code == 0
