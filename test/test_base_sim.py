"""base_sim in-process (no DDS): how its world keeps pace with the wall clock."""

import time

import pytest

from bumper_mdp.nodes.base_sim import BaseSim
from bumper_mdp.sim.pacing import MAX_CATCH_UP


def stepped(make_node, late, **params):
    """
    Build base_sim, let its timer come ``late`` s late once; return what it did.

    ``(sim, sim time before, distance moved, extra)``: ``extra`` is how much later
    still the step ran (s of wall time; a busy machine can stall the test itself).
    """
    sim = make_node(BaseSim, **params)
    sim.odom_pub.publish = lambda msg: None
    before = sim.sim_time if sim.sim_time is not None else 0.0
    x0 = sim.world.x
    sim.cmd, sim.cmd_time = (0.25, 0.0), sim.now().nanoseconds * 1e-9
    sim.world.command(0.25, 0.0)
    sim.settings.cmd_vel_timeout = 0.0  # the command never goes stale here
    now = time.monotonic()
    sim._wall_start = sim._pace_until = now - late  # as if the timer call came that late
    sim.step()
    return sim, before, abs(sim.world.x - x0), time.monotonic() - now


def test_on_the_system_clock_a_late_timer_is_made_up_for(make_node):
    """Teaching at real time once gave 15.8 Hz odometry of 20: the world fell behind."""
    sim, _, moved, extra = stepped(make_node, 0.5)
    dt = sim.settings.time_step
    assert sim._steps == pytest.approx(0.5 / dt, abs=1 + extra / dt)  # 25 of 0.02 s
    assert moved == pytest.approx(0.25 * 0.5, rel=0.1, abs=0.25 * extra)


def test_a_physics_world_keeps_its_pace_on_sim_time_and_a_kinematic_one_slows(make_node):
    sim, before, _, extra = stepped(make_node, 0.3, world='mujoco', publish_clock=True,
                                    real_time_factor=2.0)
    dt = sim.settings.time_step
    assert sim.sim_time - before == pytest.approx(0.6, abs=dt + 2.0 * extra)  # 2x 0.3 s
    sim, before, _, _ = stepped(make_node, 0.3, world='room', publish_clock=True,
                                real_time_factor=2.0)
    assert sim.sim_time - before == pytest.approx(dt)  # one step: it slows instead


def test_far_behind_it_skips_and_counts_what_it_skipped(make_node):
    """Behind by 3 s, it makes up 1 s (MAX_CATCH_UP) and skips the other 2."""
    sim, _, _, extra = stepped(make_node, MAX_CATCH_UP + 2.0)
    dt = sim.settings.time_step
    assert sim._steps - sim._skipped == int(MAX_CATCH_UP / dt)
    assert sim._skipped * dt == pytest.approx(2.0, abs=dt + extra)


def test_a_command_from_before_the_clock_jumped_back_has_expired(make_node):
    # on an external /clock that jumped back 20 s, base_sim drove on for 25 s (1.19 m)
    sim = make_node(BaseSim)
    sim.odom_pub.publish = lambda msg: None
    now = sim.now().nanoseconds * 1e-9
    sim.cmd, sim.cmd_time = (0.25, 0.0), now + 20.0  # taken 20 s "later" than now
    x0 = sim.world.x
    sim.advance(now)
    assert sim.world.x == x0  # expired: it stands
    sim.cmd_time = now
    sim.advance(now + sim.settings.time_step)
    assert sim.world.x > x0   # a fresh one drives


def test_the_bumper_switch_debounces_a_bounce_and_repeats_a_held_push():
    from bumper_mdp.sim.bumper_switch import BumperSwitch
    s = BumperSwitch()

    def step(t, fired=None, touching=True, pushing=False, debounce=0.3, repeat=2.0):
        e = s.step(t, fired, touching, pushing, debounce, repeat)
        return None if e is None else (e.zone, e.repeated)
    assert step(1.0, 'left_bumper') == ('left_bumper', False) and s.bumps == 1
    assert step(1.1, touching=False) is None  # released
    assert step(1.2, 'left_bumper') is None and s.bumps == 1  # within the debounce: a bounce
    assert step(2.0, pushing=True) is None  # pushed on, 1 s after its last event
    assert step(3.0, pushing=True) == ('left_bumper', True)  # 2 s: said again
    assert step(3.5, pushing=True, repeat=0.0) is None  # repeat 0: never again
    assert step(3.6, touching=False) is None
    assert step(4.0, 'right_bumper') == ('right_bumper', False) and s.bumps == 2
    assert step(4.1, touching=False) is None
    assert step(4.2, 'left_bumper', debounce=0.0) == ('left_bumper', False)  # 0: every one


def test_a_promise_holds_only_for_its_own_twist_while_nothing_can_cut_it_short():
    from bumper_mdp.sim.pacing import MAX_HORIZON, Promise, promised_until, steps_due
    p = Promise(5 * 10**9, 0.25, 0.0)
    assert promised_until(p, (0.25, 0.0), 10**9, False, False) == 5 * 10**9
    assert promised_until(p, (0.25, 0.1), 10**9, False, False) is None  # another twist
    assert promised_until(None, (0.25, 0.0), 10**9, False, False) is None
    assert promised_until(p, (0.25, 0.0), 10**9, False, True) is None  # the scan is read
    assert promised_until(p, (0.25, 0.0), 10**9, True, False) is None  # against a wall
    back = Promise(5 * 10**9, -0.2, 0.0)  # backing away from it is promised
    assert promised_until(back, (-0.2, 0.0), 10**9, True, False) == 5 * 10**9
    assert promised_until(p, (0.25, 0.0), 6 * 10**9, False, False) is None  # ended
    far = Promise(10**12, 0.25, 0.0)
    assert promised_until(far, (0.25, 0.0), 0, False, False) == int(MAX_HORIZON * 1e9)
    assert steps_due(0.5, 1.0, 0.02, 0) == (25, 0)
    assert steps_due(0.5, 1.0, 0.02, 25) == (0, 0) and steps_due(0.5, 1.0, 0.02, 30) == (0, 0)
    assert steps_due(3.0, 1.0, 0.02, 0) == (int(MAX_CATCH_UP / 0.02), 100)
