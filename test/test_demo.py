"""How the demo reads the loop: when phase 1 ends, what phase 2 opens with (no DDS)."""

from types import SimpleNamespace

import pytest

from bumper_mdp.app.cli import build_parser, main as cli
from bumper_mdp.app.demo import Demo
from bumper_mdp.app.demo_args import demo_options
from bumper_mdp.nodes.demo_monitor import Monitor


class LateMonitor(SimpleNamespace):
    """
    A stand-in for the demo's monitor node: what it has heard, and what comes later.

    ``arrivals`` are ``(spins, attribute, value)``: after that many ``spin_once``
    calls the attribute takes the value, as a message on its topic would set it.
    """

    def spin_once(self, timeout=0.05):
        self.spins += 1
        for spins, name, value in self.arrivals:
            if spins == self.spins:
                if name == 'active':
                    self.actives[''] = value
                elif name == 'active_reactions':
                    self.reactions[''] = value
                else:
                    setattr(self, name, value)

    def set_enabled(self, node, value):
        self.enabled[node] = value

    show = Monitor.show      # the monitor's own words for a strategy
    active = Monitor.active  # and the first robot's executor's strategy


def demo_of(tmp_path, *argv):
    """Return the demo of a ``bumper-mdp demo`` line."""
    return Demo(demo_options(build_parser().parse_args(['demo', '--out', str(tmp_path),
                                                        *argv])))


def markov_demo(tmp_path):
    return demo_of(tmp_path, '--world', 'markov')


def discovering_demo(tmp_path):
    return demo_of(tmp_path, '--discover')


def monitor(demo, **heard):
    base = dict(presentations=[], strategy=None, reaction_strategy=None, confidence=0.0,
                actives={}, reactions={},
                model=demo.model, namespaces=[''], spins=0, arrivals=[], enabled={})
    return LateMonitor(**dict(base, **heard))


def test_phase_1_goes_by_the_belief_after_the_last_presentation_heard(tmp_path):
    # The learner's confidence after presentation 2 can reach the monitor before
    # presentation 2 itself: phase 1 ended after 1 and reported it as the maximum.
    demo = markov_demo(tmp_path)
    mon = monitor(demo, presentations=[{'t_end': 10.0}], strategy=(0, 1), confidence=1.0)
    done = demo.taught_enough(mon)
    after_first = (0.595, '(1,2)')
    assert not done(after_first)
    assert not done(None)
    mon.presentations.append({'t_end': 20.0})
    assert done((1.0, '(1,2)'))
    # confident, but with no strategy to hand over yet
    mon.strategy = None
    assert not done((1.0, '(1,2)'))
    # the maximum ends it whatever the learner believes
    mon.presentations.extend({'t_end': 30.0 + i} for i in range(demo.teach))
    assert done(None)


def test_phase_2_opens_with_what_the_executor_runs_once_it_took_the_strategy(tmp_path):
    # The executor's active_strategy can come seconds after the learner's strategy on a
    # busy machine: phase 2's first line showed the strategy it ran before.
    demo = markov_demo(tmp_path)
    mon = monitor(demo, strategy=(0, 1), actives={'': (0, 0)},
                  arrivals=[(5, 'active', (0, 1))])
    shown = demo.handover(mon)
    assert mon.enabled == {'scripted_operator': False, 'policy_executor': True}
    assert shown == mon.show((0, 1)) and shown.startswith('(1,2)'), shown
    assert mon.spins >= 5


def test_phase_2_says_what_the_executor_runs_if_it_never_takes_the_strategy(
        tmp_path, monkeypatch):
    monkeypatch.setattr('bumper_mdp.app.demo.HANDOVER_TIMEOUT', 0.3)
    demo = markov_demo(tmp_path)
    mon = monitor(demo, strategy=(0, 1), actives={'': (0, 0)})
    assert demo.handover(mon).startswith('(1,1)')


def test_discovering_phase_2_opens_with_the_turns_the_executor_took_from_the_learner(
        tmp_path):
    demo = discovering_demo(tmp_path)
    mon = monitor(demo, presentations=[{'t_end': 10.0}])
    done = demo.taught_enough(mon)
    assert not done((1.0, '(turn_+90, turn_-90)'))  # confident, but no reactions yet
    mon.reaction_strategy = (2.618, -1.571)
    assert done((1.0, '(turn_+150, turn_-90)'))
    mon.reactions[''] = (1.571, -1.571)  # what the executor ran before
    mon.arrivals = [(3, 'active_reactions', (2.618, -1.571))]
    shown = demo.handover(mon)
    assert shown.startswith('(') and '+150' in shown and mon.spins >= 3, shown


def test_the_mux_trusts_promises_only_when_the_demo_lock_steps(tmp_path):
    def mux(*args):
        demo = demo_of(tmp_path, *args)
        return demo.parameters('cmd_vel_mux').get('lockstepped_base', False)
    assert mux() and not mux('--no-lockstep') and not mux('--world', 'mujoco')


@pytest.mark.parametrize('args, says', [
    (['--bumps', '0'], '--bumps: must be in [1, 100000] (got 0)'),  # it ran 8
    (['--confidence', '2'], '--confidence: must be in (0, 1]'),      # it was taken
    (['--teach', '0'], '--teach: must be in [1'),
    (['--rtf', 'nan'], '--rtf: must be a finite number'),
    (['--robots', '0'], '--robots: must be in [1'),
    (['--world', 'markov', '--discover'], '--discover: needs the room world'),
])
def test_a_bad_demo_option_is_one_line_naming_it_and_exit_2(tmp_path, capsys, args, says):
    assert cli(['demo', '--out', str(tmp_path)] + args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith('bumper-mdp demo: error: ') and says in err, err
    assert len(err.splitlines()) == 1
