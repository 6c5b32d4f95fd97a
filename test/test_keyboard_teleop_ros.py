"""keyboard_teleop in a pseudo-terminal, and without one (as under a launcher)."""

import math
import os
import signal
import subprocess
import termios
import time

from geometry_msgs.msg import Twist
import pytest
from std_msgs.msg import Float64, Header

from bumper_mdp.nodes.common import EVENTS_QOS
from conftest import ROOT
from bumper_mdp.processes import node_executable as executable
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros


def test_without_a_terminal_it_says_so_and_exits_cleanly():
    proc = subprocess.run([executable('keyboard_teleop')], stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=30, cwd=ROOT)
    assert proc.returncode == 1
    assert 'needs a terminal' in proc.stderr
    assert 'Traceback' not in proc.stderr + proc.stdout


def test_drive_react_score_and_restore_the_terminal(ros_node):
    cmds, scores = [], []
    ros_node.create_subscription(Twist, '/kb/cmd_vel', lambda m: cmds.append(
        (time.monotonic(), m.linear.x, m.angular.z)), 50)
    ros_node.create_subscription(Float64, '/kb/operator_score',
                                 lambda m: scores.append(m.data), 10)
    bump = ros_node.create_publisher(Header, '/kb/bumper', EVENTS_QOS)
    master, slave = os.openpty()
    before = termios.tcgetattr(slave)
    proc = subprocess.Popen([executable('keyboard_teleop'), '--ros-args', '-r', '__ns:=/kb',
                             '-p', 'backup_duration:=0.3', '-p', 'turn_rate:=4.0'],
                            stdin=slave, stdout=slave, stderr=slave, cwd=ROOT,
                            start_new_session=True)
    screen = b''

    def read_screen():
        nonlocal screen
        import select
        while select.select([master], [], [], 0)[0]:
            screen += os.read(master, 4096)
        return screen.decode(errors='replace')
    try:
        assert spin_until(ros_node, lambda: '1: back_turn_left' in read_screen(), 20)
        assert '2: back_turn_right' in read_screen()  # the key map
        assert termios.tcgetattr(slave)[3] & termios.ICANON == 0  # cbreak while running
        os.write(master, b'i')
        assert spin_until(ros_node, lambda: cmds and cmds[-1][1] > 0.2, 10)
        bump.publish(Header(frame_id='right_bumper'))
        assert spin_until(ros_node, lambda: 'bump: right_bumper' in read_screen(), 10)
        spin_for(ros_node, 0.2)
        assert cmds[-1][1:] == (0.0, 0.0)  # holds still, waiting for the person
        t0 = time.monotonic()
        os.write(master, b'2')
        spin_for(ros_node, 1.2)
        reaction = [c for c in cmds if c[0] >= t0]
        while reaction and reaction[0][1:] == (0.0, 0.0):  # held still until the key
            reaction.pop(0)
        assert reaction[0][1] < 0.0  # backs up
        turn = sum(w * (t2 - t1) for (t1, _, w), (t2, _, _) in zip(reaction, reaction[1:]))
        assert turn == pytest.approx(-math.pi / 2, abs=0.35)
        os.write(master, b's42.5\r')
        assert spin_until(ros_node, lambda: scores == [42.5], 10)
    finally:  # no assert here: it would hide the first failure
        os.killpg(proc.pid, signal.SIGINT)
        code = proc.wait(10)
    assert code == 0
    after = termios.tcgetattr(slave)
    assert after == before  # the terminal is restored
    os.close(master)
    os.close(slave)


def test_the_screen_shows_what_the_learner_thinks(ros_node):
    from std_msgs.msg import Int32MultiArray
    from bumper_mdp.nodes.common import LATCHED_QOS, strategy_msg
    conf = ros_node.create_publisher(Float64, '/kbl/confidence', LATCHED_QOS)
    hint = ros_node.create_publisher(Int32MultiArray, '/kbl/next_demonstration', LATCHED_QOS)
    conf.publish(Float64(data=0.83))
    hint.publish(strategy_msg((1, 0)))
    master, slave = os.openpty()
    proc = subprocess.Popen([executable('keyboard_teleop'), '--ros-args', '-r', '__ns:=/kbl'],
                            stdin=slave, stdout=slave, stderr=slave, cwd=ROOT,
                            start_new_session=True)
    screen = b''

    def read_screen():
        nonlocal screen
        import select
        while select.select([master], [], [], 0)[0]:
            screen += os.read(master, 4096)
        return screen.decode(errors='replace')
    try:
        ok = spin_until(ros_node, lambda: 'learner: 83% sure' in read_screen() and
                        'teach next (2,1): left_bumper -> back_turn_right' in read_screen(),
                        20)
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        code = proc.wait(10)
        os.close(master)
        os.close(slave)
    assert ok, screen.decode(errors='replace')
    assert code == 0
