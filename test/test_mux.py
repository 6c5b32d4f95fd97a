"""Velocity arbitration (robot.mux), the way twist_mux does it: priorities, timeouts, locks."""

import math

import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.robot.mux import Arbiter, Input


def arbiter(lock_timeout=0.0, lockstepped=False):
    return Arbiter([Input('executor', 'executor_cmd_vel', 0.5, 10),
                    Input('teleop', 'teleop_cmd_vel', 0.5, 100)],
                   [Input('pause', 'pause_executor', lock_timeout, 50)], lockstepped)


def test_on_a_robot_a_dead_driver_s_promise_never_keeps_it_driving():
    a = arbiter()
    assert a.command('executor', 0.0)
    assert a.promise('executor', 10.0, 0.0)     # goes out while it drives, but holds nothing
    assert a.selected(0.45).name == 'executor'
    assert a.selected(0.55) is None             # its timeout, not its promise: it died
    assert not a.promise('executor', 20.0, 1.0)  # a late promise revives nothing


def test_a_source_that_only_promises_never_takes_over():
    for lockstepped in (False, True):
        a = arbiter(lockstepped=lockstepped)
        a.command('teleop', 0.0)                 # the operator drove, then let go
        for t in range(15):
            a.command('executor', 1.5 + t * 0.05)
            assert not a.promise('teleop', 5.0, 1.5 + t * 0.05)  # promises, no commands
            assert a.selected(1.5 + t * 0.05).name == 'executor'


def test_the_higher_priority_takes_over_and_hands_back_after_its_timeout():
    a = arbiter()
    assert a.selected(0.0) is None  # nobody has spoken yet
    assert a.command('executor', 0.0)
    assert a.command('teleop', 0.1)           # the operator takes over at once
    assert not a.command('executor', 0.2)     # the executor is masked meanwhile
    assert a.selected(0.55).name == 'teleop'  # 0.45 s since the operator's last
    assert a.selected(0.65).name == 'executor'  # 0.55 s: expired, handed back
    assert a.command('executor', 0.7)


def test_a_promise_keeps_its_source_until_it_ends_then_the_timeout_counts():
    a = arbiter(lockstepped=True)
    assert not a.promise('executor', 2.0, 0.0)  # no command yet: a promise alone never drives
    assert a.command('executor', 0.0)
    assert a.promise('executor', 2.0, 0.0)      # it drives: the promise goes out
    assert a.selected(1.9).name == 'executor'   # silent, but its command holds till 2.0
    assert a.selected(2.45).name == 'executor'  # then its timeout, 0.5 s
    assert a.selected(2.55) is None
    assert a.command('teleop', 2.6) and not a.promise('executor', 9.0, 2.6)  # masked
    b = arbiter(lockstepped=True)
    b.command('executor', 0.0)
    b.promise('executor', 5.0, 0.0)
    b.promise('executor', 0.1, 0.1)  # withdrawn (a driver handing over): timeout as usual
    assert b.selected(0.55).name == 'executor' and b.selected(0.65) is None


def test_a_clock_that_jumps_back_expires_what_was_stamped_after_it():
    a = arbiter()
    a.command('executor', 100.0)
    assert a.selected(100.2).name == 'executor'
    assert a.selected(3.0) is None  # a simulator reset: 100 s is in its future


def test_a_source_that_times_out_alone_leaves_nobody_driving():
    a = arbiter()
    a.command('executor', 0.0)
    assert a.selected(0.6) is None


def test_a_lock_masks_lower_priorities_only():
    a = arbiter()
    a.command('executor', 0.0)
    a.lock('pause', True, 0.0)
    assert not a.command('executor', 0.1)
    assert a.command('teleop', 0.1)
    a.lock('pause', False, 0.2)
    assert a.command('executor', 0.7) and a.selected(0.7).name == 'executor'


def test_a_lock_with_a_timeout_engages_when_its_heartbeat_stops():
    a = arbiter(lock_timeout=1.0)
    assert not a.command('executor', 0.0)  # never heard: engaged
    a.lock('pause', False, 0.0)
    assert a.command('executor', 0.5)
    assert not a.command('executor', 1.2)  # heartbeat 1.2 s old


def test_timeout_zero_never_expires_and_ties_go_to_the_first():
    a = Arbiter([Input('a', 'a', 0.0, 10), Input('b', 'b', 0.0, 10)])
    a.command('b', 0.0)
    assert a.selected(1e6).name == 'b'
    a.command('a', 1.0)
    assert a.selected(2.0).name == 'a'


@pytest.mark.parametrize('field, args', [
    ('x.priority', ('x', 't', 0.5, 256)), ('x.priority', ('x', 't', 0.5, 1.5)),
    ('x.timeout', ('x', 't', -1.0, 10)), ('x.timeout', ('x', 't', math.inf, 10)),
    ('x.topic', ('x', '', 0.5, 10))])
def test_bad_inputs_name_the_parameter(field, args):
    with pytest.raises(InputError, match=field.replace('.', r'\.')):
        Input(*args)


def test_names_must_be_unique():
    with pytest.raises(InputError, match='unique'):
        Arbiter([Input('a', 'a', 0.5, 1)], [Input('a', 'b', 0.0, 2)])


def test_a_mux_of_ten_thousand_sources_is_refused_at_once(make_node):
    """10,000 sources took 1.9 GB and 41 s to start."""
    from bumper_mdp.nodes.cmd_vel_mux import CmdVelMux, MAX_INPUTS
    params = {f'topics.s{n}.topic': f'in{n}' for n in range(10_000)}
    with pytest.raises(InputError, match=f'topics: more than {MAX_INPUTS}'):
        make_node(CmdVelMux, **params)  # before a parameter is declared
    make_node(CmdVelMux, **{f'topics.s{n}.topic': f'in{n}' for n in range(MAX_INPUTS)})
