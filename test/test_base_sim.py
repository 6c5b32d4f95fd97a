"""base_sim in-process (no DDS): how its world keeps pace with the wall clock."""

import pytest

from bumper_mdp.nodes.base_sim import BaseSim, MAX_CATCH_UP


def stepped(make_node, late, **params):
    """Build base_sim, let its timer come ``late`` s late once; return the steps run."""
    sim = make_node(BaseSim, **params)
    sim.odom_pub.publish = lambda msg: None
    before = sim.sim_time if sim.sim_time is not None else 0.0
    x0 = sim.world.x
    sim._wall_start -= late  # as if the timer call came that late
    sim._pace_until -= late
    sim.cmd, sim.cmd_time = (0.25, 0.0), sim.now().nanoseconds * 1e-9
    sim.world.command(0.25, 0.0)
    sim.settings.cmd_vel_timeout = 0.0  # the command never goes stale here
    sim.step()
    return sim, before, abs(sim.world.x - x0)


def test_on_the_system_clock_a_late_timer_is_made_up_for(make_node):
    """Teaching at real time once gave 15.8 Hz odometry of 20: the world fell behind."""
    sim, _, moved = stepped(make_node, 0.5)
    assert sim._steps == pytest.approx(0.5 / sim.settings.time_step, abs=1)  # 25 of 0.02 s
    assert moved == pytest.approx(0.25 * 0.5, rel=0.1)


def test_a_physics_world_keeps_its_pace_on_sim_time_and_a_kinematic_one_slows(make_node):
    sim, before, _ = stepped(make_node, 0.3, world='mujoco', publish_clock=True,
                             real_time_factor=2.0)
    dt = sim.settings.time_step
    assert sim.sim_time - before == pytest.approx(0.6, abs=dt)  # 2x the 0.3 s late
    sim, before, _ = stepped(make_node, 0.3, world='room', publish_clock=True,
                             real_time_factor=2.0)
    assert sim.sim_time - before == pytest.approx(dt)  # one step: it slows instead


def test_far_behind_it_skips_and_counts_what_it_skipped(make_node):
    sim, _, _ = stepped(make_node, MAX_CATCH_UP + 2.0)
    dt = sim.settings.time_step
    assert sim._steps - sim._skipped == int(MAX_CATCH_UP / dt)
    assert sim._skipped * dt == pytest.approx(2.0, abs=2 * dt)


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
