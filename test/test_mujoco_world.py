"""The MuJoCo world without ROS: a wheeled base that bumps, slips a little and drifts."""

import math

import numpy as np
import pytest

from bumper_mdp.io.resources import config_path
from bumper_mdp.robot.reactions import ClosedLoopRun, manoeuvre, OdomSample
from bumper_mdp.sim.mujoco_world import BaseModel, mjcf, MujocoWorld
from bumper_mdp.sim.room import load_room
from bumper_mdp.sim.worlds import WORLDS

ROOM = load_room(config_path('rooms/l_shaped.yaml'))


def world(seed=1, **base):
    return MujocoWorld(ROOM, np.random.default_rng(seed), base=BaseModel(**base))


def test_the_base_drives_turns_and_its_encoders_tell_where_it_went():
    w = world()
    start = w.truth
    for _ in range(100):  # 2 s forward at 0.25 m/s
        assert w.step(0.25, 0.0, 0.02) is None
    moved = math.hypot(w.truth[0] - start[0], w.truth[1] - start[1])
    assert 0.4 < moved < 0.5  # the ramp up costs a little
    assert w.v == pytest.approx(0.25, abs=0.01) and w.in_contact is False
    odom_start, true_start = w.theta, w.truth[2]
    for _ in range(40):
        w.step(0.0, 2.0, 0.02)
    for _ in range(25):
        w.step(0.0, 0.0, 0.02)
    odom_turn, true_turn = w.theta - odom_start, w.truth[2] - true_start
    # 0.8 s at 2 rad/s: less, as the wheels ramp from cruising to turning and back
    assert 1.2 < odom_turn < 1.6
    assert true_turn == pytest.approx(odom_turn, abs=math.radians(2))  # little slip
    assert (w.x, w.y) == pytest.approx(w.truth[:2], abs=0.02)


def test_a_wall_ahead_fires_the_bumper_on_its_side_once():
    w = world()
    fired = [f for f in (w.step(0.25, 0.0, 0.02) for _ in range(1500)) if f]
    assert fired and fired[0] in ('left_bumper', 'right_bumper')
    assert w.in_contact  # still pushing: pressed, but no new bump
    assert len(fired) == 1


def test_slippery_tyres_show_as_odometry_that_drifts_from_the_truth():
    """With too little grip for the wheel torque, the encoders overstate the turn."""
    w = world(wheel_friction=0.02, max_wheel_torque=1.0, max_acceleration=50.0)
    odom0, true0 = w.theta, w.truth[2]
    for _ in range(40):
        w.step(0.0, 2.0, 0.02)
    assert (w.theta - odom0) - (w.truth[2] - true0) > math.radians(5)


def test_a_closed_loop_reaction_turns_the_angle_in_physics():
    w = world(seed=2)
    for _ in range(25):
        w.step(0.0, 0.0, 0.02)
    t = 0.0
    run = ClosedLoopRun(manoeuvre(-math.pi / 2, 0.2, 0.5, 2.0), t,
                        OdomSample(t, w.x, w.y, w.theta, w.v, w.w))
    true0 = w.truth[2]
    while not run.settled(t):
        cmd = run.command(t)
        w.step(*(cmd[:2] if cmd else (0.0, 0.0)), 0.05)
        t += 0.05
        run.observe(OdomSample(t, w.x, w.y, w.theta, w.v, w.w))
        assert t < 10.0
    assert run.ended == 'done'
    assert run.result(t).measured_turn == pytest.approx(-math.pi / 2, abs=math.radians(3))
    assert w.truth[2] - true0 == pytest.approx(-math.pi / 2, abs=math.radians(4))


def test_the_model_has_a_box_per_wall_and_the_kind_is_registered():
    text = mjcf(ROOM, ROOM.start, BaseModel())
    assert text.count('name="wall') == len(ROOM.segments)
    kind = WORLDS['mujoco']
    assert kind.file_parameter == 'room_file' and kind.scans
    built = kind.build(ROOM, np.random.default_rng(0),
                       __import__('bumper_mdp.sim.worlds', fromlist=['WorldOptions'])
                       .WorldOptions(0.17, (), 1.0))
    assert isinstance(built, MujocoWorld) and built.walls is ROOM.segments
    ranges = built.scan(360, 0.12, 3.5)
    assert ranges.shape == (360,) and np.isfinite(ranges).any()


def test_a_shell_bouncing_off_a_wall_is_one_bump_and_every_reaction_runs_to_its_end():
    # the shell is clear of a wall it hit for up to 0.04 s as it bounces; read as a new
    # bump, that cut 10 of 67 reactions 0.1 s after they began (a turn of ~0: "unclear")
    from bumper_mdp.bench.rooms import Drive
    d = Drive(load_room(config_path('rooms/l_shaped.yaml')), 1, world='mujoco')
    _, state = d.first_bump(60.0)
    reactions = 0
    while state is not None and d.t < 60.0:
        before = d.t
        # (1,2): into the corner, many short legs and many hits
        turn, useful, state = d.react(math.pi / 2 if state == 0 else -math.pi / 2, 60.0)
        reactions += 1
        if d.t < 60.0:
            assert useful > 0.0, f'a reaction {d.t - before:.2f} s after its bump was cut'
            assert abs(abs(turn) - math.pi / 2) < math.radians(10)  # true heading: slip
    assert reactions >= 3
